// Pass 3 of the fusion's colouring (bilinear colour from each point's source camera) with AVX2, for identical
// 3- or 4-channel cameras.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "../sampler.h"
#include "dispatch.h"
#include "target.h"

#if TRICAM_X86
namespace tricam {
namespace {

using isa::SamplerTables;

/// One group of 8 points of sampleAllAvx2 between its steps: weights (in step 3's lane order), the 8-byte runs
/// of rows y0 and y0 + 1 (points 0–3 and 4–7), which points are sampled, and how many are in range.
struct Avx2Group {
  __m256 w00, w01, w10, w11;
  __m256i r0a, r0b, r1a, r1b;
  unsigned sampled;
  int m;
};

/// Steps 1 and 2 of sampleAllAvx2 for points i0 … i0 + 7 (see there).
template <int C>
TRICAM_TARGET_AVX2 __attribute__((always_inline)) inline void fetchAvx2(const SamplerTables& t, int c0,
                                                                     const float* const* cu, const float* const* cv,
                                                                     const std::uint8_t* src, std::size_t n,
                                                                     std::size_t i0, Avx2Group& g) {
  const __m256i order = _mm256_setr_epi32(0, 1, 4, 5, 2, 3, 6, 7);
  const __m256 one = _mm256_set1_ps(1.0f);
  g.m = static_cast<int>(std::min<std::size_t>(8, n - i0));
  std::uint64_t s8 = 0;  // the sources of the 8 points (0 past the end)
  if (g.m == 8)
    std::memcpy(&s8, src + i0, 8);  // (a constant size: one load, not a library call)
  else
    std::memcpy(&s8, src + i0, static_cast<std::size_t>(g.m));
  const std::uint8_t* base[8];
  unsigned sampled = 0;
  __m256 u, v;
  const std::uint64_t first = s8 & 0xff;
  if (g.m == 8 && first != 0 && t.sampled[first] && s8 == first * 0x0101010101010101ull) {  // one camera: usual
    const int c = static_cast<int>(first) - 1;
    u = _mm256_loadu_ps(cu[c] + i0);
    v = _mm256_loadu_ps(cv[c] + i0);
    for (int j = 0; j < 8; ++j) base[j] = reinterpret_cast<const std::uint8_t*>(t.base[c]);
    sampled = 0xff;
  } else {
    float us[8], vs[8];
    for (int j = 0; j < 8; ++j) {
      const int s = static_cast<int>((s8 >> (8 * j)) & 0xff);  // source ≤ 8
      us[j] = vs[j] = 0.0f;
      base[j] = reinterpret_cast<const std::uint8_t*>(t.dummy);
      if (s != 0 && t.sampled[s]) {
        us[j] = cu[s - 1][i0 + j];
        vs[j] = cv[s - 1][i0 + j];
        base[j] = reinterpret_cast<const std::uint8_t*>(t.base[s - 1]);
        sampled |= 1u << j;
      }
    }
    u = _mm256_setr_ps(us[0], us[1], us[2], us[3], us[4], us[5], us[6], us[7]);
    v = _mm256_setr_ps(vs[0], vs[1], vs[2], vs[3], vs[4], vs[5], vs[6], vs[7]);
  }
  g.sampled = sampled;
  const __m256i x0 = _mm256_min_epi32(_mm256_cvttps_epi32(u), _mm256_set1_epi32(t.xmax[c0]));
  const __m256i y0 = _mm256_min_epi32(_mm256_cvttps_epi32(v), _mm256_set1_epi32(t.ymax[c0]));
  const __m256i xc = C == 4 ? _mm256_slli_epi32(x0, 2) : _mm256_add_epi32(_mm256_add_epi32(x0, x0), x0);
  alignas(32) std::int32_t off[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(off),
                     _mm256_add_epi32(_mm256_mullo_epi32(y0, _mm256_set1_epi32(t.step[c0])), xc));
  const std::uint8_t* p[8];
  for (int j = 0; j < 8; ++j) p[j] = base[j] + off[j];
  const std::int64_t down = t.down[c0];
  auto load8 = [](const std::uint8_t* a) {
    long long r;
    std::memcpy(&r, a, 8);
    return r;
  };
  // The runs straight into vector registers (through memory, 8-byte stores could not be forwarded to the
  // 32-byte loads).
  g.r0a = _mm256_setr_epi64x(load8(p[0]), load8(p[1]), load8(p[2]), load8(p[3]));
  g.r0b = _mm256_setr_epi64x(load8(p[4]), load8(p[5]), load8(p[6]), load8(p[7]));
  g.r1a = _mm256_setr_epi64x(load8(p[0] + down), load8(p[1] + down), load8(p[2] + down), load8(p[3] + down));
  g.r1b = _mm256_setr_epi64x(load8(p[4] + down), load8(p[5] + down), load8(p[6] + down), load8(p[7] + down));
  // Weights as in the reference, in the lane order of step 3.
  const __m256 fx = _mm256_permutevar8x32_ps(_mm256_sub_ps(u, _mm256_cvtepi32_ps(x0)), order);
  const __m256 fy = _mm256_permutevar8x32_ps(_mm256_sub_ps(v, _mm256_cvtepi32_ps(y0)), order);
  const __m256 gx = _mm256_sub_ps(one, fx), gy = _mm256_sub_ps(one, fy);
  g.w00 = _mm256_mul_ps(gx, gy);
  g.w01 = _mm256_mul_ps(fx, gy);
  g.w10 = _mm256_mul_ps(gx, fy);
  g.w11 = _mm256_mul_ps(fx, fy);
}

/// Step 3 of sampleAllAvx2: the colours of a group, written to rgba[0 … g.m − 1] (0 for unsampled points).
TRICAM_TARGET_AVX2 __attribute__((always_inline)) inline void colourAvx2(const Avx2Group& g, const __m256i* pick0,
                                                                      const __m256i* pick1, std::uint32_t* rgba) {
  if (g.sampled == 0) {
    for (int j = 0; j < g.m; ++j) rgba[j] = 0;
    return;
  }
  const __m256i order = _mm256_setr_epi32(0, 1, 4, 5, 2, 3, 6, 7);
  const __m256i lane_bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
  const __m256 half = _mm256_set1_ps(0.5f);
  __m256i q[3];
  for (int ch = 0; ch < 3; ++ch) {  // B, G, R
    const __m256i s0a = _mm256_shuffle_epi8(g.r0a, pick0[ch]), s0b = _mm256_shuffle_epi8(g.r0b, pick0[ch]);
    const __m256i s1a = _mm256_shuffle_epi8(g.r1a, pick1[ch]), s1b = _mm256_shuffle_epi8(g.r1b, pick1[ch]);
    const __m256 a = _mm256_cvtepi32_ps(_mm256_unpacklo_epi64(s0a, s0b));
    const __m256 b = _mm256_cvtepi32_ps(_mm256_unpackhi_epi64(s0a, s0b));
    const __m256 d = _mm256_cvtepi32_ps(_mm256_unpacklo_epi64(s1a, s1b));
    const __m256 e = _mm256_cvtepi32_ps(_mm256_unpackhi_epi64(s1a, s1b));
    __m256 acc = _mm256_mul_ps(g.w00, a);
    acc = _mm256_add_ps(acc, _mm256_mul_ps(g.w01, b));
    acc = _mm256_add_ps(acc, _mm256_mul_ps(g.w10, d));
    acc = _mm256_add_ps(acc, _mm256_mul_ps(g.w11, e));
    q[ch] = _mm256_cvttps_epi32(_mm256_add_ps(acc, half));  // in [0, 255]
  }
  __m256i out = _mm256_or_si256(_mm256_or_si256(q[0], _mm256_slli_epi32(q[1], 8)),
                                _mm256_or_si256(_mm256_slli_epi32(q[2], 16),
                                                _mm256_set1_epi32(static_cast<int>(0xff000000u))));
  out = _mm256_permutevar8x32_epi32(out, order);  // back to point order
  const __m256i keep =
      _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(static_cast<int>(g.sampled)), lane_bit), lane_bit);
  out = _mm256_and_si256(out, keep);
  if (g.m == 8) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(rgba), out);
  } else {
    alignas(32) std::uint32_t col[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(col), out);
    for (int j = 0; j < g.m; ++j) rgba[j] = col[j];
  }
}

