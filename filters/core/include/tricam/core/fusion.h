// tricam — the fused pipeline on plain buffers: map every ToF point into every colour camera, detect
// occlusion per camera with the shared kernel, and colour each point from a camera that sees it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <tricam/core/mapping.h>
#include <tricam/core/mixed_pixels.h>
#include <tricam/core/occlusion.h>
#include <tricam/core/rig.h>
#include <tricam/core/visibility.h>

namespace tricam {

/** \brief Which camera colours a point that several cameras see.
 * - kPrimary: the first camera in `FusionOptions::priority` (default: rig order) that sees the point.
 * - kMostDirect: the camera that views the surface most nearly along its normal (largest |cos| between
 *   the normal, estimated from the organized neighbours, and the ray to the camera centre); falls back to
 *   kPrimary where no normal can be estimated. */
enum class CompensationPolicy { kPrimary, kMostDirect };
CompensationPolicy parseCompensationPolicy(const std::string& name);
const char* toString(CompensationPolicy p);

struct FusionOptions {
  OcclusionParams occlusion;
  CompensationPolicy policy = CompensationPolicy::kPrimary;
  /// Camera indices in priority order for kPrimary (empty = rig order). Cameras not listed are not used.
  std::vector<int> priority;
  /// Per-camera switch (empty = all used).
  std::vector<bool> use_camera;
  /// false: no compensation — a point occluded in its primary camera gets no colour (paper case 2).
  bool compensate = true;
  /// ToF rows fused at a time (0 = automatic, see Fuser::kWholeFrameBytes). Only when every camera scans rows
  /// and the detector is not the z-buffer; otherwise the whole frame is one band. The result does not depend
  /// on it.
  int band_rows = 0;
  /// Mixed (flying) pixels: the detector's parameters, and what becomes of the points it marks.
  MixedPixelParams mixed;
  MixedPolicy mixed_policy = MixedPolicy::kUncolour;
};

/// The SR4000's own per-pixel cues, in its raw encoding (see TofImage); either may be null.
struct TofCues {
  const std::uint16_t* amplitude = nullptr;
  const std::uint16_t* confidence = nullptr;
};

/** \brief Per-frame output, one entry per ToF pixel. Allocated once (Fuser::allocate) and reused; the
 * buffers are 64-byte aligned (tricam::AlignedVector), like the kernels' vectors. */
struct FusedFrame {
  AlignedVector<std::uint32_t> rgba;     ///< 0xAARRGGBB; alpha 255 = valid colour, 0 = none (rgb 0)
  AlignedVector<std::uint8_t> visible;   ///< bit c set: camera c sees the point
  AlignedVector<std::uint8_t> occluded;  ///< bit c set: camera c would see it but a nearer surface hides it
  AlignedVector<std::uint8_t> source;    ///< 0 = no colour, c + 1 = coloured by camera c
  AlignedVector<std::uint8_t> mixed;     ///< 1 = a mixed (flying) pixel, as the detector found it
  /// The policy fuse() applied to the mixed points (the cloud builders drop their xyz under kDrop).
  MixedPolicy mixed_policy = MixedPolicy::kUncolour;
};

/** \brief The fusion pipeline for one rig: everything that depends only on the calibration is built in the
 * constructor (projectors, scan plans, ray table, workspaces); fuse() allocates nothing. Not thread-safe:
 * one Fuser per thread. At most 8 colour cameras (bit masks are 8 bits). */
class Fuser {
 public:
  /** \brief With FusionOptions::band_rows = 0 the frame is fused whole when the cameras' projections and
   * statuses (13 bytes per point and camera) take at most kWholeFrameBytes, else in bands of about
   * kBandBytes of them, so that they stay in a 1 MB L2 cache between the steps: 176×144 with two
   * cameras (660 KB) is fused whole, 640×480 (8 MB) in bands (tricam-bench's BM_Fuse shows both). */
  static constexpr std::size_t kWholeFrameBytes = 1u << 20, kBandBytes = 256u << 10;

  Fuser(const Rig& rig, const FusionOptions& options = {});

  const Rig& rig() const { return rig_; }
  const FusionOptions& options() const { return options_; }
  void setOptions(const FusionOptions& options);
  std::size_t size() const { return n_; }
  /// Camera c's projector and scan plan. After fuse() its u(), v(), depth() and status() hold the last band
  /// only (see FusionOptions::band_rows); FusedFrame has the whole frame's result.
  const CameraVisibility& camera(int c) const { return cams_[c]; }

  /// Sizes `out` for this rig (once; the vectors are reused across frames).
  void allocate(FusedFrame& out) const;

  /** \brief Checks that the frame sizes match the calibration. Throws ConfigError naming the camera and
   * the expected size. images[c] with data == nullptr marks camera c as absent for this frame. */
  void checkInputs(const XyzView& xyz, const std::vector<ImageView>& images) const;

  /** \brief Fuses one frame. `xyz` is the organized ToF cloud in the ToF frame (tof.width × tof.height),
   * `images[c]` the image of colour camera c. Call checkInputs once per configuration (the grabber does
   * it when it starts); fuse() re-checks only cheap invariants. `cues` are the SR4000's amplitude and
   * confidence images, which the mixed-pixel detector uses when given. */
  void fuse(const XyzView& xyz, const std::vector<ImageView>& images, FusedFrame& out, const TofCues& cues = {});

  /// Distance image → xyz through the per-pixel ray table (planar buffers of size()).
  void distanceToXyz(const float* distance, float* x, float* y, float* z) const { rays_.toXyz(distance, x, y, z); }

 private:
  void computeNormals(const XyzView& xyz);
  /// Rows per band for these options (set with them: it depends only on the rig and the options).
  int bandRows(int height) const;
  /// Visibility bits, source and colour of frame points [i0, i0 + n), whose projections and statuses the
  /// cameras hold from index 0.
  void colourRange(const XyzView& xyz, const std::vector<ImageView>& images, FusedFrame& out, std::size_t i0,
                   std::size_t n);

  Rig rig_;
  FusionOptions options_;
  std::size_t n_ = 0;
  std::vector<CameraVisibility> cams_;
  std::vector<int> order_;
  int band_rows_ = 1;
  RayTable rays_;
  AlignedVector<float> nx_, ny_, nz_;
  AlignedVector<float> depth_;  ///< the frame's z gathered from interleaved input, for the mixed-pixel detector
  MixedPixelDetector mixed_;
};

}  // namespace tricam
