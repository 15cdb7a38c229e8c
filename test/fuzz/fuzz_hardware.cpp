// Fuzz target: the `devices` node of a hardware rig file (HardwareConfig::load).
#include <tricam/devices/device.h>

#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = tricam::fuzz::Scratch::instance().write("rig.yaml", tricam::fuzz::bytesOf(data, size));
  tricam::fuzz::expectCleanErrors(tricam::fuzz::bytesOf(data, size), [&] { tricam::HardwareConfig::load(path); });
  return 0;
}
