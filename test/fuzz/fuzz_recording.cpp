// Fuzz target: a recording (rig.yaml, index.csv and the per-frame PNGs and float planes) read through the
// playback device's reader, every frame set it lists decoded. The input is an archive of the recording's files
// (fuzz_input.h).
#include <tricam/devices/recording.h>

#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tricam;
  const std::string dir = fuzz::unpackInto("rec", fuzz::bytesOf(data, size));
  fuzz::expectCleanErrors(fuzz::bytesOf(data, size), [&] {
    const RecordingReader reader(dir);
    for (std::size_t k = 0; k < reader.frames(); ++k) {
      const RawFrameSet::ConstPtr set = reader.read(k);
      // What the reader hands on must match its rig: the grabber indexes the buffers by it.
      if (set->tof->width != reader.rig().tof.width || set->tof->height != reader.rig().tof.height)
        fuzz::finding("ToF frame size differs from the rig", dir.c_str());
      if (set->images.size() != reader.rig().cameras.size()) fuzz::finding("image count differs from the rig", "");
      for (std::size_t c = 0; c < set->images.size(); ++c)
        if (set->images[c] && (set->images[c]->cols != reader.rig().cameras[c].model.width ||
                               set->images[c]->rows != reader.rig().cameras[c].model.height))
          fuzz::finding("colour image size differs from the rig", "");
    }
  });
  return 0;
}
