# tricam-view tests (issue 7).
#   tricam-test-view         unit tests: categories, colours, options, the 2-D grid and composed image, camera
#                            maths (no VTK, no X)
#   tricam-test-view-render  runs the tool (which starts its own Xvfb; DISPLAY is unset) on clouds written by the
#                            test and checks pixels of the PNG
#   view.bad.*               bad inputs: non-zero exit and a message naming the file / field / option
add_executable(tricam-test-view test_categories.cpp test_image2d.cpp)
target_link_libraries(tricam-test-view PRIVATE tricam_view opencv_core GTest::gtest GTest::gtest_main)
gtest_discover_tests(tricam-test-view TEST_PREFIX "view." DISCOVERY_MODE PRE_TEST)

add_executable(tricam-view-test-clouds make_test_clouds.cpp)
target_link_libraries(tricam-view-test-clouds PRIVATE tricam_pcl pcl_io pcl_common)

add_executable(tricam-test-view-render test_render.cpp)
target_link_libraries(tricam-test-view-render PRIVATE tricam_view tricam_pcl pcl_io pcl_common opencv_imgcodecs
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(tricam-test-view-render PRIVATE TRICAM_VIEW_EXE="$<TARGET_FILE:tricam-view>"
                           TRICAM_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/render-tmp")
add_dependencies(tricam-test-view-render tricam-view)
gtest_discover_tests(tricam-test-view-render TEST_PREFIX "view.render." DISCOVERY_MODE PRE_TEST
                     PROPERTIES TIMEOUT 120)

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
