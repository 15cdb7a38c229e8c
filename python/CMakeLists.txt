# The `tricam` Python package: the compiled extension tricam._core (pybind11) plus tricam/__init__.py.
# In the build tree the package lands in <build>/python/tricam, so PYTHONPATH=<build>/python imports it;
# `cmake --install` puts it under <prefix>/${TRICAM_PYTHON_INSTALL_DIR}.
set(TRICAM_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Install directory of the tricam Python package, relative to the prefix")

pybind11_add_module(tricam_python MODULE NO_EXTRAS
                    src/module.cpp src/rig.cpp src/fuser.cpp src/frame.cpp src/grabber.cpp src/eval.cpp
                    src/options.cpp)
set_target_properties(tricam_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/tricam)
target_compile_definitions(tricam_python PRIVATE TRICAM_VERSION="${PROJECT_VERSION}")
target_link_libraries(tricam_python PRIVATE tricam_grabber tricam_eval tricam_cloud pcl_io opencv_imgcodecs)

# The pure-Python part of the package (src/__init__.py, kept out of python/ so that the scripts there import
# the built package), copied next to the extension on every build.
set(TRICAM_PY_FILES ${CMAKE_CURRENT_SOURCE_DIR}/src/__init__.py)
add_custom_command(TARGET tricam_python POST_BUILD
                   COMMAND ${CMAKE_COMMAND} -E copy_if_different ${TRICAM_PY_FILES} ${CMAKE_BINARY_DIR}/python/tricam/)

install(TARGETS tricam_python LIBRARY DESTINATION ${TRICAM_PYTHON_INSTALL_DIR}/tricam)
install(FILES ${TRICAM_PY_FILES} DESTINATION ${TRICAM_PYTHON_INSTALL_DIR}/tricam)

# The pytest suite (test/python), run by CTest with the build tree's package first on the path. It compares
# with tricam-grab and tricam-occlusion-eval, so those are built first.
if(TRICAM_BUILD_TESTS)
  add_test(NAME python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/test/python)
  set_tests_properties(python.pytest PROPERTIES TIMEOUT 900 ENVIRONMENT
                       "PYTHONPATH=${CMAKE_BINARY_DIR}/python;TRICAM_BIN_DIR=${CMAKE_BINARY_DIR}/bin;TRICAM_SOURCE_DIR=${PROJECT_SOURCE_DIR};TRICAM_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
  add_dependencies(tricam_python tricam-grab tricam-occlusion-eval)
endif()

# `cmake --install` of the package into a scratch prefix, then an import from there (not from the build tree).
if(TRICAM_BUILD_TESTS)
  add_test(NAME python.install
           COMMAND bash -c "rm -rf \"$1\" && \"$2\" --install \"$3\" --prefix \"$1\" > /dev/null && PYTHONPATH=\"$1/$4\" \"$5\" -c 'import sys, tricam; sys.exit(not tricam.__file__.startswith(sys.argv[1]))' \"$1\""
                   install-test ${CMAKE_CURRENT_BINARY_DIR}/install-test ${CMAKE_COMMAND} ${CMAKE_CURRENT_BINARY_DIR}
                   ${TRICAM_PYTHON_INSTALL_DIR} ${Python3_EXECUTABLE}
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
endif()
