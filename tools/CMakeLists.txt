# The command-line tools. The libraries they share sit in their own folders; this folder holds only the
# executables (thin: parse the arguments, call a library, print).
add_subdirectory(cli)
add_subdirectory(eval)
add_subdirectory(calibrate)
add_subdirectory(view)
if(TRICAM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The main job: the grabber on the virtual rig (or a recording, or the hardware), PCDs and recordings out.
add_executable(tricam-grab grab.cpp)
target_link_libraries(tricam-grab PRIVATE tricam_cli tricam_grabber pcl_io)

add_executable(tricam-occlusion-eval occlusion_eval.cpp)
target_link_libraries(tricam-occlusion-eval PRIVATE tricam_cli tricam_eval)

add_executable(tricam-render render.cpp)
target_link_libraries(tricam-render PRIVATE tricam_cli tricam_sim opencv_imgcodecs opencv_imgproc)

add_executable(tricam-calibrate calibrate.cpp)
target_link_libraries(tricam-calibrate PRIVATE tricam_calibrate tricam_cli tricam_devices opencv_imgcodecs)

add_executable(tricam-view view.cpp)
target_link_libraries(tricam-view PRIVATE tricam_view tricam_cli opencv_imgcodecs)

add_executable(tricam-recognition recognition.cpp)
target_link_libraries(tricam-recognition PRIVATE tricam_recognition tricam_cli pcl_io)
target_compile_definitions(tricam-recognition PRIVATE TRICAM_DATA_DIR="${TRICAM_DATA_DIR}")

install(TARGETS tricam-grab tricam-occlusion-eval tricam-render tricam-calibrate tricam-view tricam-recognition
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
