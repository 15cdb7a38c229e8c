#include <tricam/mapping.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>

#include "bilinear_impl.h"

namespace tricam {

std::uint32_t sampleBilinear(const ImageView& img, float u, float v) { return detail::sampleBilinearFast(img, u, v); }

namespace {
/// Brown–Conrady distortion of a normalized point (r2 = xn² + yn²): the one definition the scalar and the
/// batch projection share (same operations in the same order, so both give the same bits). Split in two so
/// that the batch can compute the radial factor in a pass of its own.
__attribute__((always_inline)) inline float radialFactor(float r2, float k1, float k2, float k3) {
  return 1.0f + r2 * (k1 + r2 * (k2 + r2 * k3));
}
/// radialFactor without the k3 term: the same bits when k3 = 0 and r2 is finite (r2 · k3 is then a zero,
/// and adding a zero to k2 gives k2), which is all the batch needs, since a non-finite r2 gives no pixel.
__attribute__((always_inline)) inline float radialFactorNoK3(float r2, float k1, float k2) {
  return 1.0f + r2 * (k1 + r2 * k2);
}
/// The tangential terms factored: x_d = x (radial + 2 p1 y + 2 p2 x) + p2 r², y_d = y (same bracket) + p1 r²,
/// which equals Brown–Conrady's x·radial + 2 p1 x y + p2 (r² + 2 x²), y·radial + p1 (r² + 2 y²) + 2 p2 x y,
/// with 10 float operations instead of 17 (2 p1 and 2 p2 are exact).
__attribute__((always_inline)) inline void distortWithRadial(float xn, float yn, float r2, float radial, float p1,
                                                             float p2, float& xd, float& yd) {
  const float bracket = radial + (2.0f * p1) * yn + (2.0f * p2) * xn;
  xd = xn * bracket + p2 * r2;
  yd = yn * bracket + p1 * r2;
}
__attribute__((always_inline)) inline void distort(float xn, float yn, float r2, float k1, float k2, float k3, float p1,
                                                   float p2, float& xd, float& yd) {
  distortWithRadial(xn, yn, r2, radialFactor(r2, k1, k2, k3), p1, p2, xd, yd);
}
}  // namespace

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

// The calibration constants of a Projector, copied into a local so that the compiler knows the output stores
// (float and uint8_t, which may alias anything) cannot change them.
struct ProjectConsts {
  float R[9], t[3];
  float fx, fy, cx, cy, k1, k2, p1, p2, k3, r2max, umax, vmax;
};

inline bool finite(float a) { return std::fabs(a) <= FLT_MAX; }  // false for ±inf and NaN, like std::isfinite

/** \brief Projector::projectPoint for a chunk of at most kChunk points, written without branches so that it
 * vectorizes: every point goes through the same float operations, in the same order, as projectPoint, and the
 * early returns of projectPoint become selects. Results are bit-identical to projectPoint (which stays the
 * reference), whatever the vector width: only IEEE add/mul/div/compare are used, never contracted into FMA
 * (the ISA-specific copies below enable AVX2 but not FMA, and -std=c++17 implies -ffp-contract=off).
 *
 * The work is split into passes over the chunk, joined by small local arrays (L1-resident):
 *  1. rigid transform, 1/Z and the normalized point (xn, yn), the validity and in-front tests, zc;
 *  2. (distorted model only) r² and the radial factor 1 + k1 r² + k2 r⁴ + k3 r⁶ (Horner);
 *  3. the valid-radius test, the distortion terms, (u, v), the image test and the status;
 *  4. the status narrowed to bytes.
 * In one pass each point is one dependency chain of ~100 cycles (load, 3 mul/add levels, the divide, r², the
 * Horner polynomial, the distortion terms, u, the compares, the selects) and the out-of-order window (its FP
 * scheduler) holds little more than one iteration's worth of waiting instructions, so the loop ran at the
 * chain's latency (≈ 35 cycles per 16 points with AVX-512) rather than at the FP units' throughput (≈ 15).
 * Each pass alone is a short chain, so the core overlaps several iterations: ≈ 20 % faster overall here;
 * 512 points per chunk was best (256: a few % slower, 1024: the local arrays start to crowd L1).
 *
 * The status is kept as int32 lanes in a local array and narrowed to bytes in a last loop: with a uint8_t store
 * in an arithmetic loop GCC picks a vectorization factor of 16 lanes (one byte vector), i.e. four float vectors
 * per quantity, which runs out of registers and spills most intermediates to the stack. With the int32 array
 * every vector of the arithmetic loops holds one float per lane. */
constexpr std::ptrdiff_t kChunk = 512;

template <bool kDistorted, bool kK3, std::ptrdiff_t kStride>
__attribute__((always_inline)) inline void projectChunk(const ProjectConsts& P, const float* xs, const float* ys,
                                                        const float* zs, std::ptrdiff_t stride, std::ptrdiff_t n,
                                                        float* __restrict u, float* __restrict v,
                                                        float* __restrict zc, std::uint8_t* __restrict status) {
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  const std::ptrdiff_t s = kStride > 0 ? kStride : stride;
  alignas(64) float xnb[kChunk], ynb[kChunk], r2b[kDistorted ? kChunk : 1], radb[kDistorted ? kChunk : 1];
  alignas(64) std::int32_t st[kChunk];  // pass 1: valid | front << 1; pass 3: the status
  // Copies of the constants in locals: the compiler then keeps them in registers (broadcast once).
  const float R0 = P.R[0], R1 = P.R[1], R2 = P.R[2], R3 = P.R[3], R4 = P.R[4], R5 = P.R[5], R6 = P.R[6],
              R7 = P.R[7], R8 = P.R[8], t0 = P.t[0], t1 = P.t[1], t2 = P.t[2];
  const float fx = P.fx, fy = P.fy, cx = P.cx, cy = P.cy, k1 = P.k1, k2 = P.k2, k3 = P.k3, p1 = P.p1, p2 = P.p2;
  const float r2max = P.r2max, umax = P.umax, vmax = P.vmax;
  // Pass 1: transform, 1/Z, normalized point, validity and in-front flags, zc.
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const float x = xs[i * s], y = ys[i * s], z = zs[i * s];
    const bool valid = (z > 0.0f) & finite(x) & finite(y) & finite(z);
    const float X = R0 * x + R1 * y + R2 * z + t0;
    const float Y = R3 * x + R4 * y + R5 * z + t1;
    const float Z = R6 * x + R7 * y + R8 * z + t2;
    const bool front = Z > 1e-6f;
    const float iz = 1.0f / Z;
    xnb[i] = X * iz;
    ynb[i] = Y * iz;
    zc[i] = valid ? Z : nan;
    st[i] = static_cast<std::int32_t>(valid) | static_cast<std::int32_t>(front) << 1;
  }
  // Pass 2: r² and the radial factor (the Horner chain, the longest part), for the distorted model only.
  if (kDistorted) {
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      const float xn = xnb[i], yn = ynb[i];
      const float r2 = xn * xn + yn * yn;
      r2b[i] = r2;
      radb[i] = kK3 ? radialFactor(r2, k1, k2, k3) : radialFactorNoK3(r2, k1, k2);
    }
  }
  // Pass 3: distortion terms, pixel, image test, selects and status.
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const float xn = xnb[i], yn = ynb[i];
    const bool valid = (st[i] & 1) != 0;
    const bool projected = st[i] == 3;  // valid and in front
    const float r2 = kDistorted ? r2b[i] : xn * xn + yn * yn;
    const bool within = !(r2 > r2max);
    float xd = xn, yd = yn;
    if (kDistorted) distortWithRadial(xn, yn, r2, radb[i], p1, p2, xd, yd);
    const float uu = fx * xd + cx;
    const float vv = fy * yd + cy;
    const bool shown = projected & within;
    const bool inside = (uu >= 0.0f) & (uu <= umax) & (vv >= 0.0f) & (vv <= vmax);
    u[i] = shown ? uu : nan;
    v[i] = shown ? vv : nan;
    st[i] = static_cast<std::int32_t>(valid) + static_cast<std::int32_t>(shown & inside);
  }
  for (std::ptrdiff_t i = 0; i < n; ++i) status[i] = static_cast<std::uint8_t>(st[i]);  // pass 4
}

