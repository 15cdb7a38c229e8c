# A downstream project that uses tricam only through find_package(tricam) from an install prefix.
cmake_minimum_required(VERSION 3.16)
project(tricam_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(tricam REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE tricam::filters tricam::pcl tricam::core)
add_executable(grab_consumer grab_consumer.cpp)
target_link_libraries(grab_consumer PRIVATE tricam::grabber)
