// tricam — the point z-buffer detector: every point's projected ToF-pixel footprint into a min-depth buffer.
#include <tricam/core/occlusion.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "depth_test.h"

namespace tricam {

namespace {

/// The pixels whose centres lie in (c − h, c + h], clipped to [0, size − 1]; h ≤ 0 ⇒ the pixel c falls in.
inline void coveredPixels(float c, float h, int size, int& a, int& b) {
  if (!(h > 0.0f)) {
    a = b = static_cast<int>(std::floor(c + 0.5f));
  } else {
    a = static_cast<int>(std::floor(c - h)) + 1;
    b = static_cast<int>(std::floor(c + h));
  }
  a = std::max(a, 0);
  b = std::min(b, size - 1);
}

}  // namespace

void detectOcclusionZBuffer(const float* u, const float* v, const float* depth, const float* footprint_x,
                            const float* footprint_y, std::uint8_t* status, std::size_t n, int image_width,
                            int image_height, const OcclusionParams& p, float* zbuf, float parallax_scale) {
  const float inf = std::numeric_limits<float>::infinity();
  std::fill(zbuf, zbuf + static_cast<std::size_t>(image_width) * image_height, inf);
  // Pass 1: splat. Points outside the image but in front of the camera still occlude what is inside.
  for (std::size_t i = 0; i < n; ++i) {
    if (status[i] == kNoDepth || !std::isfinite(u[i]) || !std::isfinite(v[i]) || !(depth[i] > 0.0f)) continue;
    const float hx = footprint_x ? footprint_x[i] * p.zbuffer_footprint : 0.0f;
    const float hy = footprint_y ? footprint_y[i] * p.zbuffer_footprint : 0.0f;
    int x0, x1, y0, y1;
    coveredPixels(u[i], hx, image_width, x0, x1);
    coveredPixels(v[i], hy, image_height, y0, y1);
    const float z = depth[i];
    for (int y = y0; y <= y1; ++y) {
      float* row = zbuf + static_cast<std::size_t>(y) * image_width;
      for (int x = x0; x <= x1; ++x) row[x] = std::min(row[x], z);
    }
  }
  // Pass 2: a point is occluded if the buffer at its own pixel holds a clearly nearer surface.
  for (std::size_t i = 0; i < n; ++i) {
    if (status[i] != kVisible) continue;
    const int x = static_cast<int>(std::floor(u[i] + 0.5f)), y = static_cast<int>(std::floor(v[i] + 0.5f));
    if (x < 0 || y < 0 || x >= image_width || y >= image_height) continue;
    if (detail::hiddenBehind(depth[i], zbuf[static_cast<std::size_t>(y) * image_width + x], p, parallax_scale))
      status[i] = kOccluded;
  }
}

}  // namespace tricam
