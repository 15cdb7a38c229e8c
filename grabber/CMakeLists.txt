# The sensor layer: the virtual rig (sim/), the devices behind tricam::Device (devices/), and, in this folder,
# tricam::TricamGrabber, the pcl::Grabber that pairs a device's streams and fuses them.
add_subdirectory(sim)
add_subdirectory(devices)

find_package(Threads REQUIRED)
add_library(tricam_grabber src/grabber.cpp)
add_library(tricam::grabber ALIAS tricam_grabber)
set_target_properties(tricam_grabber PROPERTIES EXPORT_NAME grabber)
target_include_directories(tricam_grabber PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tricam_grabber PUBLIC tricam_devices tricam_cloud tricam_core pcl_io pcl_common opencv_core
                                     PRIVATE Threads::Threads)
tricam_install_library(tricam_grabber include/tricam/grabber)
