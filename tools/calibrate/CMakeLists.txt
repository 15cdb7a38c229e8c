# tricam::calibrate — checkerboard calibration (Zhang's method) of the ToF camera on its amplitude image and of
# the colour cameras, and the rig they make: pure functions on images and corners.
add_library(tricam_calibrate src/detect.cpp src/calibration.cpp src/joint.cpp src/tof_offset.cpp)
add_library(tricam::calibrate ALIAS tricam_calibrate)
set_target_properties(tricam_calibrate PROPERTIES EXPORT_NAME calibrate)
target_include_directories(tricam_calibrate PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tricam_calibrate PUBLIC tricam_core opencv_core PRIVATE opencv_calib3d opencv_imgproc)
tricam_install_library(tricam_calibrate include/tricam/calibrate)
