# tricam::cloud: the registered point type, its PCD I/O and the cloud builders.
add_executable(tricam-test-cloud test_point_type.cpp)
target_link_libraries(tricam-test-cloud PRIVATE tricam_cloud pcl_io pcl_common GTest::gtest GTest::gtest_main)
gtest_discover_tests(tricam-test-cloud DISCOVERY_MODE PRE_TEST)
