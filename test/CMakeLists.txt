# Unit tests (GoogleTest), one folder per library. The core's suite has no PCL includes (PCL's headers are slow
# to compile); the PCL-facing libraries have suites of their own.
find_package(GTest REQUIRED)
include(GoogleTest)

# Time limits (seconds) of the slower tests, scaled in sanitizer builds, which run several times slower.
set(tricam_timeout_scale 1)
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=")
  set(tricam_timeout_scale 5)
endif()
foreach(t 120 240 900)
  math(EXPR TRICAM_TIMEOUT_${t} "${t} * ${tricam_timeout_scale}")
endforeach()

# In sanitizer builds the tests that render through VTK run without leak checking (memory errors are still
# caught): Mesa's OpenGL driver, which VTK loads, leaks and is unloaded before LeakSanitizer reports, so its
# frames cannot be named in a suppression.
set(TRICAM_RENDER_TEST_ENV "")
if(tricam_timeout_scale GREATER 1)
  set(TRICAM_RENDER_TEST_ENV ENVIRONMENT_MODIFICATION "ASAN_OPTIONS=string_append::detect_leaks=0")
endif()

# Header-only helpers shared by the suites: camera models and a synthetic scene with exact visibility.
add_library(tricam_test_support INTERFACE)
target_include_directories(tricam_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)

add_subdirectory(core)
add_subdirectory(cloud)
add_subdirectory(filters)
add_subdirectory(eval)
add_subdirectory(sim)
add_subdirectory(grabber)
add_subdirectory(recognition)
add_subdirectory(calibrate)
add_subdirectory(view)
add_subdirectory(cli)
add_subdirectory(fuzz)

# find_package(tricam) from an install prefix, then a downstream build that links the exported targets.
add_test(NAME package.find_package_consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${CMAKE_BINARY_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_CURRENT_BINARY_DIR}/consumer-work)
set_tests_properties(package.find_package_consumer PROPERTIES TIMEOUT ${TRICAM_TIMEOUT_900})

# Every kernel path on this machine: the suites that run the kernels again with the AVX2 and the SSE2 copies
# (TRICAM_SIMD caps the level; on a CPU without AVX-512 or AVX2 they repeat a narrower path).
foreach(suite core cloud filters middlebury)
  foreach(level sse2 avx2)
    add_test(NAME ${suite}.simd_${level} COMMAND tricam-test-${suite})
    set_tests_properties(${suite}.simd_${level} PROPERTIES ENVIRONMENT TRICAM_SIMD=${level})
  endforeach()
endforeach()
