// tricam — writing planar x, y, z and packed colours as interleaved 32-byte points (PCL's PointXYZRGBA layout).
#pragma once

#include <cstddef>
#include <cstdint>

namespace tricam {

/** \brief Writes points [0, n) as 8 floats each at dst + 8 i: (x, y, z, 1, rgba, 0, 0, 0), which is the memory
 * layout of pcl::PointXYZRGBA. A point whose z is not positive or whose x, y or z is not finite gets NaN x, y, z.
 * Whole points are stored at once (two per 64-byte store with AVX-512). `dst` must not overlap the inputs. */
void interleaveXyzRgba(const float* x, const float* y, const float* z, const std::uint32_t* rgba, std::size_t n,
                       float* dst);

namespace detail {
/// The plain reference of interleaveXyzRgba, point by point; every instruction-set copy writes the same bytes.
void interleaveXyzRgbaReference(const float* x, const float* y, const float* z, const std::uint32_t* rgba,
                                std::size_t begin, std::size_t end, float* dst);
}  // namespace detail

}  // namespace tricam
