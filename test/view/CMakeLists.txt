# tricam-view tests.
#   tricam-test-view         unit tests: categories, colours, options, the 2-D grid and composed image, camera
#                            maths (no VTK, no X)
#   tricam-test-view-render  runs the tool (which starts its own Xvfb; DISPLAY is unset) on clouds written by the
#                            test and checks pixels of the PNG
#   view.bad.*               bad inputs: non-zero exit and a message naming the file / field / option
add_executable(tricam-test-view test_categories.cpp test_image2d.cpp)
target_link_libraries(tricam-test-view PRIVATE tricam_view tricam_cli opencv_core GTest::gtest GTest::gtest_main)
gtest_discover_tests(tricam-test-view TEST_PREFIX "view." DISCOVERY_MODE PRE_TEST)

add_executable(tricam-view-test-clouds make_test_clouds.cpp)
target_link_libraries(tricam-view-test-clouds PRIVATE tricam_cloud pcl_io pcl_common)

add_executable(tricam-test-view-render test_render.cpp)
target_link_libraries(tricam-test-view-render PRIVATE tricam_view tricam_cloud pcl_io pcl_common opencv_imgcodecs
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(tricam-test-view-render PRIVATE TRICAM_VIEW_EXE="$<TARGET_FILE:tricam-view>"
                           TRICAM_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/render-tmp")
add_dependencies(tricam-test-view-render tricam-view)
# RESOURCE_LOCK xserver: the tests that start an X server run one at a time. Xvfb takes the first free display,
# so a server another test starts could take the number ours just freed, and XvfbStartedAndStopped (whose
# server's socket must be gone after the tool exits) would see that server's socket instead.
gtest_discover_tests(tricam-test-view-render TEST_PREFIX "view.render." DISCOVERY_MODE PRE_TEST
                     PROPERTIES TIMEOUT ${TRICAM_TIMEOUT_120} RESOURCE_LOCK xserver ${TRICAM_RENDER_TEST_ENV})

# ---- bad input: each case is two tests, the exit status (WILL_FAIL) and the message
set(VIEW_FIXTURES ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
add_test(NAME view.fixtures COMMAND sh -c "mkdir -p '${VIEW_FIXTURES}' && $<TARGET_FILE:tricam-view-test-clouds> '${VIEW_FIXTURES}'")
set_tests_properties(view.fixtures PROPERTIES FIXTURES_SETUP view_fixtures)

function(view_bad_input name regex)
  add_test(NAME view.bad.${name} COMMAND /usr/bin/env -u DISPLAY ${VIEW_ENV} $<TARGET_FILE:tricam-view> ${ARGN})
  set_tests_properties(view.bad.${name} PROPERTIES WILL_FAIL TRUE FIXTURES_REQUIRED view_fixtures)
  string(REPLACE ";" " " args "${ARGN}")
  add_test(NAME view.bad.${name}.message
           COMMAND /bin/sh -c "/usr/bin/env -u DISPLAY ${VIEW_ENV} $<TARGET_FILE:tricam-view> ${args} 2>&1; exit 0")
  set_tests_properties(view.bad.${name}.message PROPERTIES PASS_REGULAR_EXPRESSION "${regex}"
                       FIXTURES_REQUIRED view_fixtures)
endfunction()

set(F ${VIEW_FIXTURES})
set(O ${CMAKE_CURRENT_BINARY_DIR}/bad-out.png)
view_bad_input(missing_file "/nonexistent/cloud.pcd: cannot open the file" /nonexistent/cloud.pcd --out ${O})
view_bad_input(not_a_pcd "garbage.pcd: cannot read it as a PCD file" ${F}/garbage.pcd --out ${O})
view_bad_input(no_xyz "noxyz.pcd: no field 'x' \\(needs x, y, z; fields: intensity\\)" ${F}/noxyz.pcd --out ${O})
view_bad_input(empty "empty.pcd: the cloud is empty \\(0 points\\)" ${F}/empty.pcd --out ${O})
view_bad_input(all_nan "allnan.pcd: no point has finite x, y, z" ${F}/allnan.pcd --out ${O})
view_bad_input(unknown_field "bands.pcd: no field 'bogus' \\(mode field:bogus needs it" ${F}/bands.pcd --out ${O}
               --mode field:bogus)
view_bad_input(validity_without_fields "xyzrgba.pcd: no field 'visible' \\(mode validity needs it"
               ${F}/xyzrgba.pcd --out ${O} --mode validity)
view_bad_input(grid_unorganized "xyzrgba.pcd: not an organized cloud" ${F}/xyzrgba.pcd --out ${O} --view grid)
view_bad_input(unknown_mode "--mode: unknown mode 'colour'" ${F}/bands.pcd --out ${O} --mode colour)
view_bad_input(unknown_view "--view: unknown view 'top:1'" ${F}/bands.pcd --out ${O} --view top:1)
view_bad_input(left_without_rig "--view left needs --rig" ${F}/bands.pcd --out ${O} --view left)
view_bad_input(no_out "--out IMAGE.png is required" ${F}/bands.pcd)
view_bad_input(titles_count "--titles: 2 titles for 1 files" ${F}/bands.pcd --out ${O} --titles a,b)
view_bad_input(missing_rig "/nonexistent/rig.yaml" ${F}/bands.pcd --out ${O} --view left --rig /nonexistent/rig.yaml)
set(VIEW_ENV PATH=/nonexistent)  # no Xvfb to be found: a clear message, not a VTK abort
view_bad_input(no_xvfb "DISPLAY is not set and Xvfb is not on PATH" ${F}/bands.pcd --out ${O} --view tof)

# A frame set of a recording (made here with the main job), fused and rendered: the 2-D grid needs no X; the
# left camera's view takes the recording's rig.
set(VIEW_REC ${CMAKE_CURRENT_BINARY_DIR}/view_recording)
add_test(NAME view.recording.make
         COMMAND sh -c "rm -rf '${VIEW_REC}' && $<TARGET_FILE:tricam-grab> --frames 2 --no-pcd --record '${VIEW_REC}'")
set_tests_properties(view.recording.make PROPERTIES FIXTURES_SETUP view_recording TIMEOUT ${TRICAM_TIMEOUT_120})
add_test(NAME view.recording.grid
         COMMAND sh -c "rm -f '${CMAKE_CURRENT_BINARY_DIR}/rec_grid.png' && $<TARGET_FILE:tricam-view> '${VIEW_REC}#1' --view grid --mode validity --out '${CMAKE_CURRENT_BINARY_DIR}/rec_grid.png' && test -s '${CMAKE_CURRENT_BINARY_DIR}/rec_grid.png'")
add_test(NAME view.recording.left_view
         COMMAND sh -c "env -u DISPLAY $<TARGET_FILE:tricam-view> '${VIEW_REC}' --view left --mode source --out '${CMAKE_CURRENT_BINARY_DIR}/rec_left.png' && test -s '${CMAKE_CURRENT_BINARY_DIR}/rec_left.png'")
add_test(NAME view.recording.bad_frame
         COMMAND sh -c "$<TARGET_FILE:tricam-view> '${VIEW_REC}#7' --view grid --out '${CMAKE_CURRENT_BINARY_DIR}/rec_bad.png' 2>&1; exit 0")
set_tests_properties(view.recording.grid view.recording.left_view view.recording.bad_frame PROPERTIES FIXTURES_REQUIRED view_recording)
set_tests_properties(view.recording.left_view PROPERTIES RESOURCE_LOCK xserver ${TRICAM_RENDER_TEST_ENV})  # starts Xvfb (see above)
set_tests_properties(view.recording.bad_frame PROPERTIES PASS_REGULAR_EXPRESSION "view_recording#7: the recording has 2 complete frame sets")
