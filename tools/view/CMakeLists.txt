# tricam::view — offscreen inspection of clouds: the colour categories, PCD and recording-frame loading, 2-D
# validity images and the VTK renderer. VTK headers appear only in src/render.cpp, PCL I/O only in src/cloud.cpp.
find_package(PCL 1.13 REQUIRED COMPONENTS io visualization)
find_package(X11 REQUIRED)

add_library(tricam_view
  src/categories.cpp
  src/options.cpp
  src/cloud.cpp
  src/image2d.cpp
  src/scene.cpp
  src/render.cpp
  src/xserver.cpp
  src/recording_frame.cpp)
add_library(tricam::view ALIAS tricam_view)
set_target_properties(tricam_view PROPERTIES EXPORT_NAME view)
target_include_directories(tricam_view PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tricam_view
  PUBLIC tricam_core opencv_core
  PRIVATE tricam_cli tricam_devices opencv_imgproc pcl_io pcl_common X11::X11
          VTK::RenderingOpenGL2 VTK::RenderingCore VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel)
tricam_install_library(tricam_view include/tricam/view)
