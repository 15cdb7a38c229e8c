# Calibration: the library on synthetic data with ground truth, and tricam-calibrate on OpenCV's stereo sample.
add_executable(tricam-test-calibration test_calibration.cpp)
target_link_libraries(tricam-test-calibration PRIVATE tricam_calibration tricam_core opencv_calib3d opencv_imgproc
                      GTest::gtest GTest::gtest_main)
gtest_discover_tests(tricam-test-calibration TEST_PREFIX "calib." DISCOVERY_MODE PRE_TEST)

set(stereo ${TRICAM_DATA_DIR}/opencv_stereo)

# Acceptance: OpenCV's stereo sample (13 pairs, 9x6) as a two-camera rig; its own stereo_calib prints 0.634 / 0.445.
add_test(NAME calib.cli.opencv_stereo
         COMMAND ${CMAKE_COMMAND} "-DJSON_CHECKS=pairs.right.rms<=0.64,pairs.right.epipolar_error<=0.45,cameras.left.rms<=0.5,cameras.right.rms<=0.5,cameras.left.fx>=400"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.cmake $<TARGET_FILE:tricam-calibrate>
                 --board 9x6 --square 0.025 --images left=${stereo}/left*.jpg --images right=${stereo}/right*.jpg --json)
add_test(NAME calib.cli.opencv_stereo_joint
         COMMAND ${CMAKE_COMMAND} "-DJSON_CHECKS=pairs.right.rms<=0.64,pairs.right.epipolar_error<=0.45,pairs.right.rms_fixed_intrinsics<=0.64,joint_rms<=0.64"
                 "-DEXPECT_REGEX=rig written to .*calib_opencv_stereo.yaml"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.cmake $<TARGET_FILE:tricam-calibrate>
                 --board 9x6 --square 0.025 --images left=${stereo}/left*.jpg --images right=${stereo}/right*.jpg
                 --joint --json --out ${CMAKE_CURRENT_BINARY_DIR}/calib_opencv_stereo.yaml)
# The same with the right camera as the reference: the pair is then keyed by 'left'.
add_test(NAME calib.cli.opencv_stereo_reference
         COMMAND ${CMAKE_COMMAND} "-DJSON_CHECKS=pairs.left.rms<=0.64,pairs.left.epipolar_error<=0.45"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.cmake $<TARGET_FILE:tricam-calibrate>
                 --board 9x6 --square 0.025 --images left=${stereo}/left*.jpg --images right=${stereo}/right*.jpg
                 --reference right --json)

# Bad input: each error names the files (and the tool fails).
add_test(NAME calib.cli.mismatched_counts
         COMMAND ${CMAKE_COMMAND} -DEXPECT_EXIT=1
                 "-DEXPECT_REGEX=left=[^ ]*/left\\*\\.jpg matches 13 files but --images right=[^ ]*/right0\\*\\.jpg matches 9"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.cmake $<TARGET_FILE:tricam-calibrate>
                 --board 9x6 --square 0.025 --images left=${stereo}/left*.jpg --images right=${stereo}/right0*.jpg)
add_test(NAME calib.cli.too_few_views
         COMMAND ${CMAKE_COMMAND} -DEXPECT_EXIT=1
                 "-DEXPECT_REGEX=camera 'left': only 2 usable view\\(s\\), need 3; the board was found in [^ ]*/left01\\.jpg, [^ ]*/left02\\.jpg"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.cmake $<TARGET_FILE:tricam-calibrate>
                 --board 9x6 --square 0.025 --images left=${stereo}/left0[12].jpg --images right=${stereo}/right0[12].jpg)
add_test(NAME calib.cli.no_board
         COMMAND ${CMAKE_COMMAND} -DEXPECT_EXIT=1
                 "-DEXPECT_REGEX=camera 'a': the 9x6 board was not found in any of its 1 images \\([^ ]*/tsukuba/left\\.png\\)"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.cmake $<TARGET_FILE:tricam-calibrate>
                 --board 9x6 --square 0.025 --images a=${TRICAM_DATA_DIR}/middlebury/tsukuba/left.png
                 --images b=${TRICAM_DATA_DIR}/middlebury/tsukuba/right.png)
add_test(NAME calib.cli.mismatched_sizes
         COMMAND ${CMAKE_COMMAND} -DEXPECT_EXIT=1
                 "-DEXPECT_REGEX=camera 'a': image sizes differ: [^ ]*/teddy/left\\.png is 450x375 but [^ ]*/tsukuba/left\\.png is 384x288"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.cmake $<TARGET_FILE:tricam-calibrate>
                 --board 9x6 --square 0.025 --images a=${TRICAM_DATA_DIR}/middlebury/*/left.png
                 --images b=${TRICAM_DATA_DIR}/middlebury/*/right.png)
add_test(NAME calib.cli.missing_files
         COMMAND ${CMAKE_COMMAND} -DEXPECT_EXIT=1 "-DEXPECT_REGEX=--images left=/nonexistent/\\*\\.png: no file matches"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.cmake $<TARGET_FILE:tricam-calibrate>
                 --board 9x6 --square 0.025 --images left=/nonexistent/*.png --images right=${stereo}/right*.jpg)
add_test(NAME calib.cli.recording_not_supported
         COMMAND ${CMAKE_COMMAND} -DEXPECT_EXIT=2 "-DEXPECT_REGEX=--recording /some/dir: .*not yet supported"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.cmake $<TARGET_FILE:tricam-calibrate>
                 --board 9x6 --square 0.025 --recording /some/dir)
add_test(NAME calib.cli.ambiguous_board
         COMMAND ${CMAKE_COMMAND} -DEXPECT_EXIT=1 "-DEXPECT_REGEX=board 7x5: the corner numbering is ambiguous"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.cmake $<TARGET_FILE:tricam-calibrate>
                 --board 7x5 --square 0.025 --images left=${stereo}/left*.jpg --images right=${stereo}/right*.jpg)
