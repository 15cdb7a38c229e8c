# Fuzz targets, one per reader of files users write or copy: each defines LLVMFuzzerTestOneInput
# (fuzz_<name>.cpp) and has a seed corpus (corpus/<name>/, from the project's own files; make_seeds.cpp writes
# the archives) and a regression corpus (regressions/<name>/, every input a fuzzer ever found failing).
#
# - Always (with the tests): tricam-fuzz-replay-<name> links the target with replay_main.cpp, and the CTest
#   fuzz.replay.<name> runs it over both corpora.
# - With -DTRICAM_BUILD_FUZZERS=ON (clang only): tricam-fuzz-<name> links the target with libFuzzer. Build the
#   whole tree with -fsanitize=fuzzer-no-link,address,undefined in CMAKE_C_FLAGS/CMAKE_CXX_FLAGS so that the
#   libraries are instrumented too (tools/setup.sh does, in its sanitizer stage). test/fuzz/README.md says how
#   to run them.
set(tricam_fuzz_targets
    rig:tricam_core
    hardware:tricam_devices
    scene:tricam_sim
    mesh:tricam_sim
    recording:tricam_devices
    view_cloud:tricam_view
    calibration:tricam_calibrate)

foreach(entry ${tricam_fuzz_targets})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 lib)
  add_library(tricam_fuzz_${name} OBJECT fuzz_${name}.cpp)
  target_link_libraries(tricam_fuzz_${name} PUBLIC ${lib} opencv_core opencv_imgcodecs)
  target_compile_definitions(tricam_fuzz_${name} PRIVATE TRICAM_FUZZ_DATA_DIR="${TRICAM_DATA_DIR}")
  add_executable(tricam-fuzz-replay-${name} replay_main.cpp)
  target_link_libraries(tricam-fuzz-replay-${name} PRIVATE tricam_fuzz_${name})
  set(corpora ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    list(APPEND corpora ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()
  add_test(NAME fuzz.replay.${name} COMMAND tricam-fuzz-replay-${name} --max-seconds 5 ${corpora})
  set_tests_properties(fuzz.replay.${name} PROPERTIES ENVIRONMENT "TRICAM_DATA_DIR=${TRICAM_DATA_DIR}")
  if(TRICAM_BUILD_FUZZERS)
    add_executable(tricam-fuzz-${name} $<TARGET_OBJECTS:tricam_fuzz_${name}>)
    target_link_libraries(tricam-fuzz-${name} PRIVATE ${lib} opencv_core opencv_imgcodecs)
    target_link_options(tricam-fuzz-${name} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()

# The seed archives (recordings of a tiny rig, view inputs); run by hand: tricam-fuzz-make-seeds OUT_DIR.
add_executable(tricam-fuzz-make-seeds make_seeds.cpp)
target_link_libraries(tricam-fuzz-make-seeds PRIVATE tricam_devices tricam_cloud pcl_io)
