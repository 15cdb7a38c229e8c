# Camera and rig model, mapping, visibility and fusion on plain buffers.
add_library(tricam_core src/camera.cpp src/file_storage.cpp src/rig.cpp src/mapping.cpp src/visibility.cpp
                        src/fusion.cpp src/tof_image.cpp)
add_library(tricam::core ALIAS tricam_core)
set_target_properties(tricam_core PROPERTIES EXPORT_NAME core)
target_include_directories(tricam_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tricam_core PUBLIC tricam_occlusion PRIVATE opencv_core)
# The kernels have AVX2 / AVX-512 copies (function target attributes, runtime dispatch) that must give the
# same bits as the baseline code: no contraction of a*b+c into FMA, which GCC does by default in C++ (even
# with -std=c++17) as soon as a target has FMA, and AVX-512F implies it.
set_source_files_properties(src/mapping.cpp src/fusion.cpp src/visibility.cpp
                            PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

# PCL-facing: the registered point type and organized cloud builders.
add_library(tricam_pcl src/cloud.cpp)
add_library(tricam::pcl ALIAS tricam_pcl)
set_target_properties(tricam_pcl PROPERTIES EXPORT_NAME pcl)
target_link_libraries(tricam_pcl PUBLIC tricam_core pcl_common)

install(TARGETS tricam_core tricam_pcl EXPORT tricamTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})

# The virtual rig: ray casting (BVH), scene files, the SR4000 and CCD models and exact ground truth.
add_library(tricam_sim src/sim/raycast.cpp src/sim/mesh_io.cpp src/sim/scene.cpp src/sim/tof_sensor.cpp
                       src/sim/color_sensor.cpp src/sim/virtual_rig.cpp)
add_library(tricam::sim ALIAS tricam_sim)
# No errno from libm calls: lets GCC inline sqrt and friends in the renderer's inner loops (no change in results).
target_compile_options(tricam_sim PRIVATE -fno-math-errno)
set_target_properties(tricam_sim PROPERTIES EXPORT_NAME sim)
target_link_libraries(tricam_sim PUBLIC tricam_core Eigen3::Eigen opencv_core
                                 PRIVATE opencv_imgcodecs opencv_imgproc pcl_io pcl_common)
install(TARGETS tricam_sim EXPORT tricamTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})

# The grabber: devices (virtual rig, playback, SR4000, OpenCV cameras), recording, synchronisation and the
# pcl::Grabber that fuses them.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
find_package(Threads REQUIRED)
add_library(tricam_grabber src/device.cpp src/hardware_config.cpp src/device_virtual.cpp src/device_playback.cpp
                           src/device_sr4000.cpp src/device_opencv.cpp src/recording.cpp src/synchronizer.cpp
                           src/grabber.cpp)
add_library(tricam::grabber ALIAS tricam_grabber)
set_target_properties(tricam_grabber PROPERTIES EXPORT_NAME grabber)
target_compile_definitions(tricam_grabber PRIVATE TRICAM_SOURCE_DATA_DIR="${TRICAM_DATA_DIR}"
                           TRICAM_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/tricam")
target_link_libraries(tricam_grabber PUBLIC tricam_pcl tricam_sim pcl_io pcl_common opencv_core
                                     PRIVATE opencv_imgcodecs opencv_videoio PkgConfig::LIBUSB Threads::Threads ${CMAKE_DL_LIBS})
install(TARGETS tricam_grabber EXPORT tricamTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
