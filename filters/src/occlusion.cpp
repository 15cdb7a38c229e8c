#include <tricam/occlusion.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tricam {

OcclusionMethod parseOcclusionMethod(const std::string& name) {
  if (name == "none") return OcclusionMethod::kNone;
  if (name == "paper") return OcclusionMethod::kPaper;
  if (name == "improved" || name == "default") return OcclusionMethod::kImproved;
  if (name == "zbuffer") return OcclusionMethod::kZBuffer;
  throw std::invalid_argument("unknown occlusion method '" + name +
                              "': expected one of none, paper, improved, zbuffer");
}

const char* toString(OcclusionMethod m) {
  switch (m) {
    case OcclusionMethod::kNone: return "none";
    case OcclusionMethod::kPaper: return "paper";
    case OcclusionMethod::kImproved: return "improved";
    case OcclusionMethod::kZBuffer: return "zbuffer";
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
// Implementation notes (the results are those of the straightforward formulation, bit for bit):
// - The line is processed in chunks of kChunk points. A branch-free pre-pass per chunk (it vectorizes)
//   computes every point's key (NaN for invalid points), parallax offset and outlier flag; the sequential
//   scan then only reads them.
// - The newest segment, which nearly every visible point extends, lives in registers (cur_*); only older
//   ones are in the array, so the scan carries no dependency through memory from one point to the next.
// - Stretches of in-order points are handled in a tight loop: when a point leaves the scan with nothing pending
//   and the newest segment's end equal to both `top` and `prev` (it extended or started the newest segment
//   and is the furthest key so far), a following point whose key is valid, at or beyond prev + margin
//   (so the fast path says "not hidden"), connected to prev (within tolerance and `connect`) and not an
//   outlier would only extend the newest segment: hi = top = prev = its key, offset = max(offset, its
//   parallax), lo unchanged (its key is above prev ≥ lo). The pre-pass flags such points ("in order", which
//   depends only on the point and its predecessor), and the scan then takes them at a few instructions each.
// - "hidden" is an OR over the segments, so the order in which they are tested does not matter; `top` is
//   an upper bound of every segment's end (it never decreases, even when the oldest segment is dropped), so
//   a key at or beyond top + margin cannot be hidden and skips the test (the common, in-order case).
constexpr int kMaxSegments = 32;
constexpr int kChunk = 256;

inline bool finiteKey(float a) { return std::fabs(a) <= std::numeric_limits<float>::max(); }

template <bool kQuantize, int kStride>
void improvedLineImpl(const float* key, float sign, const float* depth, std::uint8_t* status,
                      std::ptrdiff_t start, std::ptrdiff_t stride_arg, int n, const OcclusionParams& p,
                      float footprint) {
  struct Segment {
    float lo, hi, offset;
  };
  const std::ptrdiff_t stride = kStride != 0 ? kStride : stride_arg;
  Segment old[kMaxSegments - 1];  // every segment but the newest, oldest first
  int nold = 0;
  float cur_lo = 0.0f, cur_hi = 0.0f, cur_off = 0.0f;  // the newest segment (once `top` is finite)
  float top = -std::numeric_limits<float>::infinity();  // ≥ every segment's hi
  const float m = kQuantize ? 0.5f : p.margin * footprint;
  const float join = p.connect * footprint;
  const float tolerance = p.tolerance, min_parallax = p.min_parallax, alpha = p.alpha;
  const int dilation = p.dilation;
  const bool guard = p.outlier_guard > 0.0f && depth != nullptr;
  const float keep = 1.0f - p.outlier_guard;
  float prev = 0.0f;
  bool connected = false;  // may the next visible point extend the newest segment?
  int run = 0;             // points in the current occluded run
  int pending = 0;         // far-end points still to mark
  alignas(64) float key_buf[kChunk + 1];
  float* const keys = key_buf + 1;  // keys[-1]: the last key of the previous chunk
  alignas(64) float pars[kChunk];
  alignas(64) std::uint8_t outlier[kChunk];
  alignas(64) std::uint8_t in_order[kChunk];
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  keys[-1] = nan;  // the line's first point has no predecessor
  for (int i0 = 0; i0 < n; i0 += kChunk) {
    const int cn = std::min(kChunk, n - i0);
    const float* const kp = key + start + static_cast<std::ptrdiff_t>(i0) * stride;
    for (int j = 0; j < cn; ++j) {
      const float kv = kp[j * stride];
      const float raw = sign * kv;
      // Pixel ownership: compare the colour pixels the points land in rather than their exact positions.
      const float k = kQuantize ? sign * std::floor(kv + 0.5f) : raw;
      keys[j] = finiteKey(raw) ? k : nan;
      pars[j] = raw - footprint * static_cast<float>(i0 + j);
    }
    if (guard) {
      // A point nearer than both line neighbours by more than the guard fraction is an isolated outlier; NaN
      // neighbours make both comparisons false. The line's first and last points have one neighbour only.
      const float* const dp = depth + start + static_cast<std::ptrdiff_t>(i0) * stride;
      const int j0 = i0 == 0 ? 1 : 0;
      const int j1 = i0 + cn == n ? cn - 1 : cn;
      for (int j = 0; j < j0; ++j) outlier[j] = 0;
      for (int j = j0; j < j1; ++j) {
        const float d = dp[j * stride];
        outlier[j] = (d < dp[(j - 1) * stride] * keep) & (d < dp[(j + 1) * stride] * keep);
      }
      for (int j = std::max(j1, j0); j < cn; ++j) outlier[j] = 0;
    }
    for (int j = 0; j < cn; ++j) {
      const float k = keys[j], kp = keys[j - 1];
      in_order[j] = finiteKey(k) & finiteKey(kp) & !(k < kp + m) & (k >= kp - tolerance) & (k - kp <= join);
    }
    if (guard)
      for (int j = 0; j < cn; ++j) in_order[j] &= !outlier[j];
    for (int j = 0; j < cn; ++j) {
      const float k = keys[j];
      if (!finiteKey(k)) continue;
      const float par = pars[j];
      bool hidden = false;
      if (k < top + m) {  // a finite top means the newest segment exists
        hidden = k > cur_lo - m && k < cur_hi + m && cur_off - par > min_parallax;
        for (int s = nold - 1; s >= 0 && !hidden; --s) {
          const Segment& g = old[s];
          hidden = k > g.lo - m && k < g.hi + m && g.offset - par > min_parallax;
        }
      }
      if (hidden) {
        markOccluded(status[start + static_cast<std::ptrdiff_t>(i0 + j) * stride]);
        ++run;
        connected = false;
        continue;
      }
      if (run > 0) {
        pending = dilation + static_cast<int>(std::floor(alpha * run + 0.5f));
        run = 0;
      }
      if (pending > 0) {
        markOccluded(status[start + static_cast<std::ptrdiff_t>(i0 + j) * stride]);
        --pending;
      }
      if (guard && outlier[j]) continue;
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
      if (pending == 0 && top == k) {  // in-order stretch (see above)
        float hi = k, off = cur_off;
        while (j + 1 < cn && in_order[j + 1]) {
          ++j;
          hi = keys[j];
          off = std::max(off, pars[j]);
        }
        cur_hi = top = prev = hi;
        cur_off = off;
      }
    }
    keys[-1] = keys[cn - 1];
  }
}

void improvedLine(const float* key, float sign, const float* depth, std::uint8_t* status, std::ptrdiff_t start,
                  std::ptrdiff_t stride, int n, const OcclusionParams& p, float footprint) {
  if (p.quantize) {
    if (stride == 1) return improvedLineImpl<true, 1>(key, sign, depth, status, start, 1, n, p, footprint);
    if (stride == -1) return improvedLineImpl<true, -1>(key, sign, depth, status, start, -1, n, p, footprint);
    return improvedLineImpl<true, 0>(key, sign, depth, status, start, stride, n, p, footprint);
  }
  if (stride == 1) return improvedLineImpl<false, 1>(key, sign, depth, status, start, 1, n, p, footprint);
  if (stride == -1) return improvedLineImpl<false, -1>(key, sign, depth, status, start, -1, n, p, footprint);
  improvedLineImpl<false, 0>(key, sign, depth, status, start, stride, n, p, footprint);
}

}  // namespace

void detectOcclusionLine(const float* key, float sign, const float* depth, std::uint8_t* status,
                         std::ptrdiff_t start, std::ptrdiff_t stride, int n, const OcclusionParams& p,
                         float footprint) {
  switch (p.method) {
    case OcclusionMethod::kPaper: paperLine(key, sign, status, start, stride, n, p.alpha); break;
    case OcclusionMethod::kImproved: improvedLine(key, sign, depth, status, start, stride, n, p, footprint); break;
    default: break;  // none; z-buffer is not a scan-line method
  }
}

void detectOcclusionScan(const float* u, const float* v, const float* depth, std::uint8_t* status, int width,
                         int height, const ScanPlan& plan, const OcclusionParams& p, float footprint) {
  const float sign = plan.reverse ? -1.0f : 1.0f;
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

void detectOcclusionZBuffer(const float* u, const float* v, const float* depth, const float* footprint_x,
                            const float* footprint_y, std::uint8_t* status, std::size_t n, int image_width,
                            int image_height, const OcclusionParams& p, float* zbuf) {
  const float inf = std::numeric_limits<float>::infinity();
  std::fill(zbuf, zbuf + static_cast<std::size_t>(image_width) * image_height, inf);
  auto box = [&](std::size_t i, int& x0, int& x1, int& y0, int& y1) {
    float hx = footprint_x ? footprint_x[i] * p.zbuffer_footprint : 0.0f;
    float hy = footprint_y ? footprint_y[i] * p.zbuffer_footprint : 0.0f;
    if (!(hx > 0.0f)) hx = 0.0f;
    if (!(hy > 0.0f)) hy = 0.0f;
    x0 = std::max(0, static_cast<int>(std::lround(u[i] - hx)));
    x1 = std::min(image_width - 1, static_cast<int>(std::lround(u[i] + hx)));
    y0 = std::max(0, static_cast<int>(std::lround(v[i] - hy)));
    y1 = std::min(image_height - 1, static_cast<int>(std::lround(v[i] + hy)));
  };
  // Pass 1: splat. Points outside the image but in front of the camera still occlude what is inside.
  for (std::size_t i = 0; i < n; ++i) {
    if (status[i] == kNoDepth || !std::isfinite(u[i]) || !std::isfinite(v[i])) continue;
    int x0, x1, y0, y1;
    box(i, x0, x1, y0, y1);
    const float z = depth[i];
    for (int y = y0; y <= y1; ++y) {
      float* row = zbuf + static_cast<std::size_t>(y) * image_width;
      for (int x = x0; x <= x1; ++x) row[x] = std::min(row[x], z);
    }
  }
  // Pass 2: a point is occluded if the buffer at its own pixel holds a clearly nearer surface.
  for (std::size_t i = 0; i < n; ++i) {
    if (status[i] != kVisible) continue;
    const int x = std::min(image_width - 1, std::max(0, static_cast<int>(std::lround(u[i]))));
    const int y = std::min(image_height - 1, std::max(0, static_cast<int>(std::lround(v[i]))));
    const float zmin = zbuf[static_cast<std::size_t>(y) * image_width + x];
    if (depth[i] > zmin * (1.0f + p.zbuffer_tolerance)) status[i] = kOccluded;
  }
}

}  // namespace tricam
