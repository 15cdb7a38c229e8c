# tricam::devices — the sources behind tricam::Device: the virtual rig, recordings (playback and the recorder),
# the SR4000 (libusb for discovery, libMesaSR loaded at run time) and OpenCV cameras; the hardware YAML and the
# timestamp pairing of their streams.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
find_package(Threads REQUIRED)
add_library(tricam_devices src/device.cpp src/hardware_config.cpp src/device_virtual.cpp src/device_playback.cpp
                           src/device_sr4000.cpp src/device_opencv.cpp src/recording.cpp src/synchronizer.cpp)
add_library(tricam::devices ALIAS tricam_devices)
set_target_properties(tricam_devices PROPERTIES EXPORT_NAME devices)
target_include_directories(tricam_devices PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_definitions(tricam_devices PRIVATE TRICAM_SOURCE_DATA_DIR="${TRICAM_DATA_DIR}"
                           TRICAM_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/tricam")
target_link_libraries(tricam_devices PUBLIC tricam_sim tricam_core opencv_core
                                     PRIVATE opencv_imgcodecs opencv_videoio PkgConfig::LIBUSB Threads::Threads
                                             ${CMAKE_DL_LIBS})
tricam_install_library(tricam_devices include/tricam/devices)
