// tricam — exact 1-D visibility along a scan line, at ToF resolution (method kVisibility).
//
// Along a scan line the colour camera sees the line's surfaces in the key order (its image coordinate along
// the line). Neighbouring valid points of one surface are joined by a segment; a segment covers the key
// interval between its two points, and the surface's first and last points also cover `extent` footprints
// around themselves (a ToF pixel has an extent, not only a centre). A point is occluded when a segment
// processed before it covers its colour pixel's centre and lies more than the tolerance in front of it.
//
// Why a single pass suffices, and why no colour-resolution buffer is needed: with f the footprint (key units
// per ToF pixel) and position t along the line, a point's parallax is key − f·t up to a constant. A segment
// crossing key c at (interpolated) position t has parallax c − f·t there, so at a fixed key the surface met
// earlier in the scan is the nearer one, and a point at position i with pixel centre c is f·(i − t) + (c − key)
// behind a segment that crosses c at t. Everything that can hide a point is therefore processed before it,
// and a segment that ended more than (tolerance + ½)/f positions ago hides whatever it covers. Such old
// segments are merged into a union of key intervals (few: one per hole a thin occluder leaves); the last few
// segments are kept exactly and tested with their positions.
//
// Depth discontinuities: two neighbours are one surface when their parallax differs by at most
// `discontinuity` footprints, or when the step continues the slope of the step before or after it within
// `slope` footprints (a steep surface the ToF camera samples sparsely: its parallax changes by a nearly
// constant amount per pixel, where a depth edge is a single jump). A segment whose key runs backwards is a
// surface facing away from the colour camera; it is drawn like any other and hides what lies behind it.
// A single point nearer than both its neighbours by more than the discontinuity (an outlier) is skipped.
#include <tricam/core/occlusion.h>

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tricam {

namespace {

constexpr int kMaxSpans = 96;  // disjoint covered intervals of the old segments
constexpr int kRecent = 16;    // segments kept with their positions (a power of two: a ring)

struct Span {
  float lo, hi;
};

/// A piece of surface: key k0 at position t0 to key k1 at position t1 (linear in between).
struct Piece {
  float k0, k1, t0, t1;
};

/// The union of the keys covered by old segments, as sorted disjoint intervals (fixed capacity).
struct Coverage {
  Span s[kMaxSpans];
  int n = 0;

  bool covers(float c) const {
    for (int i = n - 1; i >= 0; --i)
      if (s[i].lo <= c) return c <= s[i].hi;
    return false;
  }

  void insert(float a, float b) {
    int i = n;  // first interval that ends at or after a
    while (i > 0 && s[i - 1].hi >= a) --i;
    int j = i;  // intervals i … j − 1 overlap [a, b]
    while (j < n && s[j].lo <= b) ++j;
    if (j > i) {
      s[i].lo = std::min(s[i].lo, a);
      s[i].hi = std::max(s[j - 1].hi, b);
      std::copy(s + j, s + n, s + i + 1);
      n -= j - i - 1;
      return;
    }
    if (n == kMaxSpans) {  // full: widen the nearer neighbour instead of adding an interval
      if (i == n || (i > 0 && a - s[i - 1].hi < s[i].lo - b)) {
        s[i - 1].hi = std::max(s[i - 1].hi, b);
      } else {
        s[i].lo = std::min(s[i].lo, a);
      }
      return;
    }
    std::copy_backward(s + i, s + n, s + n + 1);
    s[i] = {a, b};
    ++n;
  }
};

struct LineScan {
  float f, tol, disc, slope, ext;
  bool guard;
  Coverage old;
  Piece recent[kRecent];
  int head = 0, count = 0;  // ring of the recent pieces, oldest at head
  float top = -std::numeric_limits<float>::infinity();  // largest key covered so far

  void retire() {
    const Piece& q = recent[head];
    old.insert(std::min(q.k0, q.k1), std::max(q.k0, q.k1));
    head = (head + 1) & (kRecent - 1);
    --count;
  }

  void push(const Piece& q) {
    if (count == kRecent) retire();
    recent[(head + count) & (kRecent - 1)] = q;
    ++count;
    top = std::max(top, std::max(q.k0, q.k1));
  }

  void footprint(float k, float t) { push({k - ext * f, k + ext * f, t - ext, t + ext}); }

  /// Retires the pieces that hide whatever they cover for every point at position i or later.
  void age(float i) {
    const float limit = (tol + 0.5f) / f;
    while (count > 0) {
      const Piece& q = recent[head];
      if (!(i - std::max(q.t0, q.t1) > limit)) break;
      retire();
    }
  }

  /// Is the point at position i, key k, pixel centre c hidden?
  bool hidden(float i, float k, float c) const {
    if (!(c <= top)) return false;
    if (old.covers(c)) return true;
    for (int g = 0; g < count; ++g) {
      const Piece& q = recent[(head + g) & (kRecent - 1)];
      if (!(c >= std::min(q.k0, q.k1) && c <= std::max(q.k0, q.k1))) continue;
      const float t = q.k1 == q.k0 ? std::min(q.t0, q.t1) : q.t0 + (c - q.k0) / (q.k1 - q.k0) * (q.t1 - q.t0);
      if (f * (i - t) + (c - k) > tol) return true;
    }
    return false;
  }
};

inline bool finiteKey(float a) { return std::fabs(a) <= std::numeric_limits<float>::max(); }

/// ⌊x⌋ without a library call. A float of magnitude 2^23 or more is a whole number already, and NaN stays NaN
/// (the int conversion would be undefined for both).
inline float floorFast(float x) {
  if (!(std::fabs(x) < 8388608.0f)) return x;
  const float t = static_cast<float>(static_cast<int>(x));
  return t > x ? t - 1.0f : t;
}

/// Whether points m … m + 7 all pass the in-order test against their predecessor (fast path 1 below):
/// |Δkey − f| ≤ disc, Δkey ≥ 0 and key > previous key + ½. SSE2 for contiguous rows, else scalar without
/// branches; NaN keys fail.
template <int kStride>
inline bool inOrderBlock(const float* kp, int m, std::ptrdiff_t stride, float sign, float f, float disc) {
#if defined(__SSE2__)
  if (kStride == 1 || kStride == -1) {
    auto load = [&](int a) {  // keys a … a + 3 in line order
      if (kStride == 1) return _mm_loadu_ps(kp + a);
      const __m128 r = _mm_loadu_ps(kp - a - 3);
      return _mm_shuffle_ps(r, r, _MM_SHUFFLE(0, 1, 2, 3));
    };
    const __m128 sg = _mm_set1_ps(sign), vf = _mm_set1_ps(f), vd = _mm_set1_ps(disc), half = _mm_set1_ps(0.5f);
    const __m128 zero = _mm_setzero_ps(), abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    int bad = 0;
    for (int b = 0; b < 8; b += 4) {
      const __m128 k = _mm_mul_ps(sg, load(m + b)), k0 = _mm_mul_ps(sg, load(m + b - 1));
      const __m128 d = _mm_sub_ps(k, k0);
      const __m128 ok = _mm_and_ps(_mm_and_ps(_mm_cmple_ps(_mm_and_ps(_mm_sub_ps(d, vf), abs_mask), vd),
                                              _mm_cmpge_ps(d, zero)),
                                   _mm_cmpgt_ps(k, _mm_add_ps(k0, half)));
      bad |= _mm_movemask_ps(ok) ^ 0xf;
    }
    return bad == 0;
  }
#endif
  float k[9];
  for (int t = 0; t < 9; ++t) k[t] = sign * kp[(m + t - 1) * stride];
  int ok = 1;
  for (int t = 0; t < 8; ++t) {
    const float d = k[t + 1] - k[t];
    ok &= static_cast<int>(std::fabs(d - f) <= disc) & static_cast<int>(d >= 0.0f) &
          static_cast<int>(k[t + 1] > k[t] + 0.5f);
  }
  return ok != 0;
}

/// The scan; kStride = 1 or −1 fixes the stride at compile time (rows), 0 takes it from `line_stride`.
template <int kStride>
void visibilityLine(const float* key, float sign, std::uint8_t* status, std::ptrdiff_t start,
                    std::ptrdiff_t line_stride, int n, const OcclusionParams& p, float footprint) {
  const std::ptrdiff_t stride = kStride != 0 ? kStride : line_stride;
  LineScan s;
  s.f = footprint > 0.0f ? footprint : 1.0f;
  s.tol = p.visibility_tolerance_px;
  s.disc = p.visibility_discontinuity * s.f;
  s.slope = p.visibility_slope * s.f;
  s.ext = p.visibility_extent;
  s.guard = p.visibility_guard;
  auto K = [&](int i) { return sign * key[start + i * stride]; };
  auto valid = [&](int i) { return finiteKey(key[start + i * stride]); };
  auto next = [&](int i) {
    while (i < n && !valid(i)) ++i;
    return i;
  };
  // In-order stretch: points that joined their predecessor and moved the key beyond everything seen so far
  // by more than half a pixel cannot be hidden, so their segments are not stored one by one. The stretch's
  // segments run from point `sa` to the previous point; `flush` stores them when a point needs testing (the
  // old ones as one interval of the union, the last few exactly).
  bool stretch = false;
  int sa = 0;
  int skipped = -1;  // the last outlier left out (see below); it is no point of a stretch
  auto flush = [&](int i, int last) {
    stretch = false;
    Piece tmp[kRecent];
    int m = 0;
    int j = last;
    const float limit = (s.tol + 0.5f) / s.f;
    while (j > sa) {
      int a = j - 1;
      while (!valid(a) || a == skipped) --a;
      if (static_cast<float>(i - j) > limit || m == kRecent) {  // this segment and the earlier ones are old
        s.old.insert(K(sa), K(j));
        break;
      }
      tmp[m++] = {K(a), K(j), static_cast<float>(a), static_cast<float>(j)};
      j = a;
    }
    while (m > 0) s.push(tmp[--m]);
  };
  int q = -1;                      // previous valid point
  float kq = 0.0f, step_q = 0.0f;  // its key; the parallax step that led to it
  bool joined_q = false;           // whether that step joined it to its predecessor
  const float* kp = key + start;  // element i of the line at kp[i * stride]
  for (int i = next(0); i < n;) {
    if (q >= 0 && q == i - 1) {
      // Fast path 1, the in-order run: consecutive points whose parallax step stays within the discontinuity
      // and whose key moves beyond all coverage by more than half a pixel. Exactly what the general step
      // below does for such a point (extend the stretch), in a loop with one well-predicted exit.
      float top = s.top, kk = kq, st = step_q;
      int m = i;
      const float f = s.f, disc = s.disc;
      auto inOrder = [f, disc](float k, float d, float above) {
        return std::fabs(d - f) <= disc && d >= 0.0f && k > above + 0.5f;
      };
      {
        const float k = sign * kp[i * stride];
        const float d = k - kk;
        if (inOrder(k, d, top)) {
          st = d - s.f;
          top = kk = k;
          m = i + 1;
        }
      }
      if (m > i) {  // from here on top == kk: the test needs consecutive keys only
        // Blocks of eight with one branch each (the compiler vectorizes the test), then point by point.
        while (m + 8 <= n) {
          if (!inOrderBlock<kStride>(kp, m, stride, sign, f, disc)) break;
          m += 8;
        }
        if (m - 1 > i) {
          kk = top = sign * kp[(m - 1) * stride];
          st = kk - sign * kp[(m - 2) * stride] - s.f;
        }
        for (; m < n; ++m) {
          const float k = sign * kp[m * stride];
          const float d = k - kk;
          if (!inOrder(k, d, top)) break;
          st = d - s.f;
          top = k;
          kk = k;
        }
      }
      if (m > i) {
        if (!stretch) {
          stretch = true;
          sa = q;
        }
        s.top = top;
        q = m - 1;
        kq = kk;
        step_q = st;
        joined_q = true;
        i = next(m);
        continue;
      }
      // Fast path 2, the hidden run: no stretch pending, no recent piece (nothing to test with positions),
      // and consecutive points joined to their predecessor whose segment and pixel centre lie inside one
      // interval of the union of old coverage. Each is hidden, and its segment would add nothing to the
      // union, so it is not stored: exactly the general step's result for such a point.
      if (!stretch) s.age(static_cast<float>(i));  // as the general step does before its test
      if (!stretch && s.count == 0 && s.old.n > 0) {
        const float c0 = sign * floorFast(kp[i * stride] + 0.5f);
        int g = s.old.n - 1;
        while (g >= 0 && s.old.s[g].lo > c0) --g;
        if (g >= 0) {
          const float lo = s.old.s[g].lo, hi = s.old.s[g].hi;
          float kk = kq, st = step_q;
          int m = i;
          for (; m < n; ++m) {
            const float raw = kp[m * stride];
            const float k = sign * raw;
            const float d = k - kk;
            const float c = sign * floorFast(raw + 0.5f);
            if (!(std::fabs(d - s.f) <= s.disc && std::min(k, kk) >= lo && std::max(k, kk) <= hi && c >= lo &&
                  c <= hi))
              break;
            std::uint8_t& sv = status[start + m * stride];
            if (sv == kVisible) sv = kOccluded;
            st = d - s.f;
            kk = k;
          }
          if (m > i) {
            q = m - 1;
            kq = kk;
            step_q = st;
            joined_q = true;
            i = next(m);
            continue;
          }
        }
      }
    }
    const int j = next(i + 1);
    const float raw = key[start + i * stride];
    const float k = sign * raw;
    const float t = static_cast<float>(i);
    bool joined = false;
    float step = 0.0f;
    if (q >= 0) {
      step = (k - kq) - s.f * static_cast<float>(i - q);
      joined = std::fabs(step) <= s.disc;
      if (!joined && s.slope > 0.0f) {
        // A steep surface keeps its slope on at least one side of this step; a depth edge is a lone jump.
        bool continues = joined_q && std::fabs(step - step_q) <= s.slope;
        if (!continues && j < n) {
          const float step_next = (K(j) - k) - s.f * static_cast<float>(j - i);
          continues = std::fabs(step_next - step) <= s.slope;
        }
        joined = continues;
      }
      if (joined && k >= kq && k > s.top + 0.5f) {  // in order: its pixel centre lies beyond all coverage
        if (!stretch) {
          stretch = true;
          sa = q;
        }
        s.top = k;
        q = i;
        kq = k;
        step_q = step;
        joined_q = true;
        i = j;
        continue;
      }
      if (!joined && s.guard && j < n && step > s.disc &&
          (K(j) - k) - s.f * static_cast<float>(j - i) < -s.disc) {
        // Nearer than both neighbours and joined to neither: an isolated outlier (a ToF flying or
        // low-amplitude pixel), not a surface. It hides nothing, and its neighbours join across it.
        if (stretch) flush(i, q);
        skipped = i;
        i = j;
        continue;
      }
      if (stretch) flush(i, q);
      if (!joined && s.ext > 0.0f) s.footprint(kq, static_cast<float>(q));  // the end of q's surface
    }
    s.age(t);
    const float c = sign * floorFast(raw + 0.5f);  // the centre of the colour pixel the point falls in
    if (s.hidden(t, k, c)) {
      std::uint8_t& st = status[start + i * stride];
      if (st == kVisible) st = kOccluded;
    }
    if (joined) {
      s.push({kq, k, static_cast<float>(q), t});
    } else if (s.ext > 0.0f) {
      s.footprint(k, t);  // the start of a new surface
    }
    q = i;
    kq = k;
    step_q = step;
    joined_q = joined;
    i = j;
  }
}

}  // namespace

void detectVisibilityLine(const float* key, float sign, std::uint8_t* status, std::ptrdiff_t start,
                          std::ptrdiff_t stride, int n, const OcclusionParams& p, float footprint) {
  if (stride == 1) return visibilityLine<1>(key, sign, status, start, stride, n, p, footprint);
  if (stride == -1) return visibilityLine<-1>(key, sign, status, start, stride, n, p, footprint);
  visibilityLine<0>(key, sign, status, start, stride, n, p, footprint);
}

}  // namespace tricam
