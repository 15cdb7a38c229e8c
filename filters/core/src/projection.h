// tricam — private: the batch projection's body (Projector::project), shared by the baseline copy in
// mapping.cpp and the instruction-set copies in isa/. Its helpers have internal linkage, so that each copy's
// code stays in its own translation unit.
#pragma once

#include <tricam/core/mapping.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>

namespace tricam {
namespace isa {

// The calibration constants of a Projector, copied into a local so that the compiler knows the output stores
// (float and uint8_t, which may alias anything) cannot change them.
struct ProjectConsts {
  float R[9], t[3];
  float fx, fy, cx, cy, k1, k2, p1, p2, k3, r2max, umax, vmax;
};

}  // namespace isa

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
 * In one pass each point would be one dependency chain of ~100 cycles (load, 3 mul/add levels, the divide, r²,
 * the Horner polynomial, the distortion terms, u, the compares, the selects), longer than the out-of-order
 * window can hide, so the loop would run at the chain's latency rather than at the FP units' throughput. Each
 * pass alone is a short chain, so the core overlaps several iterations. 512 points per chunk keep the local
 * arrays within L1.
 *
 * The status is kept as int32 lanes in a local array and narrowed to bytes in a last loop: with a uint8_t store
 * in an arithmetic loop GCC picks a vectorization factor of 16 lanes (one byte vector), i.e. four float vectors
 * per quantity, which runs out of registers and spills most intermediates to the stack. With the int32 array
 * every vector of the arithmetic loops holds one float per lane. */
constexpr std::ptrdiff_t kChunk = 512;

template <bool kDistorted, bool kK3, std::ptrdiff_t kStride>
__attribute__((always_inline)) inline void projectChunk(const isa::ProjectConsts& P, const float* xs, const float* ys,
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
__attribute__((always_inline)) inline void projectRange(const isa::ProjectConsts& P, const XyzView& pts, float* u, float* v,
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
  ATTR void NAME(const isa::ProjectConsts& P, bool distorted, const XyzView& pts, float* u, float* v, float* zc, \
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

}  // namespace
}  // namespace tricam
