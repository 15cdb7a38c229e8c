// tricam — private: the kernels' instruction-set copies, as one table of function pointers filled once per
// process by isa/dispatch.cpp from what the CPU supports (and TRICAM_SIMD). An entry left null means "no copy
// for this CPU": the caller runs its portable code, which every copy matches bit for bit.
#pragma once

#include <cstddef>
#include <cstdint>

namespace tricam {

struct OcclusionParams;
struct XyzView;

namespace isa {

struct ProjectConsts;   // projection.h
struct StatusPassPlan;  // status_passes.h
struct SamplerTables;   // sampler.h

/// Projector::project's batch for one instruction set (every template case inside).
using ProjectFn = void (*)(const ProjectConsts& P, bool distorted, const XyzView& pts, float* u, float* v,
                           float* zc, std::uint8_t* status);
/// Passes 1 and 2 of the fusion's colouring (visible / occluded masks, source selection).
using StatusPassesFn = void (*)(const StatusPassPlan& plan, std::uint8_t* vis, std::uint8_t* occ,
                                std::uint8_t* src, std::size_t n);
/// Pass 3: bilinear colour of every point from its source camera, all cameras at once. `uniform_channels` is 3 or
/// 4 when every sampled camera has that many channels and the size and row step of cams[0], else 0. Returns
/// false, having written nothing, when this copy does not handle the case (the caller samples per camera).
using SampleAllFn = bool (*)(int uniform_channels, const SamplerTables& t, const int* cams, int ncams,
                             const float* const* cu, const float* const* cv, const std::uint8_t* src,
                             std::size_t n, std::uint32_t* rgba);
/// interleaveXyzRgba for whole vectors: writes the first points and returns how many (the caller does the rest).
using InterleaveFn = std::size_t (*)(const float* x, const float* y, const float* z, const std::uint32_t* rgba,
                                     std::size_t n, float* dst);
/// The mixed-pixel detector's candidate pass (mixed_candidates.h).
using MixedCandidatesFn = void (*)(const float* z, int w, int h, float abs_tol, float rel_tol, std::uint8_t* cand);
/// The improved occlusion scan over one line of stride ±1 (`start` is its first point).
using ImprovedLineFn = void (*)(const float* key, float sign, const float* depth, std::uint8_t* status,
                                std::ptrdiff_t start, int n, const OcclusionParams& p, float footprint);
/// The improved occlusion scan over every row of a width × height grid.
using ImprovedRowsFn = void (*)(const float* key, float sign, const float* depth, std::uint8_t* status, int width,
                                int height, const OcclusionParams& p, float footprint);

struct Kernels {
  int level = 0;  ///< 0 = baseline x86-64 (SSE2), 1 = AVX2, 2 = AVX-512 F/VL/BW/DQ
  ProjectFn project = nullptr;
  StatusPassesFn status_passes = nullptr;
  SampleAllFn sample_all = nullptr;
  InterleaveFn interleave = nullptr;
  MixedCandidatesFn mixed_candidates = nullptr;
  ImprovedLineFn improved_line[2][2] = {};  ///< [quantize][reverse]
  ImprovedRowsFn improved_rows[2][2] = {};  ///< [quantize][reverse]
};

/// The table for this process (built on first use; thread-safe).
const Kernels& kernels();

// What each instruction-set file contributes (defined there; called only by dispatch.cpp).
void addProjectionAvx2(Kernels& k);
void addProjectionAvx512(Kernels& k);
void addStatusPassesAvx2(Kernels& k);
void addStatusPassesAvx512(Kernels& k);
void addSamplerAvx2(Kernels& k);
void addSamplerAvx512Vbmi(Kernels& k);
void addInterleaveAvx2(Kernels& k);
void addInterleaveAvx512(Kernels& k);
void addOcclusionAvx2(Kernels& k);
void addMixedCandidatesAvx2(Kernels& k);
void addMixedCandidatesAvx512(Kernels& k);
void addOcclusionAvx512(Kernels& k);

}  // namespace isa
}  // namespace tricam
