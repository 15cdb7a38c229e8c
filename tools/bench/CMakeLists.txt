# tricam-bench: the fused pipeline against the two ways a user would otherwise do the same job with OpenCV.
find_package(benchmark REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d rgbd)

add_executable(tricam-bench tricam_bench.cpp bench_sim.cpp bench_grabber.cpp)
target_compile_definitions(tricam-bench PRIVATE TRICAM_DATA_DIR="${TRICAM_DATA_DIR}")
target_link_libraries(tricam-bench PRIVATE tricam_cloud tricam_sim tricam_grabber opencv_core opencv_calib3d opencv_rgbd benchmark::benchmark)