/** \brief Pass 3 with AVX2 for identical 3- or 4-channel cameras (size, row step and channels of camera c0;
 * t filled as for sampleAllAvx512): rgba[i] = sampleBilinearScalar(img[c], u_c[i], v_c[i]) for every i whose
 * source src[i] = c + 1 has t.sampled[src[i]] set, 0 for every other i. 8 points at a time, the same float
 * operations as the reference in the same order, one point per lane:
 *  1. per point (scalar) its camera's u, v and image (u = v = 0 and 8 readable bytes for unsampled points);
 *     x0 = min(⌊u⌋, w − 2), y0 likewise, the byte offset y0·step + C·x0 and the weights (vector);
 *  2. the two 8-byte runs per point, rows y0 and y0 + 1, as in sampleAllAvx512 (row y0 + 1's starts 8 − 2C
 *     bytes early, so neither leaves the image);
 *  3. vpshufb picks channel k of pixels x0 and x0 + 1 of two points per 128-bit lane; unpacking the results of
 *     points 0–3 and 4–7 leaves the points in lane order 0, 1, 4, 5, 2, 3, 6, 7, so the weights are permuted to
 *     that order, and the packed colours back (the permutation is its own inverse).
 * Steps 1 and 2 of the next group are issued before step 3 of this one, so that its loads overlap the maths. */
