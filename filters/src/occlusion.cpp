#include <tricam/occlusion.h>
#include <tricam/simd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <cstdlib>
#include <cstring>

#if defined(__x86_64__) && defined(__GNUC__)
#define TRICAM_OCCLUSION_X86 1
#include <immintrin.h>
#else
#define TRICAM_OCCLUSION_X86 0
#endif
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tricam {

OcclusionMethod parseOcclusionMethod(const std::string& name) {
  if (name == "none") return OcclusionMethod::kNone;
  if (name == "paper") return OcclusionMethod::kPaper;
  if (name == "improved") return OcclusionMethod::kImproved;
  if (name == "zbuffer") return OcclusionMethod::kZBuffer;
  if (name == "mesh") return OcclusionMethod::kMesh;
  if (name == "visibility" || name == "default") return OcclusionMethod::kVisibility;
  throw std::invalid_argument("unknown occlusion method '" + name +
                              "': expected one of none, paper, improved, zbuffer, mesh, visibility");
}

const char* toString(OcclusionMethod m) {
  switch (m) {
    case OcclusionMethod::kNone: return "none";
    case OcclusionMethod::kPaper: return "paper";
    case OcclusionMethod::kImproved: return "improved";
    case OcclusionMethod::kZBuffer: return "zbuffer";
    case OcclusionMethod::kMesh: return "mesh";
    case OcclusionMethod::kVisibility: return "visibility";
  }
  return "?";
}

void validate(const OcclusionParams& p) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("occlusion parameters: " + what); };
  if (!std::isfinite(p.alpha) || p.alpha < 0.0f) bad("alpha must be finite and >= 0");
  if (p.method == OcclusionMethod::kPaper && p.alpha > 1.0f) bad("paper mode takes alpha in [0, 1]");
  if (p.dilation < 0) bad("dilation must be >= 0");
  if (!std::isfinite(p.margin) || p.margin < 0.0f) bad("margin must be finite and >= 0");
  if (!std::isfinite(p.min_parallax) || p.min_parallax < 0.0f) bad("min_parallax must be finite and >= 0");
  if (!std::isfinite(p.connect) || p.connect <= 0.0f) bad("connect must be finite and > 0");
  if (!std::isfinite(p.tolerance) || p.tolerance < 0.0f) bad("tolerance must be finite and >= 0");
  if (!std::isfinite(p.outlier_guard) || p.outlier_guard < 0.0f) bad("outlier_guard must be finite and >= 0");
  if (!std::isfinite(p.zbuffer_tolerance) || p.zbuffer_tolerance < 0.0f) bad("zbuffer_tolerance must be >= 0");
  if (!std::isfinite(p.zbuffer_tolerance_px) || p.zbuffer_tolerance_px < 0.0f) bad("zbuffer_tolerance_px must be >= 0");
  if (!std::isfinite(p.zbuffer_tolerance_abs) || p.zbuffer_tolerance_abs < 0.0f)
    bad("zbuffer_tolerance_abs must be >= 0");
  if (!std::isfinite(p.mesh_discontinuity_px) || p.mesh_discontinuity_px < 0.0f)
    bad("mesh_discontinuity_px must be >= 0");
  if (!std::isfinite(p.visibility_tolerance_px) || p.visibility_tolerance_px < 0.0f)
    bad("visibility_tolerance_px must be >= 0");
  if (!std::isfinite(p.visibility_discontinuity) || p.visibility_discontinuity < 0.0f)
    bad("visibility_discontinuity must be >= 0");
  if (!std::isfinite(p.visibility_slope) || p.visibility_slope < 0.0f) bad("visibility_slope must be >= 0");
  if (!std::isfinite(p.visibility_extent) || p.visibility_extent < 0.0f) bad("visibility_extent must be >= 0");
  if (!std::isfinite(p.zbuffer_footprint) || p.zbuffer_footprint <= 0.0f) bad("zbuffer_footprint must be > 0");
}

