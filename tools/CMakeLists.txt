# Shared helpers of the command-line tools (argument parsing, JSON, plots) and the evaluation library.
add_library(tricam_tools_common src/cli.cpp src/eval.cpp src/middlebury_set.cpp src/scene_eval.cpp)
target_include_directories(tricam_tools_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tricam_tools_common PUBLIC tricam_core tricam_sim PRIVATE opencv_imgcodecs opencv_imgproc)

add_executable(tricam-occlusion-eval occlusion_eval.cpp)
target_link_libraries(tricam-occlusion-eval PRIVATE tricam_tools_common)

install(TARGETS tricam-occlusion-eval RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(tricam-render sim_render.cpp)
target_link_libraries(tricam-render PRIVATE tricam_tools_common tricam_sim opencv_imgcodecs opencv_imgproc)
install(TARGETS tricam-render RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The main job: the grabber on the virtual rig (or a recording, or the hardware), PCDs and recordings out.
add_executable(tricam-grab grab.cpp)
target_link_libraries(tricam-grab PRIVATE tricam_tools_common tricam_grabber pcl_io)
install(TARGETS tricam-grab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
