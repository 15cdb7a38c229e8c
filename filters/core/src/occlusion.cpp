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
    case OcclusionMethod::kVisibility: detectVisibilityLine(key, sign, status, start, stride, n, p, footprint); break;
    default: break;  // none; the z-buffers are not scan-line methods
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

}  // namespace tricam