namespace {

inline void markOccluded(std::uint8_t& s) {
  if (s == kVisible) s = kOccluded;
}

// The paper's steps, literally. K(i) = sign * key[start + i*stride].
void paperLine(const float* key, float sign, std::uint8_t* status, std::ptrdiff_t start, std::ptrdiff_t stride,
               int n, float alpha) {
  auto K = [&](int i) { return sign * key[start + i * stride]; };
  auto S = [&](int i) -> std::uint8_t& { return status[start + i * stride]; };
  int i = 1;
  while (i < n) {
    const float ref = K(i - 1);
    if (!(K(i) < ref)) {  // step 1: a run starts where U(u_i) < U(u_{i-1})
      ++i;
      continue;
    }
    // step 2: the run extends while U(u_{i-1+k}) <= U(u_{i-1}); k counts its points.
    int k = 1;
    while (i + k < n && K(i + k) <= ref) ++k;
    if (i + k >= n) {  // step 5: a run that reaches the end of the row is occluded to the end
      for (int j = i; j < n; ++j) markOccluded(S(j));
      return;
    }
    // step 3: mark u_i … u_{i-1+⌊k(1+α)+0.5⌋}
    const int last = std::min(n - 1, i - 1 + static_cast<int>(std::floor(k * (1.0f + alpha) + 0.5f)));
    for (int j = i; j <= last; ++j) markOccluded(S(j));
    i = last + 1;  // step 4: scanning resumes after the marked run
  }
}

// The improved scan. Visible points build "segments": runs of consecutive points whose key advances by at
// most `connect` footprints, i.e. pieces of one surface, each covering an interval of the key axis (the
// colour camera's image line) and carrying its parallax offset (key − footprint · position, which grows as
// the surface nears the camera). A later point is occluded when its key falls inside a segment's interval
// (widened by `margin` footprints: a pixel covers half a pixel either side of its centre) and that segment's
// surface is nearer by more than `min_parallax` colour pixels. Unlike a running maximum this lets a thin
// occluder (a pole, a chair leg) hide only what is really behind it. Invalid points are skipped; isolated
// near outliers are not used as occluders; each occluded run is widened at its far end by
// `dilation + round(α·k)` points.
//
// Implementation notes (the results are those of the straightforward formulation, bit for bit; the test
// ImprovedOcclusion.MatchesReferenceImplementation keeps that formulation verbatim):
// - The line is processed in chunks of kChunk points. A branch-free pre-pass per chunk computes every
//   point's key and parallax offset into buffers, and three bit masks, one bit per point: `valid` (finite
//   key), `outlier` (the guard's isolated near points) and `in order` (see below). The sequential scan only
//   reads them. It visits valid points only (next set bit of `valid`, by ctz); the newest segment, which
//   nearly every visible point extends, lives in registers (cur_*), older ones in the array.
// - Stretches of in-order points are skipped in one step: when a point leaves the scan with nothing pending
//   and the newest segment's end equal to both `top` and `prev` (it extended or started the newest segment
//   and is the furthest key so far), a following point whose key is valid, at or beyond prev + margin
//   (so the fast path says "not hidden"), connected to prev (within tolerance and `connect`) and not an
//   outlier would only extend the newest segment: hi = top = prev = its key, offset = max(offset, its
//   parallax), lo unchanged (its key is above prev ≥ lo). Whether a point is "in order" depends only on the
//   point and its predecessor, so the pre-pass flags it; the scan finds the stretch's end as the next clear
//   bit of `in order` and takes the stretch's last key and the maximum of its parallax offsets (a vector
//   maximum: the values are finite, so only the sign of a zero could depend on the order, and no comparison
//   sees that). In practice a line is a handful of such steps plus its occlusion edges.
// - "hidden" is an OR over the segments, so the order in which they are tested does not matter; `top` is
//   an upper bound of every segment's end (it never decreases, even when the oldest segment is dropped), so
//   a key at or beyond top + margin cannot be hidden and skips the test (the common, in-order case).
// - Code paths, chosen at run time (simdLevel; TRICAM_SIMD=sse2 forces the portable one):
//   * portable (any stride, SSE2): keys and depths are gathered into contiguous buffers, the masks are
//     computed 4 points per compare (movemask); its AVX2 copy (detectOcclusionScan's rows) takes a pre-pass
//     of its own, 8 points per block in the AVX-512 pre-pass's manner (prepAvx2);
//   * AVX-512 (rows, stride ±1): the pre-pass takes 16 points per block (a reversed row is loaded forwards
//     and its lanes permuted; a point's row neighbours come from the neighbouring blocks; blocks away from
//     the row's ends need no lane masks), and the scan, compiled for AVX-512 as well, takes the stretch
//     maxima and, once a point is hidden, tests and marks the rest of the occluded run 16 points at a time
//     against all segments. detectOcclusionScan runs all rows in one call and issues the next row's
//     pre-pass (vector work) before this row's scan (branchy scalar work) so that the processor overlaps
//     them.
//   Every path computes the same float operations on the same operands. Products are formed where they
//   cannot be contracted into an FMA with a later addition (GCC does that whenever the target has FMA, and
//   AVX-512F implies it): an SSE builtin for scalars (product()), _mm512_mul_round_ps for vectors.
constexpr int kMaxSegments = 32;
constexpr int kChunk = 256;
constexpr int kWords = kChunk / 64;

inline bool finiteKey(float a) { return std::fabs(a) <= std::numeric_limits<float>::max(); }

/// A piece of one surface: the key interval it covers and its largest parallax offset.
struct Segment {
  float lo, hi, offset;
};

/// What the pre-pass hands the scan for one chunk of a line (element j of the chunk is line point i0 + j).
struct Chunk {
  alignas(64) float key_buf[16 + kChunk];  ///< keys() = key_buf + 16 (portable pre-pass: keys()[−1] too)
  alignas(64) float pars[kChunk];  ///< parallax offset key − footprint · position (meaningful where valid)
  std::uint64_t valid[kWords];     ///< bit j: keys[j] is finite
  std::uint64_t outlier[kWords];   ///< bit j: isolated near outlier (only with the guard on)
  std::uint64_t in_order[kWords];  ///< bit j: valid, connected to and at least margin beyond its predecessor
  float* keys() { return key_buf + 16; }  ///< the keys of the valid points (others: anything)
  const float* keys() const { return key_buf + 16; }
};

/// The first set bit at index ≥ from, or kChunk if none.
inline int nextSet(const std::uint64_t* bits, int from) {
  if (from >= kChunk) return kChunk;
  int w = from >> 6;
  std::uint64_t b = bits[w] & (~std::uint64_t{0} << (from & 63));
  while (b == 0) {
    if (++w == kWords) return kChunk;
    b = bits[w];
  }
  return (w << 6) + __builtin_ctzll(b);
}

/// The first clear bit at index ≥ from, or kChunk if none.
inline int nextClear(const std::uint64_t* bits, int from) {
  if (from >= kChunk) return kChunk;
  int w = from >> 6;
  std::uint64_t b = ~bits[w] & (~std::uint64_t{0} << (from & 63));
  while (b == 0) {
    if (++w == kWords) return kChunk;
    b = ~bits[w];
  }
  return (w << 6) + __builtin_ctzll(b);
}

inline bool testBit(const std::uint64_t* bits, int j) { return (bits[j >> 6] >> (j & 63)) & 1; }

/// max(pars[a], …, pars[b − 1]) for a < b (finite values; max is exact, so overlapping loads are fine).
inline float rangeMax(const float* pars, int a, int b) {
#if defined(__SSE2__)
  if (b - a >= 8) {
    // [a, a + 4) and [b − 8, b), then 8 at a time in between.
    __m128 m0 = _mm_loadu_ps(pars + a), m1 = _mm_max_ps(_mm_loadu_ps(pars + b - 8), _mm_loadu_ps(pars + b - 4));
    for (a += 4; a + 8 < b; a += 8) {
      m0 = _mm_max_ps(m0, _mm_loadu_ps(pars + a));
      m1 = _mm_max_ps(m1, _mm_loadu_ps(pars + a + 4));
    }
    m0 = _mm_max_ps(m0, m1);
    m0 = _mm_max_ps(m0, _mm_movehl_ps(m0, m0));
    m0 = _mm_max_ss(m0, _mm_shuffle_ps(m0, m0, 1));
    return _mm_cvtss_f32(m0);
  }
#endif
  float r = pars[a];
  for (++a; a < b; ++a) r = std::max(r, pars[a]);
  return r;
}

/// a · b, rounded on its own even where the code is compiled with FMA available (an SSE builtin, which
/// the compiler does not contract with a later addition).
inline float product(float a, float b) {
#if defined(__SSE2__)
  return _mm_cvtss_f32(_mm_mul_ss(_mm_set_ss(a), _mm_set_ss(b)));
#else
  return a * b;
#endif
}

/// Constants of the pre-pass and the scan, derived once per line from the parameters.
struct PrepParams {
  float sign, footprint, m, tolerance, join, keep;
  bool guard;
};

inline PrepParams prepParams(const OcclusionParams& p, float sign, float footprint, const float* depth) {
  PrepParams q;
  q.sign = sign;
  q.footprint = footprint;
  q.m = p.quantize ? 0.5f : product(p.margin, footprint);
  q.tolerance = p.tolerance;
  q.join = product(p.connect, footprint);
  q.guard = p.outlier_guard > 0.0f && depth != nullptr;
  q.keep = 1.0f - p.outlier_guard;
  return q;
}

/// Portable pre-pass of the chunk starting at line point i0 (cn points of a line of n); `kp` points at line
/// point i0 of `key`, `dp` at that of `depth`. `last_key` is the key of point i0 − 1 (NaN for the first chunk).
/// The keys and the depths with their neighbours are gathered into contiguous buffers first (NaN where a
/// point has no neighbour, which makes the outlier comparisons false), the bits are then computed 4 at a time.
template <bool kQuantize, int kStride>
__attribute__((always_inline)) inline void prepPortable(const float* kp, const float* dp, std::ptrdiff_t stride_arg, int i0, int cn, int n,
                  const PrepParams& q, float last_key, Chunk& c) {
  const std::ptrdiff_t stride = kStride != 0 ? kStride : stride_arg;
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  const int cn4 = (cn + 3) & ~3;
  float* const keys = c.keys();
  alignas(16) float around[kChunk + 8];  // around[j + 1] = depth of point j
  keys[-1] = last_key;
  for (int j = 0; j < cn; ++j) {
    const float kv = kp[j * stride];
    const float raw = q.sign * kv;
    // Pixel ownership: compare the colour pixels the points land in rather than their exact positions.
    const float k = kQuantize ? q.sign * std::floor(kv + 0.5f) : raw;
    keys[j] = finiteKey(raw) ? k : nan;
    c.pars[j] = raw - q.footprint * static_cast<float>(i0 + j);
  }
  for (int j = cn; j < cn4; ++j) keys[j] = nan;
  if (q.guard) {
    // A point nearer than both line neighbours by more than the guard fraction is an isolated outlier.
    for (int j = 0; j < cn; ++j) around[j + 1] = dp[j * stride];
    around[0] = i0 > 0 ? dp[-stride] : nan;
    around[cn + 1] = i0 + cn < n ? dp[cn * stride] : nan;
    for (int j = cn + 2; j < cn4 + 2; ++j) around[j] = nan;
  }
#if defined(__SSE2__)
  const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
  const __m128 fmax = _mm_set1_ps(std::numeric_limits<float>::max());
  const __m128 m = _mm_set1_ps(q.m), tol = _mm_set1_ps(q.tolerance), join = _mm_set1_ps(q.join);
  const __m128 keep = _mm_set1_ps(q.keep);
  for (int w = 0; w < kWords; ++w) {
    std::uint64_t valid_w = 0, outlier_w = 0, in_order_w = 0;
    for (int j = 64 * w; j < std::min(64 * w + 64, cn4); j += 4) {
      const __m128 k = _mm_loadu_ps(keys + j), kprev = _mm_loadu_ps(keys + j - 1);
      const __m128 valid = _mm_cmple_ps(_mm_and_ps(k, abs_mask), fmax);
      __m128 in_order = _mm_and_ps(valid, _mm_cmple_ps(_mm_and_ps(kprev, abs_mask), fmax));
      in_order = _mm_and_ps(in_order, _mm_cmpnlt_ps(k, _mm_add_ps(kprev, m)));
      in_order = _mm_and_ps(in_order, _mm_cmpge_ps(k, _mm_sub_ps(kprev, tol)));
      in_order = _mm_and_ps(in_order, _mm_cmple_ps(_mm_sub_ps(k, kprev), join));
      const unsigned valid_bits = static_cast<unsigned>(_mm_movemask_ps(valid));
      unsigned outlier = 0;
      if (q.guard) {
        const __m128 d = _mm_loadu_ps(around + j + 1);
        outlier = valid_bits & static_cast<unsigned>(_mm_movemask_ps(
                                   _mm_and_ps(_mm_cmplt_ps(d, _mm_mul_ps(_mm_loadu_ps(around + j), keep)),
                                              _mm_cmplt_ps(d, _mm_mul_ps(_mm_loadu_ps(around + j + 2), keep)))));
      }
      const int shift = j & 63;
      valid_w |= std::uint64_t{valid_bits} << shift;
      outlier_w |= std::uint64_t{outlier} << shift;
      in_order_w |= std::uint64_t{static_cast<unsigned>(_mm_movemask_ps(in_order)) & ~outlier} << shift;
    }
    c.valid[w] = valid_w;
    c.outlier[w] = outlier_w;
    c.in_order[w] = in_order_w;
  }
#else
  for (int w = 0; w < kWords; ++w) c.valid[w] = c.outlier[w] = c.in_order[w] = 0;
  for (int j = 0; j < cn; ++j) {
    const float k = keys[j], kprev = keys[j - 1];
    const bool outlier = q.guard && around[j + 1] < around[j] * q.keep && around[j + 1] < around[j + 2] * q.keep;
    const bool in_order = finiteKey(k) && finiteKey(kprev) && !(k < kprev + q.m) && k >= kprev - q.tolerance &&
                          k - kprev <= q.join && !outlier;
    c.valid[j >> 6] |= std::uint64_t{finiteKey(k)} << (j & 63);
    c.outlier[j >> 6] |= std::uint64_t{outlier} << (j & 63);
    c.in_order[j >> 6] |= std::uint64_t{in_order} << (j & 63);
  }
#endif
}

#if TRICAM_OCCLUSION_X86
// GCC 12's own AVX-512 headers trip -W(maybe-)uninitialized (their _mm512_undefined_* placeholders).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#define TRICAM_OCCLUSION_AVX512 \
  __attribute__((target("avx2,popcnt,avx512f,avx512vl,avx512bw,avx512dq,prefer-vector-width=512")))

/// The first `count` lanes (clamped to 0 … 16).
inline __mmask16 firstLanes(int count) {
  return static_cast<__mmask16>((1u << std::min(std::max(count, 0), 16)) - 1u);
}

/// Points e … e + 15 of a row (`line` points at its point 0, `dir` = ±1 its step in memory), of which the
/// first `count` exist (e ≥ 0); the other lanes are 0 and are not read.
TRICAM_OCCLUSION_AVX512 inline __m512 loadPoints(const float* line, int dir, int e, int count) {
  if (dir > 0) return _mm512_maskz_loadu_ps(firstLanes(count), line + e);
  // Reversed: memory lane L holds point e + 15 − L; load forwards, then reverse the lanes.
  const __mmask16 mem_lanes = static_cast<__mmask16>(firstLanes(count) << (16 - std::min(std::max(count, 0), 16)));
  const __m512 v = _mm512_maskz_loadu_ps(mem_lanes, line - (e + 15));
  return _mm512_permutexvar_ps(_mm512_setr_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0), v);
}

