// The improved occlusion scan in its plain formulation: one point at a time, every segment in an array. The
// kernels in occlusion_scan.h and isa/ compute exactly its states (the tests compare them on random lines and
// grids at every instruction-set level).
#include <tricam/core/occlusion.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace tricam {
namespace detail {

void improvedOcclusionLineReference(const float* key, float sign, const float* depth, std::uint8_t* status,
                                    std::ptrdiff_t start, std::ptrdiff_t stride, int n, const OcclusionParams& p,
                                    float footprint) {
  constexpr int kMaxSegments = 32;
  struct Segment {
    float lo, hi, offset;
  };
  Segment seg[kMaxSegments];
  int nseg = 0;
  float top = -std::numeric_limits<float>::infinity();  // the largest segment end, max over seg[].hi
  const float m = p.quantize ? 0.5f : p.margin * footprint;
  const float join = p.connect * footprint;
  float prev = 0.0f;
  bool connected = false;  // may the next visible point extend the newest segment?
  int run = 0;             // points in the current occluded run
  int pending = 0;         // far-end points still to mark
  const bool guard = p.outlier_guard > 0.0f && depth != nullptr;
  for (int i = 0; i < n; ++i) {
    const std::ptrdiff_t idx = start + i * stride;
    const float raw = sign * key[idx];
    if (!std::isfinite(raw)) continue;
    // Pixel ownership: compare the colour pixels the points land in rather than their exact positions.
    const float k = p.quantize ? sign * std::floor(key[idx] + 0.5f) : raw;
    const float par = raw - footprint * static_cast<float>(i);
    bool hidden = false;
    // Fast path: a key beyond every segment (the common, in-order case) cannot be hidden.
    if (k < top + m)
      for (int s = nseg - 1; s >= 0; --s) {
        const Segment& g = seg[s];
        if (k > g.lo - m && k < g.hi + m && g.offset - par > p.min_parallax) {
          hidden = true;
          break;
        }
      }
    if (hidden) {
      if (status[idx] == kVisible) status[idx] = kOccluded;
      ++run;
      connected = false;
      continue;
    }
    if (run > 0) {
      pending = p.dilation + static_cast<int>(std::floor(p.alpha * run + 0.5f));
      run = 0;
    }
    if (pending > 0) {
      if (status[idx] == kVisible) status[idx] = kOccluded;
      --pending;
    }
    if (guard && i > 0 && i + 1 < n) {
      const float d = depth[idx];
      // NaN neighbours make both comparisons false: such a point is not called isolated.
      if (d < depth[idx - stride] * (1.0f - p.outlier_guard) && d < depth[idx + stride] * (1.0f - p.outlier_guard))
        continue;
    }
    if (connected && k >= prev - p.tolerance && k - prev <= join) {
      Segment& g = seg[nseg - 1];
      g.lo = std::min(g.lo, k);
      g.hi = std::max(g.hi, k);
      top = std::max(top, g.hi);
      g.offset = std::max(g.offset, par);
    } else {
      if (nseg == kMaxSegments) {  // forget the oldest surface piece
        std::copy(seg + 1, seg + kMaxSegments, seg);
        --nseg;
      }
      seg[nseg++] = {k, k, par};
      top = std::max(top, k);
    }
    prev = k;
    connected = true;
  }
}

}  // namespace detail
}  // namespace tricam
