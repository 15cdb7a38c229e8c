# The tools' user-facing errors and output directories, one table of cases per tool (run_cases.cmake describes
# the table and the checks):
#   cli.errors.TOOL        bad usage exits 2 with one line and the usage text, bad input exits 1 with one
#                          line; each names the file or option and carries nothing for programmers
#   cli.output_dirs.TOOL   the directories an output goes into are created
# The tools fail before any rendering in the error cases (tricam-view's grid view needs no X server).
# tricam-test-cli: errorMessage on PCL's and OpenCV's exceptions, integer options' range.
add_executable(tricam-test-cli test_cli.cpp)
target_link_libraries(tricam-test-cli PRIVATE tricam_cli pcl_common opencv_core opencv_imgcodecs GTest::gtest
                      GTest::gtest_main)
gtest_discover_tests(tricam-test-cli TEST_PREFIX "cli." DISCOVERY_MODE PRE_TEST)

set(_tools grab render view calibrate occlusion_eval recognition)
foreach(tool IN LISTS _tools)
  string(REPLACE "_" "-" exe "tricam-${tool}")
  foreach(select errors outputs)
    set(name cli.errors.${tool})
    if(select STREQUAL "outputs")
      set(name cli.output_dirs.${tool})
    endif()
    add_test(NAME ${name}
             COMMAND ${CMAKE_COMMAND} -DTOOL=${exe} -DEXE=$<TARGET_FILE:${exe}> -DSELECT=${select}
                     -DCASES=${CMAKE_CURRENT_SOURCE_DIR}/${tool}.cases -DDATA=${TRICAM_DATA_DIR}
                     -DWORK=${CMAKE_CURRENT_BINARY_DIR}/${select}-${tool} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cases.cmake)
    set_tests_properties(${name} PROPERTIES TIMEOUT ${TRICAM_TIMEOUT_120} ENVIRONMENT "TRICAM_DATA_DIR=${TRICAM_DATA_DIR}")
    if(tool STREQUAL "view")
      set_tests_properties(${name} PROPERTIES RESOURCE_LOCK xserver ${TRICAM_RENDER_TEST_ENV})
    endif()
  endforeach()
endforeach()