/// finiteKey per lane: not a NaN (quiet 0x01, signalling 0x80) nor an infinity (+0x08, −0x10).
TRICAM_OCCLUSION_AVX512 inline __mmask16 finiteLanes(__m512 x) {
  return static_cast<__mmask16>(~_mm512_fpclass_ps_mask(x, 0x01 | 0x80 | 0x08 | 0x10));
}

/// Sixteen consecutive lanes of the blocks `lo`, `hi` laid end to end, starting at lane kShift of `lo`.
template <int kShift>
TRICAM_OCCLUSION_AVX512 inline __m512 shifted(__m512 lo, __m512 hi) {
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
TRICAM_OCCLUSION_AVX512 __attribute__((always_inline)) inline void prepBlock(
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
TRICAM_OCCLUSION_AVX512 inline void prepAvx512(const float* line_key, const float* line_depth, int dir, int i0,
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
TRICAM_OCCLUSION_AVX512 inline float rangeMaxAvx512(const float* pars, int a, int b) {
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

/// Bits x … x + 15 of a chunk's bit mask.
inline unsigned bits16(const std::uint64_t* bits, int x) {
  const int w = x >> 6, o = x & 63;
  std::uint64_t b = bits[w] >> o;
  if (o > 48 && w + 1 < kWords) b |= bits[w + 1] << (64 - o);
  return static_cast<unsigned>(b & 0xffffu);
}

/// The rest of an occluded run, 16 points at a time: the first valid point at index ≥ x (or cn) that no
/// segment (`cur` and old[0 … nold − 1]) hides, with the scan's tests (same float operations).
TRICAM_OCCLUSION_AVX512 inline int hiddenRunAvx512(const Chunk& c, int x, int cn, const Segment& cur,
                                                   const Segment* old, int nold, float m, float min_parallax) {
  const __m512 min_par = _mm512_set1_ps(min_parallax);
  auto hides = [&](const Segment& g, __m512 k, __m512 par) TRICAM_OCCLUSION_AVX512 {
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
TRICAM_OCCLUSION_AVX512 inline int markRunAvx512(std::uint8_t* st, int dir, const Chunk& c, int from, int to) {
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
#pragma GCC diagnostic pop
#endif

#if TRICAM_OCCLUSION_X86
/// hiddenRunAvx512 with 8 lanes for the AVX2 copy of the portable scan (the same float operations).
__attribute__((target("avx2"))) inline int hiddenRunAvx2(const Chunk& c, int x, int cn, const Segment& cur,
                                                         const Segment* old, int nold, float m, float min_parallax) {
  const __m256 min_par = _mm256_set1_ps(min_parallax);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  auto hides = [&](const Segment& g, __m256 k, __m256 par) __attribute__((target("avx2"))) {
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
#endif

#if TRICAM_OCCLUSION_X86
#define TRICAM_OCCLUSION_AVX2 __attribute__((target("avx2")))  // as improvedRowsAvx2, so that these inline

/// rangeMax with 8 lanes for the AVX2 scan ([a, a + 8) and [b − 8, b) overlap as needed; max is exact).
TRICAM_OCCLUSION_AVX2 inline float rangeMaxAvx2(const float* pars, int a, int b) {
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
#endif

/// Far-end points of an occluded run of `run` points.
inline int farEnd(int dilation, float alpha, int run) {
  return dilation + static_cast<int>(std::floor(product(alpha, static_cast<float>(run)) + 0.5f));
}

#if TRICAM_OCCLUSION_X86
/// Points e … e + 7 of a row (`line` points at its point 0, `dir` = ±1 its step in memory), of which the first
/// `count` exist (e ≥ 0); the other lanes are 0 and are not read.
TRICAM_OCCLUSION_AVX2 inline __m256 loadPoints8(const float* line, int dir, int e, int count) {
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
TRICAM_OCCLUSION_AVX2 inline __m256 loadDepths8(const float* line, int dir, int e, int count) {
  const __m256 d = loadPoints8(line, dir, e, count);
  if (count >= 8) return d;
  const __m256i in_row = _mm256_cmpgt_epi32(_mm256_set1_epi32(count), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
  return _mm256_blendv_ps(_mm256_set1_ps(std::numeric_limits<float>::quiet_NaN()), d, _mm256_castsi256_ps(in_row));
}

/// Lanes [lo₇, hi₀ … hi₆]: each lane's predecessor when lo and hi are consecutive blocks.
TRICAM_OCCLUSION_AVX2 inline __m256 previousLanes(__m256 lo, __m256 hi) {
  const __m256 t = _mm256_permute2f128_ps(lo, hi, 0x21);  // [lo₄ … lo₇, hi₀ … hi₃]
  return _mm256_castsi256_ps(_mm256_alignr_epi8(_mm256_castps_si256(hi), _mm256_castps_si256(t), 12));
}

/// Lanes [lo₁ … lo₇, hi₀]: each lane's successor.
TRICAM_OCCLUSION_AVX2 inline __m256 nextLanes(__m256 lo, __m256 hi) {
  const __m256 t = _mm256_permute2f128_ps(lo, hi, 0x21);
  return _mm256_castsi256_ps(_mm256_alignr_epi8(_mm256_castps_si256(t), _mm256_castps_si256(lo), 4));
}

/** \brief prepPortable for a row (stride ±1) with AVX2, 8 points at a time, the way prepAvx512 does it with 16:
 * the same float operations on the same operands (the AVX2 target has no FMA, so nothing is contracted), and
 * the same bits as prepPortable: valid, outlier (valid points nearer than both row neighbours by the guard;
 * a missing neighbour makes the comparison false) and in order. A point's row neighbours come from the
 * neighbouring blocks. kTolerance as in prepAvx512. */
template <bool kQuantize, bool kGuard, bool kTolerance>
TRICAM_OCCLUSION_AVX2 inline void prepAvx2(const float* line_key, const float* line_depth, int dir, int i0, int cn,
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

/// The row pre-pass kLanes wide (16: prepAvx512, 8: prepAvx2) for one guard and tolerance case.
template <int kLanes, bool kQuantize, bool kGuard, bool kTolerance>
__attribute__((always_inline)) inline void prepRowCase(const float* line_key, const float* line_depth, int dir,
                                                       int i0, int cn, int n, const PrepParams& q, float last_key,
                                                       Chunk& c) {
  if constexpr (kLanes == 16)
    prepAvx512<kQuantize, kGuard, kTolerance>(line_key, line_depth, dir, i0, cn, n, q, last_key, c);
  else
    prepAvx2<kQuantize, kGuard, kTolerance>(line_key, line_depth, dir, i0, cn, n, q, last_key, c);
}

/// The row pre-pass kLanes wide, its guard and tolerance cases picked from the parameters (`line_depth` may be
/// null when the guard is off).
template <int kLanes, bool kQuantize>
__attribute__((always_inline)) inline void prepRow(const float* line_key, const float* line_depth, int dir, int i0,
                                                   int cn, int n, const PrepParams& q, float last_key, Chunk& c) {
  const bool tolerance = !(q.m >= 0.0f && q.tolerance >= 0.0f);
  if (q.guard && !tolerance)
    prepRowCase<kLanes, kQuantize, true, false>(line_key, line_depth, dir, i0, cn, n, q, last_key, c);
  else if (q.guard)
    prepRowCase<kLanes, kQuantize, true, true>(line_key, line_depth, dir, i0, cn, n, q, last_key, c);
  else if (!tolerance)
    prepRowCase<kLanes, kQuantize, false, false>(line_key, line_depth, dir, i0, cn, n, q, last_key, c);
  else
    prepRowCase<kLanes, kQuantize, false, true>(line_key, line_depth, dir, i0, cn, n, q, last_key, c);
}
#endif

/// Pre-pass of the chunk of cn points starting at line point i0 (line: `start`, `stride`, n points).
template <bool kQuantize, int kStride, bool kAvx512, bool kAvx2 = false>
__attribute__((always_inline)) inline void prepChunk(const float* key, const float* depth, std::ptrdiff_t start,
                                                     std::ptrdiff_t stride, int i0, int cn, int n,
                                                     const PrepParams& q, float last_key, Chunk& c) {
#if TRICAM_OCCLUSION_X86
  constexpr bool kRow = kStride == 1 || kStride == -1;
  if constexpr (kRow && (kAvx512 || kAvx2)) {
    const float* const line_depth = q.guard ? depth + start : nullptr;  // (the guard needs a depth)
    prepRow<kAvx512 ? 16 : 8, kQuantize>(key + start, line_depth, kStride, i0, cn, n, q, last_key, c);
    return;
  }
#endif
  prepPortable<kQuantize, kStride>(key + start + static_cast<std::ptrdiff_t>(i0) * stride,
                                   depth ? depth + start + static_cast<std::ptrdiff_t>(i0) * stride : nullptr, stride,
                                   i0, cn, n, q, last_key, c);
}

/// What the scan carries along a line (from one chunk to the next).
struct ScanState {
  Segment old[kMaxSegments - 1];  // every segment but the newest, oldest first
  int nold = 0;
  float cur_lo = 0.0f, cur_hi = 0.0f, cur_off = 0.0f;  // the newest segment (once `top` is finite)
  float top = -std::numeric_limits<float>::infinity();  // ≥ every segment's hi
  float prev = 0.0f;
  bool connected = false;  // may the next visible point extend the newest segment?
  int run = 0;             // points in the current occluded run
  int pending = 0;         // far-end points still to mark
};

/// The sequential scan over one chunk (cn points; `st` is the status of its point 0).
template <int kStride, bool kAvx512, bool kAvx2 = false>
__attribute__((always_inline)) inline void scanChunk(ScanState& s, const Chunk& c, std::uint8_t* st,
                                                     std::ptrdiff_t stride_arg, int cn, const PrepParams& q,
                                                     const OcclusionParams& p) {
  const std::ptrdiff_t stride = kStride != 0 ? kStride : stride_arg;
  const float m = q.m, join = q.join, tolerance = q.tolerance, min_parallax = p.min_parallax;
  float cur_lo = s.cur_lo, cur_hi = s.cur_hi, cur_off = s.cur_off, top = s.top, prev = s.prev;
  bool connected = s.connected;
  int run = s.run, pending = s.pending, nold = s.nold;
  Segment* const old = s.old;
  for (int j = nextSet(c.valid, 0); j < cn; j = nextSet(c.valid, j + 1)) {
    const float k = c.keys()[j];
    const float par = c.pars[j];
    bool hidden = false;
    if (k < top + m) {  // a finite top means the newest segment exists
      hidden = k > cur_lo - m && k < cur_hi + m && cur_off - par > min_parallax;
      for (int g = nold - 1; g >= 0 && !hidden; --g)
        hidden = k > old[g].lo - m && k < old[g].hi + m && old[g].offset - par > min_parallax;
    }
    if (hidden) {
      markOccluded(st[j * stride]);
      ++run;
      connected = false;
#if TRICAM_OCCLUSION_X86
      if constexpr (kAvx512) {  // the run most likely goes on: test the following points 16 at a time
        const int f = hiddenRunAvx512(c, j + 1, cn, Segment{cur_lo, cur_hi, cur_off}, old, nold, m, min_parallax);
        run += markRunAvx512(st, kStride, c, j + 1, f);
        j = f - 1;
      } else if constexpr (kAvx2) {  // the same, 8 at a time, and the hidden points marked one by one
        const int f = hiddenRunAvx2(c, j + 1, cn, Segment{cur_lo, cur_hi, cur_off}, old, nold, m, min_parallax);
        for (int i = j + 1; i < f; ++i)
          if (testBit(c.valid, i)) {
            markOccluded(st[i * stride]);
            ++run;
          }
        j = f - 1;
      }
#endif
      continue;
    }
    if (run > 0) {
      pending = p.alpha == 0.0f ? p.dilation : farEnd(p.dilation, p.alpha, run);  // (floor(0.5) = 0)
      run = 0;
    }
    if (pending > 0) {
      markOccluded(st[j * stride]);
      --pending;
    }
    if (testBit(c.outlier, j)) continue;
    if (connected && k >= prev - tolerance && k - prev <= join) {
      cur_lo = std::min(cur_lo, k);
      cur_hi = std::max(cur_hi, k);
      top = std::max(top, cur_hi);
      cur_off = std::max(cur_off, par);
    } else {
      if (top > -std::numeric_limits<float>::infinity()) {  // the newest segment becomes an old one
        if (nold == kMaxSegments - 1) {                      // forget the oldest surface piece
          std::copy(old + 1, old + nold, old);
          --nold;
        }
        old[nold++] = {cur_lo, cur_hi, cur_off};
      }
      cur_lo = cur_hi = k;
      cur_off = par;
      top = std::max(top, k);
    }
    prev = k;
    connected = true;
    if (pending == 0 && top == k) {  // in-order stretch j + 1 … e − 1 (see above)
      const int e = std::min(nextClear(c.in_order, j + 1), cn);
      if (e > j + 1) {
        cur_hi = top = prev = c.keys()[e - 1];
#if TRICAM_OCCLUSION_X86
        if constexpr (kAvx512)
          cur_off = std::max(cur_off, rangeMaxAvx512(c.pars, j + 1, e));
        else if constexpr (kAvx2)
          cur_off = std::max(cur_off, rangeMaxAvx2(c.pars, j + 1, e));
        else
#endif
          cur_off = std::max(cur_off, rangeMax(c.pars, j + 1, e));
        j = e - 1;
      }
    }
  }
  s.cur_lo = cur_lo;
  s.cur_hi = cur_hi;
  s.cur_off = cur_off;
  s.top = top;
  s.prev = prev;
  s.connected = connected;
  s.run = run;
  s.pending = pending;
  s.nold = nold;
}

template <bool kQuantize, int kStride, bool kAvx512>
__attribute__((always_inline)) inline void improvedLineImpl(const float* key, float sign, const float* depth,
                                                            std::uint8_t* status, std::ptrdiff_t start,
                                                            std::ptrdiff_t stride_arg, int n,
                                                            const OcclusionParams& p, float footprint) {
  const std::ptrdiff_t stride = kStride != 0 ? kStride : stride_arg;
  const PrepParams q = prepParams(p, sign, footprint, depth);
  ScanState s;
  Chunk c;
  float last_key = std::numeric_limits<float>::quiet_NaN();  // the line's first point has no predecessor
  for (int i0 = 0; i0 < n; i0 += kChunk) {
    const int cn = std::min(kChunk, n - i0);
    prepChunk<kQuantize, kStride, kAvx512>(key, depth, start, stride, i0, cn, n, q, last_key, c);
    scanChunk<kStride, kAvx512>(s, c, status + start + static_cast<std::ptrdiff_t>(i0) * stride, stride, cn, q, p);
    last_key = testBit(c.valid, cn - 1) ? c.keys()[cn - 1] : std::numeric_limits<float>::quiet_NaN();
  }
}

#if TRICAM_OCCLUSION_X86
/// The whole line compiled for AVX-512 (the scan inlined, so that its vector helpers are too).
template <bool kQuantize, int kStride>
TRICAM_OCCLUSION_AVX512 void improvedLineAvx512(const float* key, float sign, const float* depth,
                                                std::uint8_t* status, std::ptrdiff_t start, int n,
                                                const OcclusionParams& p, float footprint) {
  improvedLineImpl<kQuantize, kStride, true>(key, sign, depth, status, start, kStride, n, p, footprint);
}

/// Every row of a width × height grid, scanned in direction kStride (one call for the grid: no dispatch and
/// no call per row), with the kernels of kAvx512 (true) or the portable ones; inlined into ISA-specific copies.
template <bool kQuantize, int kStride, bool kAvx512, bool kAvx2 = false>
__attribute__((always_inline)) inline void improvedRows(const float* key, float sign, const float* depth,
                                                        std::uint8_t* status, int width, int height,
                                                        const OcclusionParams& p, float footprint) {
  auto start = [&](int r) {
    const std::ptrdiff_t row = static_cast<std::ptrdiff_t>(r) * width;
    return kStride > 0 ? row : row + width - 1;
  };
  if (width > kChunk) {
    for (int r = 0; r < height; ++r)
      improvedLineImpl<kQuantize, kStride, kAvx512>(key, sign, depth, status, start(r), kStride, width, p, footprint);
    return;
  }
  // One chunk per row: the next row's pre-pass (vector work, independent of the scan) is issued before this
  // row's scan (branchy scalar work), so that the processor overlaps them.
  const PrepParams q = prepParams(p, sign, footprint, depth);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Chunk c[2];
  if (height > 0)
    prepChunk<kQuantize, kStride, kAvx512, kAvx2>(key, depth, start(0), kStride, 0, width, width, q, nan, c[0]);
  for (int r = 0; r < height; ++r) {
    if (r + 1 < height)
      prepChunk<kQuantize, kStride, kAvx512, kAvx2>(key, depth, start(r + 1), kStride, 0, width, width, q, nan,
                                                    c[(r + 1) & 1]);
    ScanState s;
    scanChunk<kStride, kAvx512, kAvx2>(s, c[r & 1], status + start(r), kStride, width, q, p);
  }
}

/// flatten: GCC otherwise keeps rangeMaxAvx512 out of line (always_inline is refused there: the generic scan
/// that calls it has no AVX-512 target); inlined, BM_StageDetect 31.5 -> 31.0 us, BM_Fuse 106 -> 105 us.
template <bool kQuantize, int kStride>
TRICAM_OCCLUSION_AVX512 __attribute__((flatten)) void improvedRowsAvx512(const float* key, float sign,
                                                                         const float* depth, std::uint8_t* status,
                                                                         int width, int height,
                                                                         const OcclusionParams& p, float footprint) {
  improvedRows<kQuantize, kStride, true>(key, sign, depth, status, width, height, p, footprint);
}

/// The portable kernels compiled for AVX2 (wider auto-vectorized pre-pass; AVX2 implies no FMA, so the same
/// float operations as the baseline copy).
template <bool kQuantize, int kStride>
__attribute__((target("avx2"))) void improvedRowsAvx2(const float* key, float sign, const float* depth,
                                                      std::uint8_t* status, int width, int height,
                                                      const OcclusionParams& p, float footprint) {
  improvedRows<kQuantize, kStride, false, true>(key, sign, depth, status, width, height, p, footprint);
}
#endif

template <bool kQuantize>
void improvedLineQ(const float* key, float sign, const float* depth, std::uint8_t* status, std::ptrdiff_t start,
                   std::ptrdiff_t stride, int n, const OcclusionParams& p, float footprint) {
  if (stride == 1 || stride == -1) {
#if TRICAM_OCCLUSION_X86
    if (detail::simdLevel() >= 2) {
      if (stride == 1) return improvedLineAvx512<kQuantize, 1>(key, sign, depth, status, start, n, p, footprint);
      return improvedLineAvx512<kQuantize, -1>(key, sign, depth, status, start, n, p, footprint);
    }
#endif
    if (stride == 1) return improvedLineImpl<kQuantize, 1, false>(key, sign, depth, status, start, 1, n, p, footprint);
    return improvedLineImpl<kQuantize, -1, false>(key, sign, depth, status, start, -1, n, p, footprint);
  }
  improvedLineImpl<kQuantize, 0, false>(key, sign, depth, status, start, stride, n, p, footprint);
}

void improvedLine(const float* key, float sign, const float* depth, std::uint8_t* status, std::ptrdiff_t start,
                  std::ptrdiff_t stride, int n, const OcclusionParams& p, float footprint) {
  if (p.quantize) return improvedLineQ<true>(key, sign, depth, status, start, stride, n, p, footprint);
  improvedLineQ<false>(key, sign, depth, status, start, stride, n, p, footprint);
}

}  // namespace

namespace detail {
int simdLevel() {
#if TRICAM_OCCLUSION_X86
  static const int level = [] {
    int l = 0;
    if (__builtin_cpu_supports("avx2")) l = 1;
    if (l == 1 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
        __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("popcnt"))
      l = 2;
    if (const char* cap = std::getenv("TRICAM_SIMD")) {
      if (std::strcmp(cap, "sse2") == 0) l = 0;
      if (std::strcmp(cap, "avx2") == 0 && l > 1) l = 1;
    }
    return l;
  }();
  return level;
#else
  return 0;
#endif
}
}  // namespace detail

void detectOcclusionLine(const float* key, float sign, const float* depth, std::uint8_t* status,
                         std::ptrdiff_t start, std::ptrdiff_t stride, int n, const OcclusionParams& p,
                         float footprint) {
  switch (p.method) {
    case OcclusionMethod::kPaper: paperLine(key, sign, status, start, stride, n, p.alpha); break;
    case OcclusionMethod::kImproved: improvedLine(key, sign, depth, status, start, stride, n, p, footprint); break;
    case OcclusionMethod::kVisibility: detectVisibilityLine(key, sign, status, start, stride, n, p, footprint); break;
    default: break;  // none; the z-buffers are not scan-line methods
  }
}

void detectOcclusionScan(const float* u, const float* v, const float* depth, std::uint8_t* status, int width,
                         int height, const ScanPlan& plan, const OcclusionParams& p, float footprint) {
  const float sign = plan.reverse ? -1.0f : 1.0f;
#if TRICAM_OCCLUSION_X86
  if (plan.along_rows && p.method == OcclusionMethod::kImproved && detail::simdLevel() >= 1) {
    using Rows = void (*)(const float*, float, const float*, std::uint8_t*, int, int, const OcclusionParams&, float);
    // [AVX-512][quantize][reverse]
    static constexpr Rows kRows[2][2][2] = {
        {{improvedRowsAvx2<false, 1>, improvedRowsAvx2<false, -1>}, {improvedRowsAvx2<true, 1>, improvedRowsAvx2<true, -1>}},
        {{improvedRowsAvx512<false, 1>, improvedRowsAvx512<false, -1>},
         {improvedRowsAvx512<true, 1>, improvedRowsAvx512<true, -1>}}};
    return kRows[detail::simdLevel() >= 2][p.quantize][plan.reverse](u, sign, depth, status, width, height, p,
                                                                      footprint);
  }
#endif
  if (plan.along_rows) {
    for (int r = 0; r < height; ++r) {
      const std::ptrdiff_t row = static_cast<std::ptrdiff_t>(r) * width;
      const std::ptrdiff_t start = plan.reverse ? row + width - 1 : row;
      detectOcclusionLine(u, sign, depth, status, start, plan.reverse ? -1 : 1, width, p, footprint);
    }
  } else {
    for (int c = 0; c < width; ++c) {
      const std::ptrdiff_t start = plan.reverse ? static_cast<std::ptrdiff_t>(height - 1) * width + c : c;
      detectOcclusionLine(v, sign, depth, status, start, plan.reverse ? -width : width, height, p, footprint);
    }
  }
}

}  // namespace tricam
