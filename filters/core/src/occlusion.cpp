#include <tricam/core/occlusion.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <cstdlib>
#include <cstring>

#include "isa/dispatch.h"
#include "occlusion_scan.h"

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

template <bool kQuantize>
void improvedLineQ(const float* key, float sign, const float* depth, std::uint8_t* status, std::ptrdiff_t start,
                   std::ptrdiff_t stride, int n, const OcclusionParams& p, float footprint) {
  if (stride == 1 || stride == -1) {
    if (const isa::ImprovedLineFn copy = isa::kernels().improved_line[kQuantize][stride < 0])
      return copy(key, sign, depth, status, start, n, p, footprint);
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
  if (plan.along_rows && p.method == OcclusionMethod::kImproved) {
    if (const isa::ImprovedRowsFn copy = isa::kernels().improved_rows[p.quantize][plan.reverse])
      return copy(u, sign, depth, status, width, height, p, footprint);
  }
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

