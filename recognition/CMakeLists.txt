# The recognition module (issue 6): segmentation, shape + colour descriptors, the learned-view database,
# the k-NN classifier and the paper's experiment on the virtual rig; tricam-recognition runs it.
find_package(PCL 1.13 REQUIRED COMPONENTS common features filters search kdtree sample_consensus segmentation)

add_library(tricam_recognition src/features.cpp src/database.cpp src/experiment.cpp src/bar_chart.cpp)
add_library(tricam::recognition ALIAS tricam_recognition)
target_include_directories(tricam_recognition PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tricam_recognition PUBLIC tricam_pcl tricam_sim tricam_core pcl_common Eigen3::Eigen
                      PRIVATE pcl_features pcl_filters pcl_search pcl_kdtree pcl_sample_consensus pcl_segmentation
                              opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(tricam_recognition SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})

add_executable(tricam-recognition tools/tricam_recognition.cpp)
target_link_libraries(tricam-recognition PRIVATE tricam_recognition tricam_tools_common)
target_compile_definitions(tricam-recognition PRIVATE TRICAM_DATA_DIR="${TRICAM_DATA_DIR}")
install(TARGETS tricam-recognition RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
