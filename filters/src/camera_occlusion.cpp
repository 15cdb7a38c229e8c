#define PCL_NO_PRECOMPILE
#include <pcl/point_types.h>

#include <tricam/filters/impl/camera_occlusion.hpp>
#include <tricam/point_types.h>

TRICAM_INSTANTIATE_CameraOcclusionFilters(pcl::PointXYZ)
TRICAM_INSTANTIATE_CameraOcclusionFilters(pcl::PointXYZRGBA)
TRICAM_INSTANTIATE_CameraOcclusionFilters(tricam::PointFused)
