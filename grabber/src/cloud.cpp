#include <tricam/cloud.h>

#include <cfloat>
#include <cmath>
#include <limits>

#include "bilinear_impl.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tricam {

namespace {

inline bool finite(float a) { return std::fabs(a) <= FLT_MAX; }  // false for ±inf and NaN, like std::isfinite

/// Sizes `out` and writes every point's xyz (NaN where the depth is invalid), then `extra(i, point)` for the
/// other fields, in one pass over the cloud. Fields other than x, y, z and those `extra` sets are not touched.
/// Points before `first` are left for the caller to write (the cloud is sized for all of them).
template <typename PointT, typename Extra>
void fill(const XyzView& xyz, pcl::PointCloud<PointT>& out, Extra extra, std::size_t first = 0) {
  const std::size_t n = xyz.size();
  if (out.size() != n) out.resize(n);
  out.width = static_cast<std::uint32_t>(xyz.width);
  out.height = static_cast<std::uint32_t>(xyz.height);
  out.is_dense = false;
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  const float* const xs = xyz.x;
  const float* const ys = xyz.y;
  const float* const zs = xyz.z;
  const std::ptrdiff_t s = xyz.stride;
  PointT* const pts = out.points.data();
  std::size_t i = first;
#if defined(__SSE2__)
  if (s == 1) {  // planar input: four points at a time (x, y, z are the first three floats of every PCL point)
    const __m128 vnan = _mm_set1_ps(nan), zero = _mm_setzero_ps(), fmax = _mm_set1_ps(FLT_MAX);
    const __m128 absmask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    for (; i + 4 <= n; i += 4) {
      const __m128 x = _mm_loadu_ps(xs + i), y = _mm_loadu_ps(ys + i), z = _mm_loadu_ps(zs + i);
      __m128 ok = _mm_and_ps(_mm_cmpgt_ps(z, zero), _mm_cmple_ps(_mm_and_ps(z, absmask), fmax));
      ok = _mm_and_ps(ok, _mm_and_ps(_mm_cmple_ps(_mm_and_ps(x, absmask), fmax),
                                     _mm_cmple_ps(_mm_and_ps(y, absmask), fmax)));
      const __m128 X = _mm_or_ps(_mm_and_ps(ok, x), _mm_andnot_ps(ok, vnan));
      const __m128 Y = _mm_or_ps(_mm_and_ps(ok, y), _mm_andnot_ps(ok, vnan));
      const __m128 Z = _mm_or_ps(_mm_and_ps(ok, z), _mm_andnot_ps(ok, vnan));
      const __m128 xy01 = _mm_unpacklo_ps(X, Y), xy23 = _mm_unpackhi_ps(X, Y);
      PointT* const p = pts + i;
      _mm_storel_pi(reinterpret_cast<__m64*>(&p[0].x), xy01);
      _mm_storeh_pi(reinterpret_cast<__m64*>(&p[1].x), xy01);
      _mm_storel_pi(reinterpret_cast<__m64*>(&p[2].x), xy23);
      _mm_storeh_pi(reinterpret_cast<__m64*>(&p[3].x), xy23);
      _mm_store_ss(&p[0].z, Z);
      _mm_store_ss(&p[1].z, _mm_shuffle_ps(Z, Z, _MM_SHUFFLE(1, 1, 1, 1)));
      _mm_store_ss(&p[2].z, _mm_shuffle_ps(Z, Z, _MM_SHUFFLE(2, 2, 2, 2)));
      _mm_store_ss(&p[3].z, _mm_shuffle_ps(Z, Z, _MM_SHUFFLE(3, 3, 3, 3)));
      for (int j = 0; j < 4; ++j) extra(i + j, p[j]);
    }
  }
#endif
  for (; i < n; ++i) {
    const std::ptrdiff_t k = static_cast<std::ptrdiff_t>(i) * s;
    const float x = xs[k], y = ys[k], z = zs[k];
    const bool ok = (z > 0.0f) & finite(z) & finite(x) & finite(y);  // branch-free select
    PointT& p = pts[i];
    p.x = ok ? x : nan;
    p.y = ok ? y : nan;
    p.z = ok ? z : nan;
    extra(i, p);
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
// GCC 12's own AVX-512 headers trip -Wuninitialized (their _mm512_undefined_* placeholders).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
/** \brief The PointXYZRGBA cloud from planar x, y, z and packed colours, 16 points at a time with AVX-512:
 * whole points, two per 64-byte store — (x, y, z, 1, rgba, 0, 0, 0) each, i.e. what `fill` writes plus PCL's
 * 1 in data[3] and zeros in the struct's padding — instead of one store per field. Points [0, n) with n a
 * multiple of 16; `dst` is the first point's first float. The same values as the scalar path (selects only). */
TRICAM_TARGET_AVX512 void writeXyzRgbaAvx512(const float* xs, const float* ys, const float* zs,
                                             const std::uint32_t* rgba, std::size_t n, float* dst) {
  const __m512 vnan = _mm512_set1_ps(std::numeric_limits<float>::quiet_NaN()), one = _mm512_set1_ps(1.0f);
  const __m512 zero = _mm512_setzero_ps(), fmax = _mm512_set1_ps(FLT_MAX);
  // Pair (4k + 2h, 4k + 2h + 1) takes 128-bit block k of the two (x, y, z, 1) vectors built below, and the
  // colours of those points (into lanes 4 and 12).
  const __m512i pick_xyzw[4] = {
      _mm512_setr_epi32(0, 1, 2, 3, 0, 0, 0, 0, 16, 17, 18, 19, 0, 0, 0, 0),
      _mm512_setr_epi32(4, 5, 6, 7, 0, 0, 0, 0, 20, 21, 22, 23, 0, 0, 0, 0),
      _mm512_setr_epi32(8, 9, 10, 11, 0, 0, 0, 0, 24, 25, 26, 27, 0, 0, 0, 0),
      _mm512_setr_epi32(12, 13, 14, 15, 0, 0, 0, 0, 28, 29, 30, 31, 0, 0, 0, 0)};
  const __m512i second = _mm512_setr_epi32(0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0);
  for (std::size_t i = 0; i < n; i += 16) {
    const __m512 x = _mm512_loadu_ps(xs + i), y = _mm512_loadu_ps(ys + i), z = _mm512_loadu_ps(zs + i);
    // Valid: z > 0 and x, y, z finite (|a| <= FLT_MAX is false for NaN and ±inf), as `finite` in `fill`.
    const __mmask16 ok = _mm512_cmp_ps_mask(z, zero, _CMP_GT_OQ) &
                         _mm512_cmp_ps_mask(_mm512_abs_ps(z), fmax, _CMP_LE_OQ) &
                         _mm512_cmp_ps_mask(_mm512_abs_ps(x), fmax, _CMP_LE_OQ) &
                         _mm512_cmp_ps_mask(_mm512_abs_ps(y), fmax, _CMP_LE_OQ);
    const __m512 X = _mm512_mask_mov_ps(vnan, ok, x), Y = _mm512_mask_mov_ps(vnan, ok, y);
    const __m512 Z = _mm512_mask_mov_ps(vnan, ok, z);
    const __m512 xy_lo = _mm512_unpacklo_ps(X, Y), xy_hi = _mm512_unpackhi_ps(X, Y);  // per 128-bit block k:
    const __m512 zw_lo = _mm512_unpacklo_ps(Z, one), zw_hi = _mm512_unpackhi_ps(Z, one);  // points 4k .. 4k+3
    const __m512 p[4] = {_mm512_shuffle_ps(xy_lo, zw_lo, 0x44), _mm512_shuffle_ps(xy_lo, zw_lo, 0xEE),
                         _mm512_shuffle_ps(xy_hi, zw_hi, 0x44), _mm512_shuffle_ps(xy_hi, zw_hi, 0xEE)};
    const __m512i c = _mm512_loadu_si512(rgba + i);
    float* const out = dst + 8 * i;
    for (int k = 0; k < 4; ++k)
      for (int h = 0; h < 2; ++h) {
        const int a = 4 * k + 2 * h;  // first point of the pair
        const __m512 xyzw = _mm512_permutex2var_ps(p[2 * h], pick_xyzw[k], p[2 * h + 1]);
        const __m512i idx = _mm512_add_epi32(_mm512_set1_epi32(a), second);  // lane 4: a, lane 12: a + 1
        const __m512i col = _mm512_maskz_permutexvar_epi32(0x1010, idx, c);
        _mm512_storeu_ps(out + 8 * a, _mm512_mask_mov_ps(xyzw, 0xF0F0, _mm512_castsi512_ps(col)));
      }
  }
}

/// writeXyzRgbaAvx512 with AVX2, 8 points at a time: one 32-byte store per point (x, y, z, 1, rgba, 0, 0, 0).
/// Points [0, n) with n a multiple of 8. The same values as the scalar path (selects only).
__attribute__((target("avx2"))) void writeXyzRgbaAvx2(const float* xs, const float* ys, const float* zs,
                                                      const std::uint32_t* rgba, std::size_t n, float* dst) {
  const __m256 vnan = _mm256_set1_ps(std::numeric_limits<float>::quiet_NaN()), one = _mm256_set1_ps(1.0f);
  const __m256 zero = _mm256_setzero_ps(), fmax = _mm256_set1_ps(FLT_MAX);
  const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
  for (std::size_t i = 0; i < n; i += 8) {
    const __m256 x = _mm256_loadu_ps(xs + i), y = _mm256_loadu_ps(ys + i), z = _mm256_loadu_ps(zs + i);
    // Valid: z > 0 and x, y, z finite (|a| <= FLT_MAX is false for NaN and ±inf), as `finite` in `fill`.
    __m256 ok = _mm256_and_ps(_mm256_cmp_ps(z, zero, _CMP_GT_OQ),
                              _mm256_cmp_ps(_mm256_and_ps(z, abs_mask), fmax, _CMP_LE_OQ));
    ok = _mm256_and_ps(ok, _mm256_and_ps(_mm256_cmp_ps(_mm256_and_ps(x, abs_mask), fmax, _CMP_LE_OQ),
                                         _mm256_cmp_ps(_mm256_and_ps(y, abs_mask), fmax, _CMP_LE_OQ)));
    const __m256 X = _mm256_blendv_ps(vnan, x, ok), Y = _mm256_blendv_ps(vnan, y, ok);
    const __m256 Z = _mm256_blendv_ps(vnan, z, ok);
    // Per 128-bit half h: points 4h .. 4h + 3 as (x, y, z, 1).
    const __m256 xy_lo = _mm256_unpacklo_ps(X, Y), xy_hi = _mm256_unpackhi_ps(X, Y);
    const __m256 zw_lo = _mm256_unpacklo_ps(Z, one), zw_hi = _mm256_unpackhi_ps(Z, one);
    const __m256 p[4] = {_mm256_shuffle_ps(xy_lo, zw_lo, 0x44), _mm256_shuffle_ps(xy_lo, zw_lo, 0xEE),
                         _mm256_shuffle_ps(xy_hi, zw_hi, 0x44), _mm256_shuffle_ps(xy_hi, zw_hi, 0xEE)};
    float* const out = dst + 8 * i;
    for (int h = 0; h < 2; ++h)
      for (int k = 0; k < 4; ++k) {
        const int a = 4 * h + k;  // point a of the 8: half h of p[k]
        const __m128 xyzw = h ? _mm256_extractf128_ps(p[k], 1) : _mm256_castps256_ps128(p[k]);
        const __m128 col = _mm_castsi128_ps(_mm_cvtsi32_si128(static_cast<int>(rgba[i + a])));
        _mm256_storeu_ps(out + 8 * a, _mm256_insertf128_ps(_mm256_castps128_ps256(xyzw), col, 1));
      }
  }
}
#pragma GCC diagnostic pop
#endif

}  // namespace

void toPointCloud(const XyzView& xyz, const FusedFrame& fused, pcl::PointCloud<pcl::PointXYZRGBA>& out) {
  const std::uint32_t* const rgba = fused.rgba.data();
#if defined(__x86_64__) && defined(__GNUC__)
  static_assert(sizeof(pcl::PointXYZRGBA) == 32, "PointXYZRGBA: x, y, z, 1, then rgba and padding");
  const std::size_t n = xyz.size();
  if (xyz.stride == 1 && detail::simdLevel() >= 2 && fused.rgba.size() >= n && n >= 16) {
    fill(xyz, out, [rgba](std::size_t i, pcl::PointXYZRGBA& p) { p.rgba = rgba[i]; }, n / 16 * 16);
    writeXyzRgbaAvx512(xyz.x, xyz.y, xyz.z, rgba, n / 16 * 16, reinterpret_cast<float*>(out.points.data()));
    return;
  }
  if (xyz.stride == 1 && detail::simdLevel() == 1 && fused.rgba.size() >= n && n >= 8) {
    fill(xyz, out, [rgba](std::size_t i, pcl::PointXYZRGBA& p) { p.rgba = rgba[i]; }, n / 8 * 8);
    writeXyzRgbaAvx2(xyz.x, xyz.y, xyz.z, rgba, n / 8 * 8, reinterpret_cast<float*>(out.points.data()));
    return;
  }
#endif
  fill(xyz, out, [rgba](std::size_t i, pcl::PointXYZRGBA& p) { p.rgba = rgba[i]; });
}

void toPointCloud(const XyzView& xyz, const FusedFrame& fused, const float* amplitude, const float* confidence,
                  pcl::PointCloud<PointFused>& out) {
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  const std::uint32_t* const rgba = fused.rgba.data();
  const std::uint8_t* const vis = fused.visible.data();
  const std::uint8_t* const occ = fused.occluded.data();
  const std::uint8_t* const src = fused.source.data();
  fill(xyz, out, [&](std::size_t i, PointFused& p) {
    p.rgba = rgba[i];
    p.visible = vis[i];
    p.occluded = occ[i];
    p.source = src[i];
    p.amplitude = amplitude ? amplitude[i] : nan;
    p.confidence = confidence ? confidence[i] : nan;
  });
}

void toPointCloud(const XyzView& xyz, pcl::PointCloud<pcl::PointXYZ>& out) {
  fill(xyz, out, [](std::size_t, pcl::PointXYZ&) {});
}

}  // namespace tricam
