// tricam — PCL-facing wrappers: organized clouds in and out of the plain-buffer kernels.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <tricam/core/fusion.h>
#include <tricam/cloud/point_types.h>

namespace tricam {

/// A strided view of an organized PCL cloud's x, y, z (no copy).
template <typename PointT>
XyzView xyzView(const pcl::PointCloud<PointT>& cloud) {
  XyzView v;
  if (cloud.empty()) return v;
  v.x = &cloud.points[0].x;
  v.y = &cloud.points[0].y;
  v.z = &cloud.points[0].z;
  v.stride = static_cast<std::ptrdiff_t>(sizeof(PointT) / sizeof(float));
  v.width = static_cast<int>(cloud.width);
  v.height = static_cast<int>(cloud.height);
  return v;
}

/** \brief Fills an organized width × height PointXYZRGBA cloud (resized only when its size differs):
 * NaN xyz where depth is invalid (and for the mixed points when fused.mixed_policy is MixedPolicy::kDrop),
 * is_dense = false, alpha 255 = valid colour and 0 = none. */
void toPointCloud(const XyzView& xyz, const FusedFrame& fused, pcl::PointCloud<pcl::PointXYZRGBA>& out);

/// Same, with the validity fields; amplitude/confidence may be null (NaN fields).
void toPointCloud(const XyzView& xyz, const FusedFrame& fused, const float* amplitude, const float* confidence,
                  pcl::PointCloud<PointFused>& out);

/// Depth only.
void toPointCloud(const XyzView& xyz, pcl::PointCloud<pcl::PointXYZ>& out);

}  // namespace tricam
