# tricam::eval — scoring occlusion detection against ground truth: Middlebury stereo pairs (the left view as the
# depth camera) and the virtual rig's frame sets (occlusion, ghost colour, coverage), and PCL's ShadowPoints and
# organized-edge detection as mixed-pixel baselines (PCL features, filters and search, private).
find_package(PCL 1.13 REQUIRED COMPONENTS common features filters search)

add_library(tricam_eval src/eval.cpp src/middlebury_set.cpp src/scene_eval.cpp src/mixed_baselines.cpp)
add_library(tricam::eval ALIAS tricam_eval)
set_target_properties(tricam_eval PROPERTIES EXPORT_NAME eval)
target_include_directories(tricam_eval PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tricam_eval PUBLIC tricam_sim tricam_core PRIVATE opencv_imgcodecs opencv_imgproc
                      pcl_common pcl_features pcl_filters pcl_search)
target_include_directories(tricam_eval SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
tricam_install_library(tricam_eval include/tricam/eval)
