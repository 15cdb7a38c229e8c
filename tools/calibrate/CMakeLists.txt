# Checkerboard calibration: the library (pure functions on images and corners) and tricam-calibrate.
add_library(tricam_calibration src/detect.cpp src/calibration.cpp src/joint.cpp src/tof_offset.cpp)
target_include_directories(tricam_calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tricam_calibration PUBLIC tricam_core opencv_core PRIVATE opencv_calib3d opencv_imgproc)

add_executable(tricam-calibrate calibrate.cpp)
target_link_libraries(tricam-calibrate PRIVATE tricam_calibration tricam_tools_common tricam_grabber opencv_imgcodecs)

install(TARGETS tricam-calibrate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
