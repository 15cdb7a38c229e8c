// Fuzz target: PLY and OBJ meshes (loadMesh, through PCL's readers). An input that starts with "ply" is read
// as a .ply file, any other as a .obj file.
#include <tricam/sim/raycast.h>

#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view in = tricam::fuzz::bytesOf(data, size);
  const bool ply = in.rfind("ply", 0) == 0;
  const std::string path = tricam::fuzz::Scratch::instance().write(ply ? "mesh.ply" : "mesh.obj", in);
  tricam::fuzz::expectCleanErrors(tricam::fuzz::bytesOf(data, size), [&] { tricam::sim::loadMesh(path); });
  return 0;
}
