# tricam::recognition — segmentation, shape (VFH, CVFH, OUR-CVFH, ESF) and colour-histogram descriptors, the
# learned-view database, the k-NN classifier, and the paper's recognition experiment on the virtual rig.
find_package(PCL 1.13 REQUIRED COMPONENTS common features filters search kdtree sample_consensus segmentation)

add_library(tricam_recognition src/features.cpp src/database.cpp src/experiment.cpp src/bar_chart.cpp)
add_library(tricam::recognition ALIAS tricam_recognition)
set_target_properties(tricam_recognition PROPERTIES EXPORT_NAME recognition)
target_include_directories(tricam_recognition PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                     $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tricam_recognition PUBLIC tricam_cloud tricam_sim tricam_core pcl_common Eigen3::Eigen
                      PRIVATE pcl_features pcl_filters pcl_search pcl_kdtree pcl_sample_consensus pcl_segmentation
                              opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(tricam_recognition SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
tricam_install_library(tricam_recognition include/tricam/recognition)
