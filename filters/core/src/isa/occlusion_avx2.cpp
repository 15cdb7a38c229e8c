// The improved occlusion scan with AVX2: an 8-lane row pre-pass, and the portable scan compiled for AVX2 with
// occluded runs tested 8 points at a time.
#include "../occlusion_scan.h"
#include "dispatch.h"

#if TRICAM_X86
namespace tricam {
namespace {

/// hiddenRunAvx512 with 8 lanes for the AVX2 copy of the portable scan (the same float operations).
TRICAM_TARGET_AVX2 inline int hiddenRunAvx2(const Chunk& c, int x, int cn, const Segment& cur,
                                                         const Segment* old, int nold, float m, float min_parallax) {
  const __m256 min_par = _mm256_set1_ps(min_parallax);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  auto hides = [&](const Segment& g, __m256 k, __m256 par) TRICAM_TARGET_AVX2 {
    const __m256 inside = _mm256_and_ps(_mm256_cmp_ps(k, _mm256_set1_ps(g.lo - m), _CMP_GT_OQ),
                                        _mm256_cmp_ps(k, _mm256_set1_ps(g.hi + m), _CMP_LT_OQ));
    return _mm256_movemask_ps(
        _mm256_and_ps(inside, _mm256_cmp_ps(_mm256_sub_ps(_mm256_set1_ps(g.offset), par), min_par, _CMP_GT_OQ)));
  };
  for (; x < cn; x += 8) {
    // Lanes past the chunk's buffers are not loaded (their valid bits are 0).
    const __m256i in = _mm256_cmpgt_epi32(_mm256_set1_epi32(kChunk - x), lane);
    const __m256 k = _mm256_maskload_ps(c.keys() + x, in), par = _mm256_maskload_ps(c.pars + x, in);
    unsigned hidden = static_cast<unsigned>(hides(cur, k, par));
    for (int s = 0; s < nold; ++s) hidden |= static_cast<unsigned>(hides(old[s], k, par));
    const unsigned seen = bits16(c.valid, x) & 0xffu & ~hidden;
    if (seen != 0) return std::min(x + __builtin_ctz(seen), cn);
  }
  return cn;
}

/// rangeMax with 8 lanes for the AVX2 scan ([a, a + 8) and [b − 8, b) overlap as needed; max is exact).
TRICAM_TARGET_AVX2 inline float rangeMaxAvx2(const float* pars, int a, int b) {
  if (b - a < 8) {
    float r = pars[a];
    for (++a; a < b; ++a) r = std::max(r, pars[a]);
    return r;
  }
  __m256 m = _mm256_max_ps(_mm256_loadu_ps(pars + a), _mm256_loadu_ps(pars + b - 8));
  for (a += 8; a < b - 8; a += 8) m = _mm256_max_ps(m, _mm256_loadu_ps(pars + a));
  __m128 h = _mm_max_ps(_mm256_castps256_ps128(m), _mm256_extractf128_ps(m, 1));
  h = _mm_max_ps(h, _mm_movehl_ps(h, h));
  h = _mm_max_ss(h, _mm_shuffle_ps(h, h, 1));
  return _mm_cvtss_f32(h);
}

/// Points e … e + 7 of a row (`line` points at its point 0, `dir` = ±1 its step in memory), of which the first
/// `count` exist (e ≥ 0); the other lanes are 0 and are not read.
TRICAM_TARGET_AVX2 inline __m256 loadPoints8(const float* line, int dir, int e, int count) {
  count = std::min(std::max(count, 0), 8);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  if (dir > 0) {
    if (count == 8) return _mm256_loadu_ps(line + e);
    return _mm256_maskload_ps(line + e, _mm256_cmpgt_epi32(_mm256_set1_epi32(count), lane));
  }
  // Reversed: memory lane L holds point e + 7 − L; load forwards (lanes 8 − count … 7), then reverse the lanes.
  const __m256i reverse = _mm256_setr_epi32(7, 6, 5, 4, 3, 2, 1, 0);
  const __m256 v = count == 8 ? _mm256_loadu_ps(line - (e + 7))
                              : _mm256_maskload_ps(line - (e + 7),
                                                   _mm256_cmpgt_epi32(lane, _mm256_set1_epi32(7 - count)));
  return _mm256_permutevar8x32_ps(v, reverse);
}

/// loadPoints8 of depths, NaN in the lanes past the row's end (a missing neighbour then compares false).
TRICAM_TARGET_AVX2 inline __m256 loadDepths8(const float* line, int dir, int e, int count) {
  const __m256 d = loadPoints8(line, dir, e, count);
  if (count >= 8) return d;
  const __m256i in_row = _mm256_cmpgt_epi32(_mm256_set1_epi32(count), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
  return _mm256_blendv_ps(_mm256_set1_ps(std::numeric_limits<float>::quiet_NaN()), d, _mm256_castsi256_ps(in_row));
}

/// Lanes [lo₇, hi₀ … hi₆]: each lane's predecessor when lo and hi are consecutive blocks.
TRICAM_TARGET_AVX2 inline __m256 previousLanes(__m256 lo, __m256 hi) {
  const __m256 t = _mm256_permute2f128_ps(lo, hi, 0x21);  // [lo₄ … lo₇, hi₀ … hi₃]
  return _mm256_castsi256_ps(_mm256_alignr_epi8(_mm256_castps_si256(hi), _mm256_castps_si256(t), 12));
}

/// Lanes [lo₁ … lo₇, hi₀]: each lane's successor.
TRICAM_TARGET_AVX2 inline __m256 nextLanes(__m256 lo, __m256 hi) {
  const __m256 t = _mm256_permute2f128_ps(lo, hi, 0x21);
  return _mm256_castsi256_ps(_mm256_alignr_epi8(_mm256_castps_si256(t), _mm256_castps_si256(lo), 4));
}

/** \brief prepPortable for a row (stride ±1) with AVX2, 8 points at a time, the way prepAvx512 does it with 16:
 * the same float operations on the same operands (the AVX2 target has no FMA, so nothing is contracted), and
 * the same bits as prepPortable: valid, outlier (valid points nearer than both row neighbours by the guard;
 * a missing neighbour makes the comparison false) and in order. A point's row neighbours come from the
 * neighbouring blocks. kTolerance as in prepAvx512. */
template <bool kQuantize, bool kGuard, bool kTolerance>
TRICAM_TARGET_AVX2 inline void prepAvx2(const float* line_key, const float* line_depth, int dir, int i0, int cn,
                                           int n, const PrepParams& q, float last_key, Chunk& c) {
  const __m256 sign = _mm256_set1_ps(q.sign), fp = _mm256_set1_ps(q.footprint), m = _mm256_set1_ps(q.m);
  const __m256 tol = _mm256_set1_ps(q.tolerance), join = _mm256_set1_ps(q.join), keep = _mm256_set1_ps(q.keep);
  const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
  const __m256 fmax = _mm256_set1_ps(std::numeric_limits<float>::max());
  const bool sign_is_one = q.sign == 1.0f;
  __m256 pos = _mm256_add_ps(_mm256_set1_ps(static_cast<float>(i0)), _mm256_setr_ps(0, 1, 2, 3, 4, 5, 6, 7));
  __m256 prev_k = _mm256_set1_ps(last_key);  // lane 7: the key of the point before the block
  unsigned prev_valid = finiteKey(last_key);
  // Depth and depth · keep of the previous block, this one; NaN where a row neighbour is missing.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  __m256 prev_dk = _mm256_set1_ps(nan), cur_d = prev_dk, cur_dk = prev_dk;
  if (kGuard) {
    if (i0 > 0) prev_dk = _mm256_mul_ps(_mm256_set1_ps(line_depth[(i0 - 1) * dir]), keep);
    cur_d = loadDepths8(line_depth, dir, i0, n - i0);
    cur_dk = _mm256_mul_ps(cur_d, keep);
  }
  for (int w = 0; w < kWords; ++w) c.valid[w] = c.outlier[w] = c.in_order[w] = 0;
  auto* const valid_bytes = reinterpret_cast<unsigned char*>(c.valid);  // bits 8b … 8b + 7: byte b (little-endian)
  auto* const outlier_bytes = reinterpret_cast<unsigned char*>(c.outlier);
  auto* const in_order_bytes = reinterpret_cast<unsigned char*>(c.in_order);
  for (int b = 0; b * 8 < cn; ++b) {
    const int e = i0 + b * 8;  // line point of lane 0
    const int count = std::min(cn - b * 8, 8);
    const unsigned in_chunk = (1u << count) - 1u;
    const __m256 kv = loadPoints8(line_key, dir, e, count);
    const __m256 raw = sign_is_one ? kv : _mm256_mul_ps(sign, kv);
    const unsigned valid =
        static_cast<unsigned>(_mm256_movemask_ps(_mm256_cmp_ps(_mm256_and_ps(raw, abs_mask), fmax, _CMP_LE_OQ))) &
        in_chunk;
    __m256 k = raw;
    if (kQuantize) k = _mm256_mul_ps(sign, _mm256_floor_ps(_mm256_add_ps(kv, _mm256_set1_ps(0.5f))));
    _mm256_store_ps(c.keys() + b * 8, k);  // (the scan reads valid points' keys only)
    _mm256_store_ps(c.pars + b * 8, _mm256_sub_ps(raw, _mm256_mul_ps(fp, pos)));
    pos = _mm256_add_ps(pos, _mm256_set1_ps(8.0f));
    unsigned outlier = 0;
    if (kGuard) {
      const __m256 next_d = loadDepths8(line_depth, dir, e + 8, n - e - 8);  // (NaN past the row's end)
      const __m256 next_dk = _mm256_mul_ps(next_d, keep);
      const __m256 nearer = _mm256_and_ps(_mm256_cmp_ps(cur_d, previousLanes(prev_dk, cur_dk), _CMP_LT_OQ),
                                          _mm256_cmp_ps(cur_d, nextLanes(cur_dk, next_dk), _CMP_LT_OQ));
      outlier = static_cast<unsigned>(_mm256_movemask_ps(nearer)) & valid;
      prev_dk = cur_dk;
      cur_d = next_d;
      cur_dk = next_dk;
    }
    const __m256 kp = previousLanes(prev_k, k);  // the predecessors' keys
    const unsigned kp_valid = ((valid << 1) | prev_valid) & 0xffu;
    prev_k = k;
    prev_valid = valid >> 7;
    __m256 ordered = _mm256_and_ps(_mm256_cmp_ps(k, _mm256_add_ps(kp, m), _CMP_NLT_UQ),
                                   _mm256_cmp_ps(_mm256_sub_ps(k, kp), join, _CMP_LE_OQ));
    if (kTolerance) ordered = _mm256_and_ps(ordered, _mm256_cmp_ps(k, _mm256_sub_ps(kp, tol), _CMP_GE_OQ));
    const unsigned in_order = static_cast<unsigned>(_mm256_movemask_ps(ordered)) & valid & kp_valid & ~outlier;
    valid_bytes[b] = static_cast<unsigned char>(valid);
    outlier_bytes[b] = static_cast<unsigned char>(outlier);
    in_order_bytes[b] = static_cast<unsigned char>(in_order);
  }
}

/// The portable kernels compiled for AVX2 (wider auto-vectorized pre-pass; AVX2 implies no FMA, so the same
/// float operations as the baseline copy).
template <bool kQuantize, int kStride>
TRICAM_TARGET_AVX2 void improvedRowsAvx2(const float* key, float sign, const float* depth,
                                                      std::uint8_t* status, int width, int height,
                                                      const OcclusionParams& p, float footprint) {
  improvedRows<kQuantize, kStride, false, true>(key, sign, depth, status, width, height, p, footprint);
}

}  // namespace

namespace isa {
void addOcclusionAvx2(Kernels& k) {
  k.improved_rows[0][0] = improvedRowsAvx2<false, 1>;
  k.improved_rows[0][1] = improvedRowsAvx2<false, -1>;
  k.improved_rows[1][0] = improvedRowsAvx2<true, 1>;
  k.improved_rows[1][1] = improvedRowsAvx2<true, -1>;
}
}  // namespace isa
}  // namespace tricam
#endif
