// tricam — Middlebury scene sets (see middlebury_set.h).
#include <tricam/eval/middlebury_set.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <tricam/core/visibility.h>

namespace tricam {

std::vector<std::string> middleburySceneDirs(const std::string& dir) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw std::runtime_error(dir + ": not a directory");
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && fs::exists(e.path() / "disparity_left.png")) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  if (out.empty()) throw std::runtime_error(dir + ": no scene folder (with disparity_left.png) in it");
  return out;
}

double middleburyScale(const std::string& scene_dir) {
  namespace fs = std::filesystem;
  std::ifstream in(fs::path(scene_dir) / "scale");
  double s = 0;
  if (in && (in >> s) && s > 0) return s;
  const std::string name = fs::path(scene_dir).filename().string();
  if (name == "tsukuba") return 16;
  if (name == "venus") return 8;
  if (name == "teddy") return 4;
  throw std::runtime_error(scene_dir + ": no `scale` file and not a scene of known scale (tsukuba, venus, teddy)");
}

namespace {

/// Detection time per frame in microseconds: projection plus detection, minus projection alone.
double detectMicroseconds(const MiddleburyScene& s, const OcclusionParams& p, int repeats) {
  CameraVisibility view(s.rig.cameras[0].model, s.rig.cameras[0].pose, s.rig.tof.fx);
  const XyzView xyz = planarXyz(s.x.data(), s.y.data(), s.z.data(), s.width, s.height);
  view.reserve(xyz.size(), p);
  using clock = std::chrono::steady_clock;
  auto best = [&](bool detect) {  // the fastest of `repeats` runs: the least disturbed by the machine
    double b = 1e300;
    view.compute(xyz, p, detect);
    for (int r = 0; r < repeats; ++r) {
      const auto t0 = clock::now();
      view.compute(xyz, p, detect);
      b = std::min(b, std::chrono::duration<double, std::micro>(clock::now() - t0).count());
    }
    return b;
  };
  const double project = best(false);
  return std::max(0.0, best(true) - project);
}

}  // namespace

MiddleburySetResult evaluateMiddleburySet(const std::string& dir, const std::vector<NamedDetector>& detectors,
                                          int repeats) {
  namespace fs = std::filesystem;
  MiddleburySetResult r;
  for (const std::string& d : middleburySceneDirs(dir)) {
    const double scale = middleburyScale(d);
    const MiddleburyScene scene = loadMiddlebury(d, scale);
    r.scenes.push_back(fs::path(d).filename().string());
    r.scales.push_back(scale);
    r.result.emplace_back();
    r.detect_us.emplace_back();
    for (const NamedDetector& det : detectors) {
      r.result.back().push_back(evaluateMiddlebury(scene, det.params));
      r.detect_us.back().push_back(detectMicroseconds(scene, det.params, repeats));
    }
  }
  return r;
}

}  // namespace tricam
