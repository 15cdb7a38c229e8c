// tricam — one colour camera's view of an organized ToF cloud: projection plus occlusion detection.
// Shared by the fused pipeline (tricam::Fuser) and the PCL filters, so both run the same kernel.
#pragma once

#include <cstdint>
#include <vector>

#include <tricam/core/aligned.h>
#include <tricam/core/camera.h>
#include <tricam/core/mapping.h>
#include <tricam/core/occlusion.h>

namespace tricam {

class CameraVisibility {
 public:
  CameraVisibility() = default;
  /** \brief Precomputes everything that depends on the calibration: the projector, the scan plan from the
   * baseline, the camera centre, and the z-buffer footprint scale (colour fx / ToF fx; ToF fx ≤ 0 ⇒ 1). */
  CameraVisibility(const CameraModel& camera, const Pose& tof_to_camera, double tof_fx);

  /// Sizes the workspaces for clouds of n points (and the z-buffer if the method needs it).
  void reserve(std::size_t n, const OcclusionParams& p);

  /** \brief Projects the organized cloud and, if `detect`, runs the detector `p.method`. After it, u(), v(),
   * depth() and status() hold one entry per point. No allocation when reserve() was called for this size. */
  void compute(const XyzView& xyz, const OcclusionParams& p, bool detect = true);

  /** \brief Runs the detector `p.method` on the projections of the last compute() of `xyz` (the same cloud),
   * turning kVisible entries of `status` (one per point, e.g. a copy of status() after compute(xyz, p, false))
   * into kOccluded. reserve() must have been called with `p`. */
  void detect(const XyzView& xyz, const OcclusionParams& p, std::uint8_t* status);

  const Projector& projector() const { return projector_; }
  const ScanPlan& plan() const { return plan_; }
  const double* centre() const { return centre_; }
  const AlignedVector<float>& u() const { return u_; }
  const AlignedVector<float>& v() const { return v_; }
  const AlignedVector<float>& depth() const { return zc_; }
  const AlignedVector<std::uint8_t>& status() const { return status_; }

 private:
  Projector projector_;
  ScanPlan plan_;
  double centre_[3] = {0, 0, 0};
  float footprint_scale_ = 0.5f;
  float key_footprint_u_ = 1.0f, key_footprint_v_ = 1.0f;  // one ToF pixel in colour pixels
  float parallax_scale_ = 0.0f;  // colour focal length × baseline: parallax (colour pixels) = this / depth
  AlignedVector<float> u_, v_, zc_, fpx_, fpy_, zbuf_;  // 64-byte aligned, as the kernels' vectors
  AlignedVector<std::uint8_t> status_;
};

}  // namespace tricam
