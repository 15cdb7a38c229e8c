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
  test_detectors.cpp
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

# Middlebury ground truth through the evaluation library (data in data/middlebury).
add_executable(tricam-test-middlebury test_middlebury.cpp)
target_link_libraries(tricam-test-middlebury PRIVATE tricam_tools_common GTest::gtest GTest::gtest_main)
target_compile_definitions(tricam-test-middlebury PRIVATE TRICAM_DATA_DIR="${TRICAM_DATA_DIR}")
gtest_discover_tests(tricam-test-middlebury DISCOVERY_MODE PRE_TEST)

# The command-line tool: JSON keys, and a clear error naming the file for a missing scene.
add_test(NAME cli.occlusion_eval.json
         COMMAND tricam-occlusion-eval --middlebury ${TRICAM_DATA_DIR}/middlebury/tsukuba --scale 16 --json)
set_tests_properties(cli.occlusion_eval.json PROPERTIES PASS_REGULAR_EXPRESSION
  "\"method\":\"improved\",\"alpha\":0,\"precision\":[0-9.]+,\"recall\":[0-9.]+,\"f1\":0\\.99[0-9]*,\"f1_not_visible\"")
add_test(NAME cli.occlusion_eval.missing_scene
         COMMAND tricam-occlusion-eval --middlebury /nonexistent/scene --scale 4)
set_tests_properties(cli.occlusion_eval.missing_scene PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.occlusion_eval.missing_scene_message
         COMMAND sh -c "$<TARGET_FILE:tricam-occlusion-eval> --middlebury /nonexistent/scene --scale 4 2>&1; exit 0")
set_tests_properties(cli.occlusion_eval.missing_scene_message PROPERTIES PASS_REGULAR_EXPRESSION
  "/nonexistent/scene/disparity_left.png: cannot read the image")
add_test(NAME cli.occlusion_eval.bad_method
         COMMAND sh -c "$<TARGET_FILE:tricam-occlusion-eval> --middlebury x --scale 4 --method foo 2>&1; exit 0")
set_tests_properties(cli.occlusion_eval.bad_method PROPERTIES PASS_REGULAR_EXPRESSION "expected one of none, paper")

# find_package(tricam) from an install prefix, then a downstream build that links the exported targets.
add_test(NAME package.find_package_consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${CMAKE_BINARY_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_CURRENT_BINARY_DIR}/consumer-work)
set_tests_properties(package.find_package_consumer PROPERTIES TIMEOUT 900)

add_subdirectory(sim)
add_subdirectory(view)
add_subdirectory(calibrate)
add_subdirectory(grabber)
add_subdirectory(recognition)

# Every kernel path on this machine: the suites that run the kernels again with the AVX2 and the SSE2 copies
# (TRICAM_SIMD caps the level; on a CPU without AVX-512 or AVX2 they repeat a narrower path).
foreach(suite core pcl middlebury)
  foreach(level sse2 avx2)
    add_test(NAME ${suite}.simd_${level} COMMAND tricam-test-${suite})
    set_tests_properties(${suite}.simd_${level} PROPERTIES ENVIRONMENT TRICAM_SIMD=${level})
  endforeach()
endforeach()
