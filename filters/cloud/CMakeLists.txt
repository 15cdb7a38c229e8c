# tricam::cloud — PCL-facing: the registered point type tricam::PointFused and the organized cloud builders
# that wrap the core's fused frames.
add_library(tricam_cloud src/cloud.cpp)
add_library(tricam::cloud ALIAS tricam_cloud)
set_target_properties(tricam_cloud PROPERTIES EXPORT_NAME cloud)
target_include_directories(tricam_cloud PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tricam_cloud PUBLIC tricam_core pcl_common)
tricam_install_library(tricam_cloud include/tricam/cloud)
