# Middlebury ground truth through the evaluation library (data in data/middlebury).
add_executable(tricam-test-middlebury test_middlebury.cpp)
target_link_libraries(tricam-test-middlebury PRIVATE tricam_eval GTest::gtest GTest::gtest_main)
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

# The mixed-pixel baselines (PCL ShadowPoints, organized edges) and the keep/uncolour rows over all points.
add_test(NAME cli.occlusion_eval.mixed_baselines_json
         COMMAND tricam-occlusion-eval --scene ${TRICAM_DATA_DIR}/scenes/paper_fig7.yaml --frames 1 --include-mixed
                 --mixed-baselines --json)
set_tests_properties(cli.occlusion_eval.mixed_baselines_json PROPERTIES PASS_REGULAR_EXPRESSION
  "\"mixed_policies\":{\"uncolour\":{\"ghost_fraction\":[-0-9.e+]+,\"coverage_fraction\":[-0-9.e+]+,.*\"keep\":{\"ghost_fraction\":[-0-9.e+]+,.*\"mixed_baselines\":{\"shadowpoints\":{\"precision\":[-0-9.e+]+,\"recall\":[-0-9.e+]+,\"f1\":[-0-9.e+]+,\"settings\":{\"normal_method\":\"[a-z_0-9]+\",\"smoothing\":[-0-9.e+]+,\"max_depth_change\":[-0-9.e+]+,\"threshold\":[-0-9.e+]+},\"sweep\":\\[.*\"organized_edge\":{\"precision\":[-0-9.e+]+,\"recall\":[-0-9.e+]+,\"f1\":[-0-9.e+]+,\"settings\":{\"threshold\":[-0-9.e+]+,\"neighbours\":[0-9]+,\"nan_boundary\":(true|false)},\"sweep\":\\[")
