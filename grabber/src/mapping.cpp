#include <tricam/mapping.h>

#include <cmath>
#include <limits>

namespace tricam {

std::uint32_t sampleBilinear(const ImageView& img, float u, float v) {
  const int x0 = std::min(static_cast<int>(u), img.width - 2 < 0 ? 0 : img.width - 2);
  const int y0 = std::min(static_cast<int>(v), img.height - 2 < 0 ? 0 : img.height - 2);
  const int x1 = std::min(x0 + 1, img.width - 1), y1 = std::min(y0 + 1, img.height - 1);
  const float fx = u - x0, fy = v - y0;
  const float w00 = (1 - fx) * (1 - fy), w01 = fx * (1 - fy), w10 = (1 - fx) * fy, w11 = fx * fy;
  const std::uint8_t* r0 = img.data + static_cast<std::size_t>(y0) * img.step;
  const std::uint8_t* r1 = img.data + static_cast<std::size_t>(y1) * img.step;
  const int c = img.channels;
  if (c == 1) {
    const float g = w00 * r0[x0] + w01 * r0[x1] + w10 * r1[x0] + w11 * r1[x1] + 0.5f;
    const auto q = static_cast<std::uint8_t>(g);
    return packRgba(q, q, q);
  }
  const std::uint8_t *a = r0 + x0 * c, *b = r0 + x1 * c, *d = r1 + x0 * c, *e = r1 + x1 * c;
  auto ch = [&](int k) { return static_cast<std::uint8_t>(w00 * a[k] + w01 * b[k] + w10 * d[k] + w11 * e[k] + 0.5f); };
  return packRgba(ch(2), ch(1), ch(0));  // BGR(A) in memory
}

Projector::Projector(const CameraModel& cam, const Pose& tof_to_cam) : model_(cam), pose_(tof_to_cam) {
  for (int i = 0; i < 9; ++i) R_[i] = static_cast<float>(tof_to_cam.R[i]);
  for (int i = 0; i < 3; ++i) t_[i] = static_cast<float>(tof_to_cam.t[i]);
  fx_ = static_cast<float>(cam.fx);
  fy_ = static_cast<float>(cam.fy);
  cx_ = static_cast<float>(cam.cx);
  cy_ = static_cast<float>(cam.cy);
  k1_ = static_cast<float>(cam.dist[0]);
  k2_ = static_cast<float>(cam.dist[1]);
  p1_ = static_cast<float>(cam.dist[2]);
  p2_ = static_cast<float>(cam.dist[3]);
  k3_ = static_cast<float>(cam.dist[4]);
  distorted_ = cam.hasDistortion();
  r2max_ = static_cast<float>(cam.maxValidRadius2());
  umax_ = static_cast<float>(cam.width - 1);
  vmax_ = static_cast<float>(cam.height - 1);
}

std::uint8_t Projector::projectPoint(float x, float y, float z, float& u, float& v, float& zc) const {
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  u = v = zc = nan;
  if (!(z > 0.0f) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) return kNoDepth;
  const float X = R_[0] * x + R_[1] * y + R_[2] * z + t_[0];
  const float Y = R_[3] * x + R_[4] * y + R_[5] * z + t_[1];
  const float Z = R_[6] * x + R_[7] * y + R_[8] * z + t_[2];
  zc = Z;
  if (!(Z > 1e-6f)) return kOutside;  // behind (or on) the camera plane
  const float iz = 1.0f / Z;
  const float xn = X * iz, yn = Y * iz;
  const float r2 = xn * xn + yn * yn;
  if (r2 > r2max_) return kOutside;  // beyond the distortion model's monotonic range
  float xd = xn, yd = yn;
  if (distorted_) {
    const float radial = 1.0f + r2 * (k1_ + r2 * (k2_ + r2 * k3_));
    const float xy2 = 2.0f * xn * yn;
    xd = xn * radial + p1_ * xy2 + p2_ * (r2 + 2.0f * xn * xn);
    yd = yn * radial + p1_ * (r2 + 2.0f * yn * yn) + p2_ * xy2;
  }
  u = fx_ * xd + cx_;
  v = fy_ * yd + cy_;
  return (u >= 0.0f && u <= umax_ && v >= 0.0f && v <= vmax_) ? kVisible : kOutside;
}

void Projector::project(const XyzView& pts, float* u, float* v, float* zc, std::uint8_t* status) const {
  const std::size_t n = pts.size();
  const std::ptrdiff_t s = pts.stride;
  for (std::size_t i = 0; i < n; ++i) {
    const std::ptrdiff_t k = static_cast<std::ptrdiff_t>(i) * s;
    status[i] = projectPoint(pts.x[k], pts.y[k], pts.z[k], u[i], v[i], zc[i]);
  }
}

RayTable::RayTable(const CameraModel& tof) : width_(tof.width), height_(tof.height) {
  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  rx_.resize(n);
  ry_.resize(n);
  rz_.resize(n);
  for (int r = 0; r < height_; ++r)
    for (int c = 0; c < width_; ++c) {
      double x, y;
      const std::size_t i = static_cast<std::size_t>(r) * width_ + c;
      if (!tof.pixelToNormalized(c, r, x, y)) {
        rx_[i] = ry_[i] = rz_[i] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      const double inv = 1.0 / std::sqrt(x * x + y * y + 1.0);
      rx_[i] = static_cast<float>(x * inv);
      ry_[i] = static_cast<float>(y * inv);
      rz_[i] = static_cast<float>(inv);
    }
}

void RayTable::toXyz(const float* distance, float* x, float* y, float* z) const {
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  const std::size_t n = rx_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const float d = distance[i];
    if (d > 0.0f && std::isfinite(d)) {
      x[i] = d * rx_[i];
      y[i] = d * ry_[i];
      z[i] = d * rz_[i];
    } else {
      x[i] = y[i] = z[i] = nan;
    }
  }
}

ScanPlan scanPlanFor(const Pose& tof_to_cam) {
  const auto c = tof_to_cam.targetOriginInSource();  // camera centre in the ToF frame
  ScanPlan plan;
  plan.along_rows = std::abs(c[0]) >= std::abs(c[1]);
  const double offset = plan.along_rows ? c[0] : c[1];
  // Left of (or above) the ToF: nearer points shift towards increasing u (v); scan forwards, key +u.
  plan.reverse = offset > 0.0;
  return plan;
}

}  // namespace tricam
