# Unit tests (GoogleTest). Two executables, to keep PCL's slow headers out of most translation units:
#   tricam-test-core  camera, pose, rig YAML, mapping, occlusion kernels, fusion (no PCL includes)
#   tricam-test-pcl   PCL filters, cloud conversion, the registered point type, PCD I/O
find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(tricam-test-core
  test_camera.cpp
  test_rig.cpp
  test_mapping.cpp
  test_occlusion.cpp
  test_fusion.cpp)
target_link_libraries(tricam-test-core PRIVATE tricam_core tricam_occlusion opencv_core opencv_calib3d
                      GTest::gtest GTest::gtest_main)
gtest_discover_tests(tricam-test-core DISCOVERY_MODE PRE_TEST)

add_executable(tricam-test-pcl
  test_pcl_filters.cpp
  test_pcl_point_type.cpp)
target_link_libraries(tricam-test-pcl PRIVATE tricam_filters tricam_pcl tricam_core pcl_filters pcl_io pcl_common
                      GTest::gtest GTest::gtest_main)
gtest_discover_tests(tricam-test-pcl DISCOVERY_MODE PRE_TEST)
