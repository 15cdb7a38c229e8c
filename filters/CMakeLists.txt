# The occlusion kernel: plain buffers, no dependencies.
add_library(tricam_occlusion src/occlusion.cpp src/zbuffer.cpp src/mesh_zbuffer.cpp src/visibility_scan.cpp)
add_library(tricam::occlusion ALIAS tricam_occlusion)
set_target_properties(tricam_occlusion PROPERTIES EXPORT_NAME occlusion)
target_include_directories(tricam_occlusion PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
install(TARGETS tricam_occlusion EXPORT tricamTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
