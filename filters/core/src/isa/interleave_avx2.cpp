#include <cfloat>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "dispatch.h"
#include "target.h"

#if TRICAM_X86
namespace tricam {
namespace isa {

/// interleaveAvx512 with AVX2, 8 points at a time: one 32-byte store per point (x, y, z, 1, rgba, 0, 0, 0).
/// Writes the first count / 8 * 8 points and returns how many. The same values as the scalar path (selects only).
TRICAM_TARGET_AVX2 std::size_t interleaveAvx2(const float* xs, const float* ys, const float* zs,
                                                      const std::uint32_t* rgba, std::size_t count, float* dst) {
  const std::size_t n = count / 8 * 8;
  const __m256 vnan = _mm256_set1_ps(std::numeric_limits<float>::quiet_NaN()), one = _mm256_set1_ps(1.0f);
  const __m256 zero = _mm256_setzero_ps(), fmax = _mm256_set1_ps(FLT_MAX);
  const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
  for (std::size_t i = 0; i < n; i += 8) {
    const __m256 x = _mm256_loadu_ps(xs + i), y = _mm256_loadu_ps(ys + i), z = _mm256_loadu_ps(zs + i);
    // Valid: z > 0 and x, y, z finite (|a| <= FLT_MAX is false for NaN and ±inf), as in the reference.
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
  return n;
}

void addInterleaveAvx2(Kernels& k) { k.interleave = interleaveAvx2; }

}  // namespace isa
}  // namespace tricam
#endif
