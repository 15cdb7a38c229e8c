# tricam::filters: the occlusion detectors as pcl::FilterIndices.
add_executable(tricam-test-filters test_filters.cpp)
target_link_libraries(tricam-test-filters PRIVATE tricam_filters tricam_test_support pcl_filters pcl_io pcl_common
                      GTest::gtest GTest::gtest_main)
gtest_discover_tests(tricam-test-filters DISCOVERY_MODE PRE_TEST)
