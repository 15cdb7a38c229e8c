# tricam::core — the kernels on plain buffers (no PCL containers, no I/O in the kernels): camera model, rig and
# its YAML, projection and ray tables, the occlusion detectors, one camera's visibility and the fusion pipeline.
# src/isa/ holds the AVX2 and AVX-512 copies of the kernels and the one place a copy is chosen.
add_library(tricam_core
  src/camera.cpp
  src/file_storage.cpp
  src/rig.cpp
  src/occlusion.cpp
  src/occlusion_reference.cpp
  src/zbuffer.cpp
  src/mesh_zbuffer.cpp
  src/visibility_scan.cpp
  src/mixed_pixels.cpp
  src/mapping.cpp
  src/visibility.cpp
  src/fusion.cpp
  src/interleave.cpp
  src/tof_image.cpp
  src/isa/dispatch.cpp
  src/isa/occlusion_avx2.cpp
  src/isa/occlusion_avx512.cpp
  src/isa/projection_avx2.cpp
  src/isa/projection_avx512.cpp
  src/isa/status_passes_avx2.cpp
  src/isa/status_passes_avx512.cpp
  src/isa/sampler_avx2.cpp
  src/isa/sampler_avx512.cpp
  src/isa/interleave_avx2.cpp
  src/isa/interleave_avx512.cpp
  src/isa/mixed_candidates_avx2.cpp
  src/isa/mixed_candidates_avx512.cpp)
add_library(tricam::core ALIAS tricam_core)
set_target_properties(tricam_core PROPERTIES EXPORT_NAME core)
target_include_directories(tricam_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tricam_core PUBLIC opencv_core)
# Every instruction-set copy of a kernel must give the bits of the baseline code, so no contraction of a*b+c into
# FMA (GCC contracts by default in C++ as soon as a target has FMA, and AVX-512F implies it).
target_compile_options(tricam_core PRIVATE -ffp-contract=off)
tricam_install_library(tricam_core include/tricam/core)
