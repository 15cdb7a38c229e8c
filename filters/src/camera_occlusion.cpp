#define PCL_NO_PRECOMPILE
#include <pcl/pcl_base.h>
#include <pcl/point_types.h>

#include <tricam/filters/impl/camera_occlusion.hpp>
#include <tricam/filters/impl/mixed_pixel_filter.hpp>
#include <tricam/cloud/point_types.h>

TRICAM_INSTANTIATE_CameraOcclusionFilters(pcl::PointXYZ)
TRICAM_INSTANTIATE_CameraOcclusionFilters(pcl::PointXYZRGBA)
TRICAM_INSTANTIATE_CameraOcclusionFilters(tricam::PointFused)
TRICAM_INSTANTIATE_MixedPixelFilter(pcl::PointXYZ)
TRICAM_INSTANTIATE_MixedPixelFilter(pcl::PointXYZRGBA)
TRICAM_INSTANTIATE_MixedPixelFilter(tricam::PointFused)

// libpcl_common precompiles pcl::PCLBase only for PCL's own point types. A consumer that uses the filters on
// PointFused without PCL_NO_PRECOMPILE needs the base class's out-of-line members (constructor,
// deinitCompute, ...) from here; the implicit instantiations above are inlined and not emitted.
template class pcl::PCLBase<tricam::PointFused>;
