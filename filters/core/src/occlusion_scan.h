// tricam — private: the improved occlusion scan (detectOcclusionLine / detectOcclusionScan, method kImproved),
// shared by the portable copy in occlusion.cpp and the instruction-set copies in isa/occlusion_*.cpp. Everything
// here has internal linkage, so that the code each copy compiles stays in its own translation unit.
#pragma once

#include <tricam/core/occlusion.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "isa/target.h"
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tricam {
namespace {


inline void markOccluded(std::uint8_t& s) {
  if (s == kVisible) s = kOccluded;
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

/// Far-end points of an occluded run of `run` points.
inline int farEnd(int dilation, float alpha, int run) {
  return dilation + static_cast<int>(std::floor(product(alpha, static_cast<float>(run)) + 0.5f));
}

#if TRICAM_X86
// Declared in every copy, defined in the one that calls them.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
// The instruction-set helpers of the scan, defined in isa/occlusion_avx512.cpp and isa/occlusion_avx2.cpp; the
// generic templates below call them only in the copies compiled there.
template <bool kQuantize, bool kGuard, bool kTolerance>
TRICAM_TARGET_AVX512 inline void prepAvx512(const float* line_key, const float* line_depth, int dir, int i0,
                                             int cn, int n, const PrepParams& q, float last_key, Chunk& c);
TRICAM_TARGET_AVX512 inline float rangeMaxAvx512(const float* pars, int a, int b);
TRICAM_TARGET_AVX512 inline int hiddenRunAvx512(const Chunk& c, int x, int cn, const Segment& cur,
                                                 const Segment* old, int nold, float m, float min_parallax);
TRICAM_TARGET_AVX512 inline int markRunAvx512(std::uint8_t* st, int dir, const Chunk& c, int from, int to);
template <bool kQuantize, bool kGuard, bool kTolerance>
TRICAM_TARGET_AVX2 inline void prepAvx2(const float* line_key, const float* line_depth, int dir, int i0, int cn,
                                         int n, const PrepParams& q, float last_key, Chunk& c);
TRICAM_TARGET_AVX2 inline float rangeMaxAvx2(const float* pars, int a, int b);
TRICAM_TARGET_AVX2 inline int hiddenRunAvx2(const Chunk& c, int x, int cn, const Segment& cur, const Segment* old,
                                             int nold, float m, float min_parallax);
#pragma GCC diagnostic pop

/// Bits x … x + 15 of a chunk's bit mask.
inline unsigned bits16(const std::uint64_t* bits, int x) {
  const int w = x >> 6, o = x & 63;
  std::uint64_t b = bits[w] >> o;
  if (o > 48 && w + 1 < kWords) b |= bits[w + 1] << (64 - o);
  return static_cast<unsigned>(b & 0xffffu);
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
#if TRICAM_X86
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
#if TRICAM_X86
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
#if TRICAM_X86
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

}  // namespace
}  // namespace tricam
