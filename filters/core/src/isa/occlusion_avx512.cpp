// The improved occlusion scan with AVX-512: a 16-lane row pre-pass, and a scan that takes the in-order stretch
// maxima and tests and marks occluded runs 16 points at a time.
#include "../occlusion_scan.h"
#include "dispatch.h"

#if TRICAM_X86
namespace tricam {
namespace {

// GCC 12's own AVX-512 headers trip -W(maybe-)uninitialized (their _mm512_undefined_* placeholders).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"

/// The first `count` lanes (clamped to 0 … 16).
inline __mmask16 firstLanes(int count) {
  return static_cast<__mmask16>((1u << std::min(std::max(count, 0), 16)) - 1u);
}

/// Points e … e + 15 of a row (`line` points at its point 0, `dir` = ±1 its step in memory), of which the
/// first `count` exist (e ≥ 0); the other lanes are 0 and are not read.
TRICAM_TARGET_AVX512 inline __m512 loadPoints(const float* line, int dir, int e, int count) {
  if (dir > 0) return _mm512_maskz_loadu_ps(firstLanes(count), line + e);
  // Reversed: memory lane L holds point e + 15 − L; load forwards, then reverse the lanes.
  const __mmask16 mem_lanes = static_cast<__mmask16>(firstLanes(count) << (16 - std::min(std::max(count, 0), 16)));
  const __m512 v = _mm512_maskz_loadu_ps(mem_lanes, line - (e + 15));
  return _mm512_permutexvar_ps(_mm512_setr_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0), v);
}

/// finiteKey per lane: not a NaN (quiet 0x01, signalling 0x80) nor an infinity (+0x08, −0x10).
TRICAM_TARGET_AVX512 inline __mmask16 finiteLanes(__m512 x) {
  return static_cast<__mmask16>(~_mm512_fpclass_ps_mask(x, 0x01 | 0x80 | 0x08 | 0x10));
}

/// Sixteen consecutive lanes of the blocks `lo`, `hi` laid end to end, starting at lane kShift of `lo`.
template <int kShift>
TRICAM_TARGET_AVX512 inline __m512 shifted(__m512 lo, __m512 hi) {
  return _mm512_castsi512_ps(_mm512_alignr_epi32(_mm512_castps_si512(hi), _mm512_castps_si512(lo), kShift));
}

/// The pre-pass's constants and what it carries from one block of 16 points to the next.
struct PrepState {
  __m512 sign, fp, m, tol, join, keep;
  bool sign_is_one;
  __m512 pos;                   // the block's line positions, as floats
  __m512 prev_k;                // lane 15: the key of the point before the block
  unsigned prev_valid;          // … and whether it is valid
  __m512 prev_dk, cur_d, cur_dk;  // depth · keep of the previous block, depth and depth · keep of this one
};

/// One block of prepAvx512: points e … e + 15 of the row, `count` of them in the chunk. kFull: all 16 are
/// in the chunk, have both row neighbours, and the next block lies in the row (no lane masks needed).
template <bool kQuantize, bool kGuard, bool kTolerance, bool kFull>
TRICAM_TARGET_AVX512 __attribute__((always_inline)) inline void prepBlock(
    const float* line_key, const float* line_depth, int dir, int e, int count, int n, PrepState& s, float* keys,
    float* pars, unsigned& valid_bits, unsigned& outlier_bits, unsigned& in_order_bits) {
  constexpr int kRound = _MM_FROUND_CUR_DIRECTION;
  const __mmask16 in_chunk = kFull ? 0xffff : firstLanes(count);
  const __m512 kv = loadPoints(line_key, dir, e, kFull ? 16 : count);
  // sign · kv; for sign = 1 that is kv itself (bit for bit, NaNs aside, and those are not used).
  const __m512 raw = s.sign_is_one ? kv : _mm512_mul_round_ps(s.sign, kv, kRound);
  const __mmask16 valid = finiteLanes(raw) & in_chunk;
  __m512 k = raw;
  if (kQuantize) {
    const __m512 px = _mm512_roundscale_ps(_mm512_add_ps(kv, _mm512_set1_ps(0.5f)),
                                           _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
    k = _mm512_mul_round_ps(s.sign, px, kRound);
  }
  _mm512_store_ps(keys, k);  // (the scan reads valid points' keys only)
  _mm512_store_ps(pars, _mm512_sub_ps(raw, _mm512_mul_round_ps(s.fp, s.pos, kRound)));
  s.pos = _mm512_add_ps(s.pos, _mm512_set1_ps(16.0f));
  __mmask16 outlier = 0;
  if (kGuard) {
    const __m512 next_d = loadPoints(line_depth, dir, e + 16, kFull ? 16 : n - e - 16);
    const __m512 next_dk = _mm512_mul_round_ps(next_d, s.keep, kRound);
    // Not the row's first and last points (one neighbour only).
    const __mmask16 inner =
        kFull ? 0xffff : static_cast<__mmask16>(firstLanes(n - 1 - e) & (e == 0 ? 0xfffeu : 0xffffu) & in_chunk);
    outlier = _mm512_cmp_ps_mask(s.cur_d, shifted<15>(s.prev_dk, s.cur_dk), _CMP_LT_OQ) &
              _mm512_cmp_ps_mask(s.cur_d, shifted<1>(s.cur_dk, next_dk), _CMP_LT_OQ) & inner;
    s.prev_dk = s.cur_dk;
    s.cur_d = next_d;
    s.cur_dk = next_dk;
  }
  const __m512 kp = shifted<15>(s.prev_k, k);  // the predecessors' keys
  const __mmask16 kp_valid = static_cast<__mmask16>((valid << 1) | s.prev_valid);
  s.prev_k = k;
  s.prev_valid = valid >> 15;
  __mmask16 in_order = valid & kp_valid & static_cast<__mmask16>(~outlier) &
                       _mm512_cmp_ps_mask(k, _mm512_add_ps(kp, s.m), _CMP_NLT_UQ) &
                       _mm512_cmp_ps_mask(_mm512_sub_ps(k, kp), s.join, _CMP_LE_OQ);
  if (kTolerance) in_order &= _mm512_cmp_ps_mask(k, _mm512_sub_ps(kp, s.tol), _CMP_GE_OQ);
  valid_bits = valid;
  outlier_bits = outlier;
  in_order_bits = in_order;
}

/// prepPortable for a row (stride ±1), 16 points at a time: the same float operations on the same operands
/// (products with _mm512_mul_round_ps, which the compiler never fuses into an FMA). `line_key` and
/// `line_depth` point at the row's point 0. A point's line neighbours come from the neighbouring blocks.
/// kTolerance: test k ≥ kp − tolerance; not needed when margin, tolerance ≥ 0, as k ≥ kp + margin then implies
/// k ≥ kp ≥ kp − tolerance (rounding is monotonic).
template <bool kQuantize, bool kGuard, bool kTolerance>
TRICAM_TARGET_AVX512 inline void prepAvx512(const float* line_key, const float* line_depth, int dir, int i0,
                                               int cn, int n, const PrepParams& q, float last_key, Chunk& c) {
  PrepState s;
  s.sign = _mm512_set1_ps(q.sign);
  s.fp = _mm512_set1_ps(q.footprint);
  s.m = _mm512_set1_ps(q.m);
  s.tol = _mm512_set1_ps(q.tolerance);
  s.join = _mm512_set1_ps(q.join);
  s.keep = _mm512_set1_ps(q.keep);
  s.sign_is_one = q.sign == 1.0f;
  s.pos = _mm512_add_ps(_mm512_set1_ps(static_cast<float>(i0)),
                        _mm512_setr_ps(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15));
  s.prev_k = _mm512_set1_ps(last_key);
  s.prev_valid = finiteKey(last_key);
  s.prev_dk = s.cur_d = s.cur_dk = _mm512_setzero_ps();
  if (kGuard) {
    constexpr int kRound = _MM_FROUND_CUR_DIRECTION;
    if (i0 > 0) s.prev_dk = _mm512_mul_round_ps(_mm512_set1_ps(line_depth[(i0 - 1) * dir]), s.keep, kRound);
    s.cur_d = loadPoints(line_depth, dir, i0, n - i0);
    s.cur_dk = _mm512_mul_round_ps(s.cur_d, s.keep, kRound);
  }
  // The blocks' 16-bit masks are stored straight into the words (x86 is little-endian): bits 16b … 16b + 15.
  for (int w = 0; w < kWords; ++w) c.valid[w] = c.outlier[w] = c.in_order[w] = 0;
  auto store16 = [](std::uint64_t* words, int b, unsigned bits) {
    const std::uint16_t v = static_cast<std::uint16_t>(bits);
    std::memcpy(reinterpret_cast<unsigned char*>(words) + 2 * b, &v, 2);
  };
  for (int b = 0; b * 16 < cn; ++b) {
    const int e = i0 + b * 16;  // line point of lane 0
    unsigned v, o, r;
    if (e > 0 && b * 16 + 16 <= cn && e + 32 <= n)
      prepBlock<kQuantize, kGuard, kTolerance, true>(line_key, line_depth, dir, e, 16, n, s, c.keys() + b * 16,
                                                     c.pars + b * 16, v, o, r);
    else
      prepBlock<kQuantize, kGuard, kTolerance, false>(line_key, line_depth, dir, e, cn - b * 16, n, s,
                                                      c.keys() + b * 16, c.pars + b * 16, v, o, r);
    store16(c.valid, b, v);
    store16(c.outlier, b, o);
    store16(c.in_order, b, r);
  }
}

/// rangeMax with 16 lanes (aligned blocks, the lanes outside [a, b) masked off).
TRICAM_TARGET_AVX512 inline float rangeMaxAvx512(const float* pars, int a, int b) {
  const int last = (b - 1) & ~15;
  __m512 r = _mm512_set1_ps(-std::numeric_limits<float>::infinity());
  __mmask16 lanes = static_cast<__mmask16>(0xffffu << (a & 15));
  for (int x = a & ~15; x < last; x += 16) {
    r = _mm512_mask_max_ps(r, lanes, r, _mm512_load_ps(pars + x));
    lanes = 0xffff;
  }
  lanes &= static_cast<__mmask16>(0xffffu >> (15 - ((b - 1) & 15)));
  r = _mm512_mask_max_ps(r, lanes, r, _mm512_load_ps(pars + last));
  return _mm512_reduce_max_ps(r);
}

/// The rest of an occluded run, 16 points at a time: the first valid point at index ≥ x (or cn) that no
/// segment (`cur` and old[0 … nold − 1]) hides, with the scan's tests (same float operations).
TRICAM_TARGET_AVX512 inline int hiddenRunAvx512(const Chunk& c, int x, int cn, const Segment& cur,
                                                   const Segment* old, int nold, float m, float min_parallax) {
  const __m512 min_par = _mm512_set1_ps(min_parallax);
  auto hides = [&](const Segment& g, __m512 k, __m512 par) TRICAM_TARGET_AVX512 {
    const __mmask16 inside = _mm512_cmp_ps_mask(k, _mm512_set1_ps(g.lo - m), _CMP_GT_OQ) &
                             _mm512_cmp_ps_mask(k, _mm512_set1_ps(g.hi + m), _CMP_LT_OQ);
    return static_cast<__mmask16>(
        inside & _mm512_cmp_ps_mask(_mm512_sub_ps(_mm512_set1_ps(g.offset), par), min_par, _CMP_GT_OQ));
  };
  for (; x < cn; x += 16) {
    const __mmask16 lanes = firstLanes(kChunk - x);
    const __m512 k = _mm512_maskz_loadu_ps(lanes, c.keys() + x), par = _mm512_maskz_loadu_ps(lanes, c.pars + x);
    unsigned hidden = hides(cur, k, par);
    for (int s = 0; s < nold; ++s) hidden |= hides(old[s], k, par);
    const unsigned seen = bits16(c.valid, x) & ~hidden;
    if (seen != 0) return std::min(x + __builtin_ctz(seen), cn);
  }
  return cn;
}

/// Marks the valid points of chunk indices [from, to) occluded (where visible), 16 at a time; returns their
/// number. `st` is chunk point 0's status, `dir` = ±1 the step in memory.
TRICAM_TARGET_AVX512 inline int markRunAvx512(std::uint8_t* st, int dir, const Chunk& c, int from, int to) {
  int count = 0;
  for (int x = from; x < to; x += 16) {
    const unsigned points = bits16(c.valid, x) & (to - x >= 16 ? 0xffffu : (1u << (to - x)) - 1u);
    count += __builtin_popcount(points);
    __mmask16 lanes = static_cast<__mmask16>(points);
    std::uint8_t* at = st + x;
    if (dir < 0) {  // memory lane L holds point x + 15 − L: reverse the mask
      const __m128i reverse = _mm_setr_epi8(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
      lanes = _mm_movepi8_mask(_mm_shuffle_epi8(_mm_movm_epi8(lanes), reverse));
      at = st - x - 15;
    }
    const __m128i s = _mm_maskz_loadu_epi8(lanes, at);
    const __mmask16 visible = _mm_mask_cmpeq_epi8_mask(lanes, s, _mm_set1_epi8(static_cast<char>(kVisible)));
    _mm_mask_storeu_epi8(at, visible, _mm_set1_epi8(static_cast<char>(kOccluded)));
  }
  return count;
}

/// The whole line compiled for AVX-512 (the scan inlined, so that its vector helpers are too).
template <bool kQuantize, int kStride>
TRICAM_TARGET_AVX512 void improvedLineAvx512(const float* key, float sign, const float* depth,
                                                std::uint8_t* status, std::ptrdiff_t start, int n,
                                                const OcclusionParams& p, float footprint) {
  improvedLineImpl<kQuantize, kStride, true>(key, sign, depth, status, start, kStride, n, p, footprint);
}

/// flatten: GCC otherwise keeps rangeMaxAvx512 out of line (always_inline is refused there: the generic scan
/// that calls it has no AVX-512 target).
template <bool kQuantize, int kStride>
TRICAM_TARGET_AVX512 __attribute__((flatten)) void improvedRowsAvx512(const float* key, float sign,
                                                                         const float* depth, std::uint8_t* status,
                                                                         int width, int height,
                                                                         const OcclusionParams& p, float footprint) {
  improvedRows<kQuantize, kStride, true>(key, sign, depth, status, width, height, p, footprint);
}
#pragma GCC diagnostic pop

}  // namespace

namespace isa {
void addOcclusionAvx512(Kernels& k) {
  k.improved_line[0][0] = improvedLineAvx512<false, 1>;
  k.improved_line[0][1] = improvedLineAvx512<false, -1>;
  k.improved_line[1][0] = improvedLineAvx512<true, 1>;
  k.improved_line[1][1] = improvedLineAvx512<true, -1>;
  k.improved_rows[0][0] = improvedRowsAvx512<false, 1>;
  k.improved_rows[0][1] = improvedRowsAvx512<false, -1>;
  k.improved_rows[1][0] = improvedRowsAvx512<true, 1>;
  k.improved_rows[1][1] = improvedRowsAvx512<true, -1>;
}
}  // namespace isa
}  // namespace tricam
#endif
