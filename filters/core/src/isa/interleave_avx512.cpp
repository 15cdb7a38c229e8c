#include <cfloat>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "dispatch.h"
#include "target.h"

#if TRICAM_X86
namespace tricam {
namespace isa {

// GCC 12's own AVX-512 headers trip -Wuninitialized (their _mm512_undefined_* placeholders).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
/** \brief The PointXYZRGBA cloud from planar x, y, z and packed colours, 16 points at a time with AVX-512:
 * whole points, two per 64-byte store — (x, y, z, 1, rgba, 0, 0, 0) each, i.e. what `fill` writes plus PCL's
 * 1 in data[3] and zeros in the struct's padding — instead of one store per field. Writes the first
 * count / 16 * 16 points and returns how many; `dst` is the first point's first float. The same values as the scalar path (selects only). */
TRICAM_TARGET_AVX512 std::size_t interleaveAvx512(const float* xs, const float* ys, const float* zs,
                                             const std::uint32_t* rgba, std::size_t count, float* dst) {
  const std::size_t n = count / 16 * 16;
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
    // Valid: z > 0 and x, y, z finite (|a| <= FLT_MAX is false for NaN and ±inf), as in the reference.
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
  return n;
}
#pragma GCC diagnostic pop

void addInterleaveAvx512(Kernels& k) { k.interleave = interleaveAvx512; }

}  // namespace isa
}  // namespace tricam
#endif
