#include <tricam/cloud.h>

#include <cmath>
#include <limits>

namespace tricam {

namespace {

template <typename PointT>
void prepare(const XyzView& xyz, pcl::PointCloud<PointT>& out) {
  const std::size_t n = xyz.size();
  if (out.size() != n) out.resize(n);
  out.width = static_cast<std::uint32_t>(xyz.width);
  out.height = static_cast<std::uint32_t>(xyz.height);
  out.is_dense = false;
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < n; ++i) {
    const std::ptrdiff_t k = static_cast<std::ptrdiff_t>(i) * xyz.stride;
    PointT& p = out.points[i];
    const float z = xyz.z[k];
    if (z > 0.0f && std::isfinite(z) && std::isfinite(xyz.x[k]) && std::isfinite(xyz.y[k])) {
      p.x = xyz.x[k];
      p.y = xyz.y[k];
      p.z = z;
    } else {
      p.x = p.y = p.z = nan;
    }
  }
}

}  // namespace

void toPointCloud(const XyzView& xyz, const FusedFrame& fused, pcl::PointCloud<pcl::PointXYZRGBA>& out) {
  prepare(xyz, out);
  for (std::size_t i = 0; i < out.size(); ++i) out.points[i].rgba = fused.rgba[i];
}

void toPointCloud(const XyzView& xyz, const FusedFrame& fused, const float* amplitude, const float* confidence,
                  pcl::PointCloud<PointFused>& out) {
  prepare(xyz, out);
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < out.size(); ++i) {
    PointFused& p = out.points[i];
    p.rgba = fused.rgba[i];
    p.visible = fused.visible[i];
    p.occluded = fused.occluded[i];
    p.source = fused.source[i];
    p.amplitude = amplitude ? amplitude[i] : nan;
    p.confidence = confidence ? confidence[i] : nan;
  }
}

void toPointCloud(const XyzView& xyz, pcl::PointCloud<pcl::PointXYZ>& out) { prepare(xyz, out); }

}  // namespace tricam
