cmake_minimum_required(VERSION 3.16)
# C is enabled because Debian's VTK (pulled in by PCL) configures MPI for C.
project(tricam VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(TRICAM_BUILD_TESTS "Build the unit tests" ON)
option(TRICAM_BUILD_BENCHMARKS "Build tricam-bench" ON)
option(TRICAM_BUILD_FUZZERS "Build the libFuzzer targets of test/fuzz (clang; see test/fuzz/README.md)" OFF)
option(TRICAM_BUILD_PYTHON "Build the tricam Python module (needs Python 3 with NumPy, and pybind11)" ON)

include(GNUInstallDirs)

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
find_package(PCL 1.13 REQUIRED COMPONENTS common io filters)

add_compile_options(-Wall -Wextra)

set(TRICAM_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

# Installs a library into the tricam export set, with its public headers (include/tricam/<name>/).
function(tricam_install_library target header_dir)
  install(TARGETS ${target} EXPORT tricamTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${header_dir} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tricam)
endfunction()

# Layers, lowest first; each folder's libraries use only those of the folders before it.
add_subdirectory(filters)      # tricam::core (kernels), tricam::cloud (PCL point type, clouds), tricam::filters
add_subdirectory(grabber)      # tricam::sim (virtual rig), tricam::devices, tricam::grabber (pcl::Grabber)
add_subdirectory(recognition)  # tricam::recognition (the paper's experiment)
add_subdirectory(tools)        # tricam::cli, tricam::eval, tricam::calibrate, tricam::view and the executables
if(TRICAM_BUILD_TESTS)
  enable_testing()
endif()
# The Python module `tricam` (python/), when Python 3 (interpreter, headers, NumPy) and pybind11 are found.
# -DPython3_EXECUTABLE=PATH picks the interpreter. Without it, when the first python3 on PATH lacks NumPy or its
# headers (a pyenv or virtualenv interpreter, say), the system's /usr/bin/python3 is tried, whose pybind11-dev,
# python3-dev and python3-numpy tools/setup.sh installs.
if(TRICAM_BUILD_PYTHON)
  find_package(Python3 COMPONENTS Interpreter Development NumPy)
  if(NOT Python3_FOUND AND NOT DEFINED CACHE{Python3_EXECUTABLE} AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
    find_package(Python3 COMPONENTS Interpreter Development NumPy)
  endif()
  if(Python3_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    message(STATUS "tricam: the Python module builds for ${Python3_EXECUTABLE} (Python ${Python3_VERSION})")
    add_subdirectory(python)
  elseif(NOT Python3_FOUND)
    message(STATUS "tricam: the Python module is skipped: no Python 3 with its headers and NumPy (install "
                   "python3-dev python3-numpy, or pass -DPython3_EXECUTABLE=PATH)")
  else()
    message(STATUS "tricam: the Python module is skipped: pybind11 not found (install pybind11-dev)")
  endif()
endif()
if(TRICAM_BUILD_TESTS)
  add_subdirectory(test)
endif()

# ---- install and export: find_package(tricam) gives every library target (see cmake/tricamConfig.cmake.in).
# Scenes, the reference rig, textures, meshes and the udev rule: what the virtual rig and the tools look up
# (tricam::findDataFile: $TRICAM_DATA_DIR, then share/tricam, then the source tree).
install(DIRECTORY data/scenes data/rigs data/textures data/meshes data/udev DESTINATION ${CMAKE_INSTALL_DATADIR}/tricam)
install(EXPORT tricamTargets NAMESPACE tricam:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tricam)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/tricamConfig.cmake.in ${CMAKE_BINARY_DIR}/tricamConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tricam)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/tricamConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/tricamConfig.cmake ${CMAKE_BINARY_DIR}/tricamConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tricam)
