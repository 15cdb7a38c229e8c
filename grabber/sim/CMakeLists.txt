# tricam::sim — the virtual rig: ray casting (two-level BVH), scene files, the SR4000 and CCD models, and frame
# sets with exact ground truth.
add_library(tricam_sim src/raycast.cpp src/mesh_io.cpp src/scene.cpp src/tof_sensor.cpp src/color_sensor.cpp
                       src/virtual_rig.cpp)
add_library(tricam::sim ALIAS tricam_sim)
set_target_properties(tricam_sim PROPERTIES EXPORT_NAME sim)
target_include_directories(tricam_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# No errno from libm calls: lets GCC inline sqrt and friends in the renderer's inner loops (same results).
target_compile_options(tricam_sim PRIVATE -fno-math-errno)
target_link_libraries(tricam_sim PUBLIC tricam_core Eigen3::Eigen opencv_core
                                 PRIVATE opencv_imgcodecs opencv_imgproc)
tricam_install_library(tricam_sim include/tricam/sim)
