# The virtual rig: ray casting against brute force, sensor models, ground truth, determinism.
add_executable(tricam-test-sim test_raycast.cpp test_tof_sensor.cpp test_virtual_rig.cpp)
target_link_libraries(tricam-test-sim PRIVATE tricam_eval tricam_sim tricam_core opencv_core opencv_imgcodecs
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(tricam-test-sim PRIVATE TRICAM_DATA_DIR="${TRICAM_DATA_DIR}"
                           TRICAM_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
gtest_discover_tests(tricam-test-sim DISCOVERY_MODE PRE_TEST)
