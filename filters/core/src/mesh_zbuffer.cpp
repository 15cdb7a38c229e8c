// tricam — the mesh z-buffer detector: the ToF grid drawn as a triangle mesh into the colour image.
//
// Every 2 × 2 block of valid ToF points becomes two triangles (top-left, top-right, bottom-left and top-right,
// bottom-right, bottom-left), projected into the colour image. Inverse depth is affine in image coordinates
// over a planar triangle, so it is interpolated linearly and the buffer keeps its maximum (the nearest
// surface) at every pixel centre the triangle covers. A triangle with an edge whose corners' parallax differs
// by more than the discontinuity threshold would bridge a depth edge and is not drawn.
#include <tricam/core/occlusion.h>

#include <algorithm>
#include <cmath>

#include "depth_test.h"

namespace tricam {

namespace {

struct Vertex {
  float u, v, w;  // colour-image position, inverse depth
};

/// Draws one triangle into `buf` (max of inverse depth); pixel centres on an edge count as inside.
void rasterise(const Vertex& a, const Vertex& b, const Vertex& c, float* buf, int image_width, int image_height) {
  const float area = (b.u - a.u) * (c.v - a.v) - (c.u - a.u) * (b.v - a.v);
  if (!(std::fabs(area) > 1e-12f)) return;
  const float inv = 1.0f / area;
  const int x0 = std::max(0, static_cast<int>(std::ceil(std::min({a.u, b.u, c.u}) - 1e-4f)));
  const int x1 = std::min(image_width - 1, static_cast<int>(std::floor(std::max({a.u, b.u, c.u}) + 1e-4f)));
  const int y0 = std::max(0, static_cast<int>(std::ceil(std::min({a.v, b.v, c.v}) - 1e-4f)));
  const int y1 = std::min(image_height - 1, static_cast<int>(std::floor(std::max({a.v, b.v, c.v}) + 1e-4f)));
  // Barycentric weights of b and c; the tolerance keeps pixel centres that lie on an edge up to float
  // rounding of the projection (rows of a rectified grid project exactly onto pixel rows).
  constexpr float eps = 1e-4f;
  for (int y = y0; y <= y1; ++y) {
    float* row = buf + static_cast<std::size_t>(y) * image_width;
    const float dy = static_cast<float>(y) - a.v;
    for (int x = x0; x <= x1; ++x) {
      const float dx = static_cast<float>(x) - a.u;
      const float lb = (dx * (c.v - a.v) - (c.u - a.u) * dy) * inv;
      const float lc = ((b.u - a.u) * dy - dx * (b.v - a.v)) * inv;
      const float la = 1.0f - lb - lc;
      if (la < -eps || lb < -eps || lc < -eps) continue;
      row[x] = std::max(row[x], la * a.w + lb * b.w + lc * c.w);
    }
  }
}

}  // namespace

void detectOcclusionMesh(const float* u, const float* v, const float* depth, std::uint8_t* status, int width,
                         int height, int image_width, int image_height, const OcclusionParams& p, float* buf,
                         float parallax_scale) {
  std::fill(buf, buf + static_cast<std::size_t>(image_width) * image_height, 0.0f);
  const float scale = parallax_scale > 0.0f ? parallax_scale : 1.0f;
  const float max_step = p.mesh_discontinuity_px / scale;  // in inverse depth
  auto vertex = [&](std::size_t i, Vertex& out) {
    if (status[i] == kNoDepth || !std::isfinite(u[i]) || !std::isfinite(v[i]) || !(depth[i] > 0.0f)) return false;
    out = {u[i], v[i], 1.0f / depth[i]};
    return true;
  };
  auto joined = [&](const Vertex& a, const Vertex& b) { return std::fabs(a.w - b.w) <= max_step; };
  for (int r = 0; r + 1 < height; ++r)
    for (int c = 0; c + 1 < width; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * width + c;
      Vertex tl, tr, bl, br;
      const bool has_tl = vertex(i, tl), has_tr = vertex(i + 1, tr), has_bl = vertex(i + width, bl),
                 has_br = vertex(i + width + 1, br);
      const bool diag = has_tr && has_bl && joined(tr, bl);
      if (has_tl && diag && joined(tl, tr) && joined(tl, bl)) rasterise(tl, tr, bl, buf, image_width, image_height);
      if (has_br && diag && joined(br, tr) && joined(br, bl)) rasterise(tr, br, bl, buf, image_width, image_height);
    }
  const std::size_t n = static_cast<std::size_t>(width) * height;
  for (std::size_t i = 0; i < n; ++i) {
    if (status[i] != kVisible) continue;
    const int x = static_cast<int>(std::floor(u[i] + 0.5f)), y = static_cast<int>(std::floor(v[i] + 0.5f));
    if (x < 0 || y < 0 || x >= image_width || y >= image_height) continue;
    const float w = buf[static_cast<std::size_t>(y) * image_width + x];
    if (w > 0.0f && detail::hiddenBehind(depth[i], 1.0f / w, p, parallax_scale)) status[i] = kOccluded;
  }
}

}  // namespace tricam
