// Fuzz target: the virtual rig's scene YAML (Scene::load), with the rig, meshes and textures it names. The
// input is written as scenes/scene.yaml next to links to the project's rigs/, meshes/ and textures/, so that
// the relative paths of the project's scenes ("../textures/home.jpg") resolve as they do in data/.
#include <filesystem>

#include <tricam/sim/scene.h>

#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  static const std::string path = [] {
    const std::string root = tricam::fuzz::Scratch::instance().dir();
    std::error_code ec;
    fs::create_directories(root + "/scenes");
    for (const char* sub : {"rigs", "meshes", "textures"})
      fs::create_directory_symlink(std::string(TRICAM_FUZZ_DATA_DIR) + "/" + sub, root + "/" + sub, ec);
    return root + "/scenes/scene.yaml";
  }();
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  tricam::fuzz::expectCleanErrors(tricam::fuzz::bytesOf(data, size), [&] { tricam::sim::Scene::load(path); });
  return 0;
}
