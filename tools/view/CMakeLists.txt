# tricam-view (issue 7): offscreen inspection of clouds. tricam_view holds the colour logic, PCD loading, the
# 2-D images and the VTK renderer; VTK headers appear only in src/render.cpp, PCL I/O only in src/cloud.cpp.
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
target_include_directories(tricam_view PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tricam_view
  PUBLIC tricam_core tricam_tools_common opencv_core
  PRIVATE tricam_grabber opencv_imgproc pcl_io pcl_common X11::X11
          VTK::RenderingOpenGL2 VTK::RenderingCore VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel)

add_executable(tricam-view main.cpp)
target_link_libraries(tricam-view PRIVATE tricam_view opencv_imgcodecs)

install(TARGETS tricam-view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