template <bool kDistorted, bool kK3, std::ptrdiff_t kStride>
__attribute__((always_inline)) inline void projectRange(const ProjectConsts& P, const XyzView& pts, float* u, float* v,
                                                        float* zc, std::uint8_t* status) {
  const auto n = static_cast<std::ptrdiff_t>(pts.size());
  const std::ptrdiff_t s = pts.stride;
  for (std::ptrdiff_t i0 = 0; i0 < n; i0 += kChunk) {
    const std::ptrdiff_t m = std::min(kChunk, n - i0);
    projectChunk<kDistorted, kK3, kStride>(P, pts.x + i0 * s, pts.y + i0 * s, pts.z + i0 * s, s, m, u + i0,
                                           v + i0, zc + i0, status + i0);
  }
}

/// The whole batch for one instruction set: every template case inlined into one function, which the
/// target attribute then compiles for that ISA. A calibration with k3 = 0 (the usual one: Bouguet's toolbox
/// and many OpenCV users fix it) takes the radial polynomial without that term, which gives the same bits.
#define TRICAM_PROJECT_ALL(NAME, ATTR)                                                                      \
  ATTR void NAME(const ProjectConsts& P, bool distorted, const XyzView& pts, float* u, float* v, float* zc, \
                 std::uint8_t* status) {                                                                    \
    if (distorted && P.k3 != 0.0f) {                                                                        \
      if (pts.stride == 1)                                                                                  \
        projectRange<true, true, 1>(P, pts, u, v, zc, status);                                              \
      else                                                                                                  \
        projectRange<true, true, 0>(P, pts, u, v, zc, status);                                              \
    } else if (distorted) {                                                                                 \
      if (pts.stride == 1)                                                                                  \
        projectRange<true, false, 1>(P, pts, u, v, zc, status);                                             \
      else                                                                                                  \
        projectRange<true, false, 0>(P, pts, u, v, zc, status);                                             \
    } else {                                                                                                \
      if (pts.stride == 1)                                                                                  \
        projectRange<false, false, 1>(P, pts, u, v, zc, status);                                            \
      else                                                                                                  \
        projectRange<false, false, 0>(P, pts, u, v, zc, status);                                            \
    }                                                                                                       \
  }

TRICAM_PROJECT_ALL(projectAllBase, )
#if defined(__x86_64__) && defined(__GNUC__)
// AVX2 and AVX-512 without FMA: 8 and 16 lanes, the same rounding as the SSE2 and scalar code. AVX-512's mask
// registers make the selects and the compare chains single instructions (about 2.3x faster than AVX2 here).
TRICAM_PROJECT_ALL(projectAllAvx2, TRICAM_TARGET_AVX2)
TRICAM_PROJECT_ALL(projectAllAvx512, TRICAM_TARGET_AVX512)
#endif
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
  ProjectConsts P;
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
#if defined(__x86_64__) && defined(__GNUC__)
  switch (detail::simdLevel()) {
    case 2: projectAllAvx512(P, distorted_, pts, u, v, zc, status); return;
    case 1: projectAllAvx2(P, distorted_, pts, u, v, zc, status); return;
    default: break;
  }
#endif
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
