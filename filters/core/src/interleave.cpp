#include <tricam/core/interleave.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>

#include "isa/dispatch.h"

namespace tricam {

namespace detail {
void interleaveXyzRgbaReference(const float* xs, const float* ys, const float* zs, const std::uint32_t* rgba,
                                std::size_t begin, std::size_t end, float* dst) {
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = begin; i < end; ++i) {
    const float x = xs[i], y = ys[i], z = zs[i];
    // |a| <= FLT_MAX is false for NaN and ±inf.
    const bool ok = (z > 0.0f) & (std::fabs(z) <= FLT_MAX) & (std::fabs(x) <= FLT_MAX) & (std::fabs(y) <= FLT_MAX);
    float* const p = dst + 8 * i;
    p[0] = ok ? x : nan;
    p[1] = ok ? y : nan;
    p[2] = ok ? z : nan;
    p[3] = 1.0f;
    std::memcpy(p + 4, &rgba[i], 4);
    p[5] = p[6] = p[7] = 0.0f;
  }
}
}  // namespace detail

void interleaveXyzRgba(const float* x, const float* y, const float* z, const std::uint32_t* rgba, std::size_t n,
                       float* dst) {
  const isa::Kernels& k = isa::kernels();
  std::size_t done = 0;
  if (k.interleave) done = k.interleave(x, y, z, rgba, n, dst);  // whole vectors; the rest point by point
  detail::interleaveXyzRgbaReference(x, y, z, rgba, done, n, dst);
}

}  // namespace tricam
