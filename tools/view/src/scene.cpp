#include <tricam/view/scene.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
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

PointSet nearestPerPixel(const PointSet& points, const CameraSetup& cam, int width, int height, int margin) {
  // Camera basis as vtkCamera builds it: forward f, right r = f × up, orthogonal up u = r × f.
  Vec3 f = add(cam.focal_point, cam.position, -1.0);
  auto norm = [](Vec3& v) {
    const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (double& x : v) x /= l;
  };
  auto cross = [](const Vec3& a, const Vec3& b) {
    return Vec3{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  norm(f);
  Vec3 r = cross(f, cam.view_up);
  norm(r);
  const Vec3 u = cross(r, f);
  // Pixel of a point: ndc_x = x/(z t a) − wc_x, ndc_y = y/(z t) − wc_y with t = tan(angle / 2), a = W / H.
  const double t = std::tan(cam.view_angle_deg * kPi / 360.0);
  const double sx = width / (2.0 * t * width / height), sy = height / (2.0 * t);
  const double ox = (1.0 - cam.window_center_x) * width / 2.0, oy = (1.0 - cam.window_center_y) * height / 2.0;
  const int gw = width + 2 * margin, gh = height + 2 * margin;
  std::vector<float> depth(static_cast<std::size_t>(gw) * gh, std::numeric_limits<float>::infinity());
  std::vector<std::int32_t> best(depth.size(), -1);
  const std::size_t n = points.size();
  std::vector<std::int32_t> pixel(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const double d[3] = {points.xyz[3 * i] - cam.position[0], points.xyz[3 * i + 1] - cam.position[1],
                         points.xyz[3 * i + 2] - cam.position[2]};
    const double z = d[0] * f[0] + d[1] * f[1] + d[2] * f[2];
    if (!(z > 0)) continue;
    const double x = (d[0] * r[0] + d[1] * r[1] + d[2] * r[2]) / z;
    const double y = (d[0] * u[0] + d[1] * u[1] + d[2] * u[2]) / z;
    const double col = std::floor(x * sx + ox) + margin, row_up = std::floor(y * sy + oy) + margin;
    if (col < 0 || col >= gw || row_up < 0 || row_up >= gh) continue;
    const std::size_t p = static_cast<std::size_t>(row_up) * gw + static_cast<std::size_t>(col);
    pixel[i] = static_cast<std::int32_t>(p);
    if (z < depth[p]) {
      depth[p] = static_cast<float>(z);
      best[p] = static_cast<std::int32_t>(i);
    }
  }
  PointSet out;
  for (std::size_t i = 0; i < n; ++i) {
    if (pixel[i] < 0 || best[pixel[i]] != static_cast<std::int32_t>(i)) continue;
    out.xyz.insert(out.xyz.end(), points.xyz.begin() + 3 * i, points.xyz.begin() + 3 * i + 3);
    out.rgb.push_back(points.rgb[i]);
  }
  return out;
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

int footprintPointSize(const std::vector<PointSet>& sets, const CameraSetup& camera, int height, double tof_fx) {
  const double half = 0.5 * camera.view_angle_deg * M_PI / 180.0;
  if (!(tof_fx > 0) || !(half > 0) || height <= 0) return 2;
  const double f_view = 0.5 * height / std::tan(half);
  std::vector<double> spacing;
  for (const PointSet& s : sets) {
    const std::size_t n = s.size(), step = std::max<std::size_t>(1, n / 4096);  // a sample is enough
    for (std::size_t i = 0; i < n; i += step) {
      const double x = s.xyz[3 * i], y = s.xyz[3 * i + 1], z = s.xyz[3 * i + 2];
      const double dx = x - camera.position[0], dy = y - camera.position[1], dz = z - camera.position[2];
      const double to_eye = std::sqrt(dx * dx + dy * dy + dz * dz), to_tof = std::sqrt(x * x + y * y + z * z);
      if (to_eye > 0) spacing.push_back(f_view / tof_fx * to_tof / to_eye);
    }
  }
  if (spacing.empty()) return 2;
  const std::size_t k = spacing.size() * 9 / 10;  // the 90th percentile: the lens spreads the outer pixels
  std::nth_element(spacing.begin(), spacing.begin() + k, spacing.end());
  return static_cast<int>(std::clamp(std::ceil(spacing[k]), 1.0, 16.0));
}

}  // namespace tricam::view
