#include <tricam/view/scene.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tricam::view {

namespace {

using Vec3 = std::array<double, 3>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kOrbitViewAngleDeg = 30.0;

Vec3 add(const Vec3& a, const Vec3& b, double s = 1.0) { return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]}; }

/// Rodrigues rotation of v about the unit axis k by `angle` radians.
Vec3 rotate(const Vec3& v, const Vec3& k, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  const double kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
  const Vec3 kxv{k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0]};
  Vec3 out;
  for (int i = 0; i < 3; ++i) out[i] = v[i] * c + kxv[i] * s + k[i] * kv * (1 - c);
  return out;
}

}  // namespace

PointSet finitePoints(const Cloud& cloud, const std::vector<Rgb>& colours) {
  PointSet s;
  const std::size_t n = cloud.size();
  s.xyz.reserve(3 * n);
  s.rgb.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float x = cloud.x[i], y = cloud.y[i], z = cloud.z[i];
    if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(z))) continue;
    s.xyz.push_back(x);
    s.xyz.push_back(y);
    s.xyz.push_back(z);
    s.rgb.push_back(colours[i]);
  }
  return s;
}

CameraModel defaultTofModel() {
  CameraModel m;
  m.width = 176;
  m.height = 144;
  m.fx = m.fy = 250.0;
  m.cx = 88.0;
  m.cy = 72.0;
  return m;
}

void defaultPanelSize(const CameraModel& m, int& width, int& height) {
  const int s = m.width < 640 ? (640 + m.width - 1) / m.width : 1;
  width = m.width * s;
  height = m.height * s;
}

CameraSetup pinholeSetup(const CameraModel& m, const Pose& pose, int width, int height) {
  const double s = static_cast<double>(height) / m.height;
  const double cx = (m.cx + 0.5) * s - 0.5 + (width - m.width * s) / 2.0;
  const double cy = (m.cy + 0.5) * s - 0.5;
  const double fy = m.fy * s;
  CameraSetup cam;
  const auto centre = pose.targetOriginInSource();  // −Rᵀt
  const auto& R = pose.R;                            // row-major; row k of R is camera axis k in the ToF frame
  cam.position = {centre[0], centre[1], centre[2]};
  cam.focal_point = add(cam.position, Vec3{R[6], R[7], R[8]});
  cam.view_up = {-R[3], -R[4], -R[5]};
  cam.view_angle_deg = 2.0 * std::atan(height / (2.0 * fy)) * 180.0 / kPi;
  cam.window_center_x = (width - 1 - 2.0 * cx) / width;
  cam.window_center_y = (2.0 * cy - height + 1) / height;
  return cam;
}

CameraSetup orbitSetup(const Vec3& centre, double radius, double azimuth_deg, double elevation_deg) {
  Vec3 dir{0, 0, 1}, up{0, -1, 0};
  // Azimuth about the up axis: positive moves the eye towards +x (the view direction turns towards −x).
  dir = rotate(dir, up, azimuth_deg * kPi / 180.0);
  // Elevation about the right axis (dir × up): positive moves the eye up (towards −y).
  const Vec3 right{dir[1] * up[2] - dir[2] * up[1], dir[2] * up[0] - dir[0] * up[2], dir[0] * up[1] - dir[1] * up[0]};
  dir = rotate(dir, right, -elevation_deg * kPi / 180.0);
  up = rotate(up, right, -elevation_deg * kPi / 180.0);
  const double dist = std::max(radius, 1e-6) / std::sin(kOrbitViewAngleDeg * kPi / 360.0);
  CameraSetup cam;
  cam.focal_point = centre;
  cam.position = add(centre, dir, -dist);
  cam.view_up = up;
  cam.view_angle_deg = kOrbitViewAngleDeg;
  return cam;
}

void boundingSphere(const std::vector<PointSet>& sets, Vec3& centre, double& radius) {
  double sum[3] = {0, 0, 0};
  std::size_t n = 0;
  for (const auto& s : sets) {
    for (std::size_t i = 0; i < s.size(); ++i)
      for (int k = 0; k < 3; ++k) sum[k] += s.xyz[3 * i + k];
    n += s.size();
  }
  if (n == 0) throw std::runtime_error("no finite points to look at");
  centre = {sum[0] / n, sum[1] / n, sum[2] / n};
  double r2 = 0;
  for (const auto& s : sets)
    for (std::size_t i = 0; i < s.size(); ++i) {
      double d2 = 0;
      for (int k = 0; k < 3; ++k) d2 += (s.xyz[3 * i + k] - centre[k]) * (s.xyz[3 * i + k] - centre[k]);
      r2 = std::max(r2, d2);
    }
  radius = std::sqrt(r2);
}

}  // namespace tricam::view
