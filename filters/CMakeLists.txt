# The geometry-and-masking layer: the plain-buffer kernels (core/), the PCL point type and cloud builders
# (cloud/), and, in this folder, the PCL filters built on both.
add_subdirectory(core)
add_subdirectory(cloud)

# tricam::filters — the occlusion detectors as pcl::FilterIndices, explicitly instantiated for
# pcl::PointXYZ, pcl::PointXYZRGBA and tricam::PointFused.
add_library(tricam_filters src/camera_occlusion.cpp)
add_library(tricam::filters ALIAS tricam_filters)
set_target_properties(tricam_filters PROPERTIES EXPORT_NAME filters)
target_include_directories(tricam_filters PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tricam_filters PUBLIC tricam_cloud tricam_core pcl_filters)
tricam_install_library(tricam_filters include/tricam/filters)
