// tricam — device helpers shared by every device.
#include <tricam/devices/device.h>

#include <sys/stat.h>

#include <cstdlib>

namespace tricam {

std::string findDataFile(const std::string& relative) {
  std::vector<std::string> roots;
  if (const char* env = std::getenv("TRICAM_DATA_DIR")) roots.emplace_back(env);
  roots.emplace_back(TRICAM_INSTALL_DATA_DIR);
  roots.emplace_back(TRICAM_SOURCE_DATA_DIR);
  std::string tried;
  for (const std::string& r : roots) {
    const std::string p = r + "/" + relative;
    struct stat st;
    if (::stat(p.c_str(), &st) == 0) return p;
    tried += (tried.empty() ? "" : ", ") + p;
  }
  throw DeviceError("tricam data file '" + relative + "' not found (tried " + tried + "; set TRICAM_DATA_DIR)");
}

std::thread startCaptureThread(const std::string& device, int stream, const DeviceCallbacks& callbacks,
                               std::function<void()> loop) {
  return std::thread([device, stream, callbacks, loop = std::move(loop)] {
    std::string failure;
    try {
      loop();
      return;
    } catch (const std::exception& e) {
      failure = e.what();
    } catch (...) {
      failure = "unknown exception";
    }
    if (callbacks.error) callbacks.error(stream, device + ": capture failed: " + failure);
    if (callbacks.end) callbacks.end();
  });
}

std::string defaultScenePath() { return findDataFile("scenes/paper_fig7.yaml"); }

}  // namespace tricam
