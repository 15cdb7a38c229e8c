// tricam — TofImage (see tof_image.h).
#include <tricam/core/tof_image.h>

#include <limits>

namespace tricam {

void TofImage::resize(int w, int h) {
  width = w;
  height = h;
  const std::size_t n = size();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  x.assign(n, nan);
  y.assign(n, nan);
  z.assign(n, nan);
  distance.assign(n, 0);
  amplitude.assign(n, 0);
  confidence.assign(n, 0);
}

float TofImage::distanceMetres(std::size_t i) const {
  const std::uint16_t raw = distance[i];
  if (raw == 0 || raw >= 0xFFF8) return 0.f;  // invalid, or saturated
  return static_cast<float>(raw * range_m / 65535.0);
}

}  // namespace tricam
