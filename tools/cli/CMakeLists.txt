# tricam::cli — what the command-line tools share: argument parsing, JSON output, line plots.
add_library(tricam_cli src/cli.cpp)
add_library(tricam::cli ALIAS tricam_cli)
set_target_properties(tricam_cli PROPERTIES EXPORT_NAME cli)
target_include_directories(tricam_cli PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tricam_cli PUBLIC pcl_common PRIVATE opencv_core opencv_imgcodecs opencv_imgproc pcl_io)
tricam_install_library(tricam_cli include/tricam/cli)
