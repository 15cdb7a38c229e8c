# Calibration: the library on synthetic data with ground truth, and tricam-calibrate on OpenCV's stereo sample.
add_executable(tricam-test-calibration test_calibration.cpp)
target_link_libraries(tricam-test-calibration PRIVATE tricam_calibrate tricam_core opencv_calib3d opencv_imgproc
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
add_test(NAME calib.cli.recording_missing
         COMMAND ${CMAKE_COMMAND} -DEXPECT_EXIT=1 "-DEXPECT_REGEX=/nonexistent/recording: not a recording \\(no index\\.csv\\)"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.cmake $<TARGET_FILE:tricam-calibrate>
                 --board 8x6 --square 0.06 --recording /nonexistent/recording)
add_test(NAME calib.cli.recording_and_images
         COMMAND ${CMAKE_COMMAND} -DEXPECT_EXIT=2 "-DEXPECT_REGEX=either --recording DIR or --images"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.cmake $<TARGET_FILE:tricam-calibrate>
                 --board 9x6 --square 0.025 --recording /some/dir --images left=${stereo}/left*.jpg)
add_test(NAME calib.cli.ambiguous_board
         COMMAND ${CMAKE_COMMAND} -DEXPECT_EXIT=2 "-DEXPECT_REGEX=--board 6x6: the corner numbering is ambiguous"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.cmake $<TARGET_FILE:tricam-calibrate>
                 --board 6x6 --square 0.025 --images left=${stereo}/left*.jpg --images right=${stereo}/right*.jpg)

# Virtual-rig acceptance: tricam-grab renders the calibration scene (24 poses of an 8x6-inner-corner board,
# half-turn symmetric) into a recording in the build tree; tricam-calibrate calibrates from it; the result
# must be within 0.5 % (focal lengths), 1 px (principal points), 2 mm and 0.2 deg (CCD poses) of the truth.
add_executable(tricam-calib-rig-compare rig_compare.cpp)
target_link_libraries(tricam-calib-rig-compare PRIVATE tricam_core)
set(virtual_rec ${CMAKE_CURRENT_BINARY_DIR}/virtual_rig_recording)
add_test(NAME calib.virtual.record
         COMMAND ${CMAKE_COMMAND} -DMODE=record -DGRAB=$<TARGET_FILE:tricam-grab>
                 -DSCENE=${TRICAM_DATA_DIR}/scenes/checkerboard.yaml -DFRAMES=24 -DDIR=${virtual_rec}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/virtual_rig.cmake)
set_tests_properties(calib.virtual.record PROPERTIES FIXTURES_SETUP calib_virtual_recording TIMEOUT ${TRICAM_TIMEOUT_120})
# The acceptance: the sector-based corner detector on the CCDs too and the joint refinement (with the default
# classic detector on 1024x768 the CCD corners are off by 0.24 px RMS and the principal points miss by 1-2.5 px).
add_test(NAME calib.virtual.acceptance
         COMMAND ${CMAKE_COMMAND} -DMODE=calibrate -DCALIBRATE=$<TARGET_FILE:tricam-calibrate>
                 -DCOMPARE=$<TARGET_FILE:tricam-calib-rig-compare> -DDIR=${virtual_rec}
                 -DTRUTH=${TRICAM_DATA_DIR}/rigs/tricam.yaml -DOUT=${CMAKE_CURRENT_BINARY_DIR}/virtual_rig_calibrated.yaml
                 "-DARGS=--board;8x6;--square;0.06;--detector;left=sb;--detector;right=sb;--joint"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/virtual_rig.cmake)
set_tests_properties(calib.virtual.acceptance PROPERTIES FIXTURES_REQUIRED calib_virtual_recording TIMEOUT ${TRICAM_TIMEOUT_240})
# The checker must be able to fail: a rig 0.6 % off in the ToF's fx and 2.5 mm off in the left camera's t.
add_test(NAME calib.virtual.compare_detects_errors
         COMMAND ${CMAKE_COMMAND} -DEXPECT_EXIT=1
                 "-DEXPECT_REGEX=tof fx error +0\\.59[0-9]+ % +\\(limit 0\\.5\\)  FAIL.*left translation error +2\\.5000 mm +\\(limit 2\\)  FAIL.*OUT OF TOLERANCE"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.cmake $<TARGET_FILE:tricam-calib-rig-compare>
                 ${TRICAM_DATA_DIR}/rigs/tricam.yaml ${CMAKE_CURRENT_SOURCE_DIR}/perturbed_rig.yaml)
