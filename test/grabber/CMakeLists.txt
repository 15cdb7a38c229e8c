# The grabber: synchronisation, recording and playback, the pcl::Grabber, hardware devices' error paths.
add_executable(tricam-test-grabber test_synchronizer.cpp test_recording.cpp test_damage.cpp test_grabber.cpp
               test_device_faults.cpp test_hardware.cpp)
target_link_libraries(tricam-test-grabber PRIVATE tricam_grabber tricam_devices tricam_sim tricam_core opencv_core opencv_imgcodecs
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(tricam-test-grabber PRIVATE TRICAM_DATA_DIR="${TRICAM_DATA_DIR}"
                           TRICAM_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
# The recording crash test runs tricam-grab and kills it.
add_dependencies(tricam-test-grabber tricam-grab)
target_compile_definitions(tricam-test-grabber PRIVATE TRICAM_GRAB="$<TARGET_FILE:tricam-grab>")
gtest_discover_tests(tricam-test-grabber DISCOVERY_MODE PRE_TEST)

# A stand-in libMesaSR (our own code, no MESA material) for the SR4000 binding and capture path, and a copy
# that lacks SR_CoordTrfFlt; the tests load them through the device's TRICAM_MESASR_LIBRARY hook.
add_library(fake_mesasr SHARED fake_mesasr.c)
add_library(fake_mesasr_incomplete SHARED fake_mesasr.c)
target_compile_definitions(fake_mesasr_incomplete PRIVATE FAKE_MESASR_OMIT_COORDTRF)
add_dependencies(tricam-test-grabber fake_mesasr fake_mesasr_incomplete)
target_compile_definitions(tricam-test-grabber PRIVATE TRICAM_FAKE_MESASR="$<TARGET_FILE:fake_mesasr>"
                           TRICAM_FAKE_MESASR_INCOMPLETE="$<TARGET_FILE:fake_mesasr_incomplete>")
target_include_directories(tricam-test-grabber PRIVATE ${PROJECT_SOURCE_DIR}/grabber/devices/src)  # mesa_library.h
target_link_libraries(tricam-test-grabber PRIVATE opencv_videoio ${CMAKE_DL_LIBS})

# The main job and its PCDs in PCL's own tools (pcl-tools): one fused frame of the demo scene, converted to PNG
# by pcl_pcd2png and filtered on a validity field by pcl_passthrough_filter.
set(_grab_out ${CMAKE_CURRENT_BINARY_DIR}/grab_pcd)
add_test(NAME cli.grab.json
         COMMAND sh -c "rm -rf '${_grab_out}' && $<TARGET_FILE:tricam-grab> --frames 2 --out '${_grab_out}' --json")
set_tests_properties(cli.grab.json PROPERTIES FIXTURES_SETUP grab_pcd PASS_REGULAR_EXPRESSION
  "\"frames\":2,\"fps\":[0-9.e+-]+,.*\"no_color_fraction\":[0-9.e+-]+,\"compensated_fraction\":0\\.0[1-9]")
find_program(PCL_PCD2PNG pcl_pcd2png)
find_program(PCL_PASSTHROUGH pcl_passthrough_filter)
if(PCL_PCD2PNG AND PCL_PASSTHROUGH)
  add_test(NAME pcltools.pcd2png_rgba COMMAND ${PCL_PCD2PNG} ${_grab_out}/000000_rgba.pcd ${_grab_out}/rgba.png)
  add_test(NAME pcltools.pcd2png_fused COMMAND ${PCL_PCD2PNG} ${_grab_out}/000000_fused.pcd ${_grab_out}/fused.png)
  # Keep only points coloured by the right camera (source = 2): some, not all.
  add_test(NAME pcltools.passthrough_on_source
           COMMAND sh -c "${PCL_PASSTHROUGH} '${_grab_out}/000000_fused.pcd' '${_grab_out}/right_only.pcd' -field source -min 1.5 -max 2.5 -keep 0 && head -c 400 '${_grab_out}/right_only.pcd' | grep -a '^POINTS'")
  set_tests_properties(pcltools.pcd2png_rgba pcltools.pcd2png_fused pcltools.passthrough_on_source
                       PROPERTIES FIXTURES_REQUIRED grab_pcd)
  # pcl_viewer is interactive: under Xvfb it loads the file and lists its fields, then is stopped after 10 s.
  find_program(PCL_VIEWER pcl_viewer)
  find_program(XVFB_RUN xvfb-run)
  if(PCL_VIEWER AND XVFB_RUN)
    add_test(NAME pcltools.viewer_loads_validity_cloud
             COMMAND sh -c "timeout 10 stdbuf -o0 -e0 ${XVFB_RUN} -a ${PCL_VIEWER} '${_grab_out}/000000_fused.pcd'; exit 0")
    set_tests_properties(pcltools.viewer_loads_validity_cloud PROPERTIES FIXTURES_REQUIRED grab_pcd RESOURCE_LOCK xserver
                         ${TRICAM_RENDER_TEST_ENV}
      PASS_REGULAR_EXPRESSION "25344 points.*Available dimensions: x y z rgba visible occluded source amplitude confidence mixed")
  endif()
  set_tests_properties(pcltools.pcd2png_rgba pcltools.pcd2png_fused PROPERTIES PASS_REGULAR_EXPRESSION "25344 points")
  set_tests_properties(pcltools.passthrough_on_source PROPERTIES PASS_REGULAR_EXPRESSION "POINTS [1-9][0-9]*")
else()
  message(WARNING "pcl-tools not found: the PCL tool tests are skipped (tools/setup.sh installs pcl-tools)")
endif()
add_test(NAME cli.grab.bad_device COMMAND sh -c "$<TARGET_FILE:tricam-grab> --device tape:0 2>&1; exit 0")
set_tests_properties(cli.grab.bad_device PROPERTIES PASS_REGULAR_EXPRESSION "unknown device")

# A bad rig file: one line naming the file and the field, no C++ signature or source path.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/bad_rig.yaml "tof:\n  width: 176\n")
add_test(NAME cli.grab.bad_rig_message
         COMMAND sh -c "$<TARGET_FILE:tricam-grab> --device '${CMAKE_CURRENT_BINARY_DIR}/bad_rig.yaml' --frames 1 2>&1; echo rc=$?")
set_tests_properties(cli.grab.bad_rig_message PROPERTIES
  PASS_REGULAR_EXPRESSION "bad_rig.yaml: tof.height: missing.*rc=1"
  FAIL_REGULAR_EXPRESSION "[.]cpp|[.]hpp|::TricamGrabber|@ [0-9]|const std::")
# tricam-render creates its output directory, as tricam-grab does.
set(_render_out ${CMAKE_CURRENT_BINARY_DIR}/render_out)
add_test(NAME cli.render.creates_output_directory
         COMMAND sh -c "rm -rf '${_render_out}' && $<TARGET_FILE:tricam-render> --scene ${TRICAM_DATA_DIR}/scenes/paper_fig7.yaml --out '${_render_out}/a/b' --frames 1 --threads 1 && ls '${_render_out}/a/b'")
set_tests_properties(cli.render.creates_output_directory PROPERTIES PASS_REGULAR_EXPRESSION "000000_distance.png")
