// Fuzz target: the rig YAML (Rig::load), and the fusion set-up the grabber builds from a rig it loaded.
#include <tricam/core/fusion.h>
#include <tricam/core/rig.h>

#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tricam;
  const std::string path = fuzz::Scratch::instance().write("rig.yaml", fuzz::bytesOf(data, size));
  fuzz::expectCleanErrors(fuzz::bytesOf(data, size), [&] {
    const Rig rig = Rig::load(path);
    // A loaded rig is fit to fuse with: the per-calibration precomputation must accept it.
    // (Sizes are bounded here only to keep each input fast; the rig reader bounds them itself.)
    bool small = 1LL * rig.tof.width * rig.tof.height <= 256 * 256;
    for (const auto& c : rig.cameras) small = small && 1LL * c.model.width * c.model.height <= 1024 * 1024;
    if (small) Fuser fuser(rig, FusionOptions{});
  });
  return 0;
}
