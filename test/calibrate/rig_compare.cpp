// tricam-calib-rig-compare: compares a calibrated rig file with the ground-truth rig, camera by camera.
//   tricam-calib-rig-compare TRUTH.yaml ESTIMATE.yaml [--focal-pct P] [--pp-px PX] [--mm MM] [--deg DEG]
// For the ToF and every colour camera: focal length errors (%), principal point error (px, Euclidean); for
// every colour camera: the pose error relative to the ToF, as the translation error |t_est − t_true| (mm),
// the camera-centre error |C_est − C_true| with C = −Rᵀt (mm) and the rotation angle of R_est R_trueᵀ (°).
// Prints one line per camera and exits 1 if any error exceeds its limit (defaults: 0.5 %, 1 px, 2 mm,
// 0.2°), 2 on bad usage or unreadable files.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include <tricam/core/rig.h>

namespace {

double angleDeg(const tricam::Pose& a, const tricam::Pose& b) {
  double tr = 0;  // trace(R_a R_bᵀ)
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) tr += a.R[3 * i + k] * b.R[3 * i + k];
  return std::acos(std::clamp(0.5 * (tr - 1.0), -1.0, 1.0)) * 180.0 / M_PI;
}

double dist(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: tricam-calib-rig-compare TRUTH.yaml ESTIMATE.yaml [--focal-pct P] [--pp-px PX] [--mm MM] "
                 "[--deg DEG]\n";
    return 2;
  }
  double focal_pct = 0.5, pp_px = 1.0, mm = 2.0, deg = 0.2;
  for (int i = 3; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const double v = std::atof(argv[i + 1]);
    if (k == "--focal-pct") focal_pct = v;
    else if (k == "--pp-px") pp_px = v;
    else if (k == "--mm") mm = v;
    else if (k == "--deg") deg = v;
    else {
      std::cerr << "tricam-calib-rig-compare: unknown option " << k << "\n";
      return 2;
    }
  }
  tricam::Rig truth, est;
  try {
    truth = tricam::Rig::load(argv[1]);
    est = tricam::Rig::load(argv[2]);
  } catch (const std::exception& e) {
    std::cerr << "tricam-calib-rig-compare: " << e.what() << "\n";
    return 2;
  }
  bool ok = true;
  auto check = [&](const std::string& name, double value, double limit, const char* unit) {
    const bool pass = std::isfinite(value) && value <= limit;
    std::printf("  %-28s %9.4f %-3s (limit %g)%s\n", name.c_str(), value, unit, limit, pass ? "" : "  FAIL");
    ok = ok && pass;
  };
  auto intrinsics = [&](const std::string& name, const tricam::CameraModel& t, const tricam::CameraModel& e) {
    std::printf("%s: fx %.3f (true %.3f)  fy %.3f (true %.3f)  cx %.3f (true %.3f)  cy %.3f (true %.3f)\n",
                name.c_str(), e.fx, t.fx, e.fy, t.fy, e.cx, t.cx, e.cy, t.cy);
    check(name + " fx error", 100.0 * std::abs(e.fx - t.fx) / t.fx, focal_pct, "%");
    check(name + " fy error", 100.0 * std::abs(e.fy - t.fy) / t.fy, focal_pct, "%");
    check(name + " principal point error", std::hypot(e.cx - t.cx, e.cy - t.cy), pp_px, "px");
  };
  if (est.tof_name != truth.tof_name)
    std::printf("note: reference camera '%s', truth's ToF '%s'\n", est.tof_name.c_str(), truth.tof_name.c_str());
  intrinsics(truth.tof_name, truth.tof, est.tof);
  for (const auto& tc : truth.cameras) {
    const int k = est.findCamera(tc.name);
    if (k < 0) {
      std::printf("%s: missing from %s  FAIL\n", tc.name.c_str(), argv[2]);
      ok = false;
      continue;
    }
    const auto& ec = est.cameras[static_cast<std::size_t>(k)];
    intrinsics(tc.name, tc.model, ec.model);
    std::printf("%s: t [%.5f %.5f %.5f] (true [%.5f %.5f %.5f]) m\n", tc.name.c_str(), ec.pose.t[0], ec.pose.t[1],
                ec.pose.t[2], tc.pose.t[0], tc.pose.t[1], tc.pose.t[2]);
    check(tc.name + " translation error", 1e3 * dist(ec.pose.t, tc.pose.t), mm, "mm");
    check(tc.name + " centre error", 1e3 * dist(ec.pose.targetOriginInSource(), tc.pose.targetOriginInSource()), mm,
          "mm");
    check(tc.name + " rotation error", angleDeg(ec.pose, tc.pose), deg, "deg");
  }
  std::printf("%s\n", ok ? "all within tolerance" : "OUT OF TOLERANCE");
  return ok ? 0 : 1;
}
