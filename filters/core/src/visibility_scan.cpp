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

/// ⌊x⌋ for finite x of moderate size (image coordinates), without a library call.
inline float floorFast(float x) {
  const float t = static_cast<float>(static_cast<int>(x));
  return t > x ? t - 1.0f : t;
}

}  // namespace

void detectVisibilityLine(const float* key, float sign, std::uint8_t* status, std::ptrdiff_t start,
                          std::ptrdiff_t stride, int n, const OcclusionParams& p, float footprint) {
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
  for (int i = next(0); i < n;) {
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

}  // namespace tricam