template <int C>
TRICAM_TARGET_AVX2 void sampleAllAvx2(const SamplerTables& t, int c0, const float* const* cu,
                                                   const float* const* cv, const std::uint8_t* src, std::size_t n,
                                                   std::uint32_t* rgba) {
  static_assert(C == 3 || C == 4, "3 or 4 channels");
  constexpr int kEarly = 8 - 2 * C;  // where pixel x0 starts in row y0 + 1's run
  // Per 128-bit lane (the runs of points 2L in bytes 0..7 and 2L + 1 in bytes 8..15): byte a of both, then
  // byte b of both, each zero-extended to 32 bits.
  alignas(32) std::int8_t controls[6][32];
  for (int ch = 0; ch < 3; ++ch)
    for (int r = 0; r < 2; ++r) {
      const int a = (r ? kEarly : 0) + ch, b = a + C;
      std::int8_t* k = controls[2 * ch + r];
      for (int i = 0; i < 32; ++i) k[i] = -1;
      for (int l = 0; l < 2; ++l) {
        k[16 * l] = static_cast<std::int8_t>(a);
        k[16 * l + 4] = static_cast<std::int8_t>(8 + a);
        k[16 * l + 8] = static_cast<std::int8_t>(b);
        k[16 * l + 12] = static_cast<std::int8_t>(8 + b);
      }
    }
  __m256i pick0[3], pick1[3];
  for (int ch = 0; ch < 3; ++ch) {
    pick0[ch] = _mm256_load_si256(reinterpret_cast<const __m256i*>(controls[2 * ch]));
    pick1[ch] = _mm256_load_si256(reinterpret_cast<const __m256i*>(controls[2 * ch + 1]));
  }
  if (n == 0) return;
  Avx2Group g[2];
  fetchAvx2<C>(t, c0, cu, cv, src, n, 0, g[0]);
  for (std::size_t i0 = 0, k = 0; i0 < n; i0 += 8, k ^= 1) {
    if (i0 + 8 < n) fetchAvx2<C>(t, c0, cu, cv, src, n, i0 + 8, g[k ^ 1]);
    colourAvx2(g[k], pick0, pick1, rgba + i0);
  }
}


bool sampleAvx2(int uniform_channels, const SamplerTables& t, const int* cams, int, const float* const* cu,
                const float* const* cv, const std::uint8_t* src, std::size_t n, std::uint32_t* rgba) {
  if (uniform_channels == 3)
    sampleAllAvx2<3>(t, cams[0], cu, cv, src, n, rgba);
  else if (uniform_channels == 4)
    sampleAllAvx2<4>(t, cams[0], cu, cv, src, n, rgba);
  else
    return false;  // cameras that differ: sampled camera by camera
  return true;
}

}  // namespace

namespace isa {
void addSamplerAvx2(Kernels& k) { k.sample_all = sampleAvx2; }
}  // namespace isa
}  // namespace tricam
#endif
