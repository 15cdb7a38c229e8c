# tricam::core: camera, pose, rig YAML, mapping, the occlusion kernels, fusion (no PCL includes).
add_executable(tricam-test-core test_camera.cpp test_rig.cpp test_mapping.cpp test_occlusion.cpp test_detectors.cpp test_mixed_pixels.cpp
                               test_fusion.cpp)
target_link_libraries(tricam-test-core PRIVATE tricam_core tricam_test_support opencv_core opencv_calib3d
                      GTest::gtest GTest::gtest_main)
gtest_discover_tests(tricam-test-core DISCOVERY_MODE PRE_TEST)
