# A downstream project that uses tricam only through find_package(tricam) from an install prefix.
cmake_minimum_required(VERSION 3.16)
project(tricam_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(tricam REQUIRED)
# Every exported library target must exist.
foreach(lib core cloud filters sim devices grabber recognition cli eval calibrate view)
  if(NOT TARGET tricam::${lib})
    message(FATAL_ERROR "find_package(tricam) did not define tricam::${lib}")
  endif()
endforeach()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE tricam::filters tricam::cloud tricam::core)
add_executable(grab_consumer grab_consumer.cpp)
target_link_libraries(grab_consumer PRIVATE tricam::grabber)
# The tool libraries and the recognition module link from the package too (headers compile, symbols resolve).
add_executable(libs_consumer libs_consumer.cpp)
target_link_libraries(libs_consumer PRIVATE tricam::recognition tricam::eval tricam::calibrate tricam::view
                      tricam::cli tricam::sim tricam::devices)
