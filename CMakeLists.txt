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
# Pass -DPython3_EXECUTABLE=/usr/bin/python3 to pick the interpreter whose pybind11 and NumPy to use.
if(TRICAM_BUILD_PYTHON)
  find_package(Python3 COMPONENTS Interpreter Development NumPy)
  if(Python3_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "tricam: the Python module is skipped (Python3 with Development and NumPy: ${Python3_FOUND}, "
                   "pybind11: ${pybind11_FOUND}); install pybind11-dev python3-dev python3-numpy")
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
