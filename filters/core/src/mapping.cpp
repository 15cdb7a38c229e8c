#include <tricam/core/mapping.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>

#include "bilinear.h"
#include "isa/dispatch.h"
#include "projection.h"

namespace tricam {

std::uint32_t sampleBilinear(const ImageView& img, float u, float v) { return detail::sampleBilinearFast(img, u, v); }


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
  if (distorted_) distort(xn, yn, r2, k1_, k2_, k3_, p1_, p2_, xd, yd);
  u = fx_ * xd + cx_;
  v = fy_ * yd + cy_;
  return (u >= 0.0f && u <= umax_ && v >= 0.0f && v <= vmax_) ? kVisible : kOutside;
}

namespace {

TRICAM_PROJECT_ALL(projectAllBase, )
#undef TRICAM_PROJECT_ALL

/// True if [a, a + na) and [b, b + nb) share a byte.
bool overlap(const void* a, std::size_t na, const void* b, std::size_t nb) {
  const auto pa = reinterpret_cast<std::uintptr_t>(a), pb = reinterpret_cast<std::uintptr_t>(b);
  return na && nb && pa < pb + nb && pb < pa + na;
}

/// projectBlock declares its outputs __restrict; callers that pass overlapping buffers get the per-point loop.
bool buffersDisjoint(const XyzView& pts, const float* u, const float* v, const float* zc, const std::uint8_t* st) {
  const std::size_t n = pts.size();
  if (n == 0) return true;
  const std::ptrdiff_t s = pts.stride;
  const std::size_t span = (static_cast<std::size_t>(s < 0 ? -s : s) * (n - 1) + 1) * sizeof(float);
  auto lowest = [&](const float* p) { return s < 0 ? p + s * static_cast<std::ptrdiff_t>(n - 1) : p; };
  const void* in[3] = {lowest(pts.x), lowest(pts.y), lowest(pts.z)};
  const void* out[4] = {u, v, zc, st};
  const std::size_t on[4] = {n * sizeof(float), n * sizeof(float), n * sizeof(float), n};
  for (int o = 0; o < 4; ++o) {
    for (int i = 0; i < 3; ++i)
      if (overlap(out[o], on[o], in[i], span)) return false;
    for (int q = o + 1; q < 4; ++q)
      if (overlap(out[o], on[o], out[q], on[q])) return false;
  }
  return true;
}

}  // namespace

void Projector::project(const XyzView& pts, float* u, float* v, float* zc, std::uint8_t* status) const {
  isa::ProjectConsts P;
  for (int i = 0; i < 9; ++i) P.R[i] = R_[i];
  for (int i = 0; i < 3; ++i) P.t[i] = t_[i];
  P.fx = fx_;
  P.fy = fy_;
  P.cx = cx_;
  P.cy = cy_;
  P.k1 = k1_;
  P.k2 = k2_;
  P.p1 = p1_;
  P.p2 = p2_;
  P.k3 = k3_;
  P.r2max = r2max_;
  P.umax = umax_;
  P.vmax = vmax_;
  if (!buffersDisjoint(pts, u, v, zc, status)) {  // aliasing caller: the reference loop, point by point
    const std::size_t n = pts.size();
    for (std::size_t i = 0; i < n; ++i) {
      const std::ptrdiff_t k = static_cast<std::ptrdiff_t>(i) * pts.stride;
      status[i] = projectPoint(pts.x[k], pts.y[k], pts.z[k], u[i], v[i], zc[i]);
    }
    return;
  }
  if (const isa::ProjectFn copy = isa::kernels().project) return copy(P, distorted_, pts, u, v, zc, status);
  projectAllBase(P, distorted_, pts, u, v, zc, status);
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
