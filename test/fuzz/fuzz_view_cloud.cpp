// Fuzz target: what tricam-view reads as a cloud argument. An archive input (fuzz_input.h) is a recording,
// opened as "DIR#N" with N taken from its optional section "frame-arg" (the text after DIR, e.g. "#1");
// any other input is a PCD file. Either is loaded and coloured in the tool's default mode.
#include <tricam/view/cloud.h>
#include <tricam/view/recording_frame.h>

#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tricam;
  using namespace tricam::view;
  const std::string_view in = fuzz::bytesOf(data, size);
  fuzz::expectCleanErrors(fuzz::bytesOf(data, size), [&] {
    Cloud cloud;
    ModeSpec mode;
    int cameras = 0;
    if (in.rfind(fuzz::kSection, 0) == 0) {
      const std::string dir = fuzz::unpackInto("rec", in);
      std::string arg = dir;
      for (const auto& [name, bytes] : fuzz::unpack(in))
        if (name == "frame-arg") arg += std::string(bytes.substr(0, 32));
      if (!isRecordingFrame(arg)) return;
      Rig rig;
      cloud = loadRecordingFrame(arg, FusionOptions(), rig);
      cameras = static_cast<int>(rig.cameras.size());
    } else {
      fuzz::Scratch::instance().reset();
      const std::string path = fuzz::Scratch::instance().write("cloud.pcd", in);
      mode = defaultModeFor(path);
      cloud = loadCloudForMode(path, mode);
    }
    std::vector<Cloud> clouds{std::move(cloud)};
    const ColourContext ctx = makeContext(clouds, mode, cameras, {}, nullptr);
    const std::vector<Rgb> colours = colourise(clouds[0], mode, ctx);
    if (colours.size() != clouds[0].size()) fuzz::finding("colour count differs from the point count", "");
  });
  return 0;
}
