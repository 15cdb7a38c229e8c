# PCL filters (explicitly instantiated for PointXYZ, PointXYZRGBA and tricam::PointFused).
add_library(tricam_filters ${CMAKE_CURRENT_SOURCE_DIR}/../src/camera_occlusion.cpp)
add_library(tricam::filters ALIAS tricam_filters)
set_target_properties(tricam_filters PROPERTIES EXPORT_NAME filters)
target_link_libraries(tricam_filters PUBLIC tricam_pcl pcl_filters)
install(TARGETS tricam_filters EXPORT tricamTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
