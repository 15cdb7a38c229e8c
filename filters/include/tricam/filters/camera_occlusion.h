// tricam — PCL filters that keep the points a colour camera sees and remove the ones it cannot.
#pragma once

#include <cstdint>
#include <vector>

#include <pcl/filters/filter_indices.h>

#include <tricam/core/camera.h>
#include <tricam/core/occlusion.h>
#include <tricam/core/visibility.h>

namespace tricam {

/** \brief Base of the occlusion filters: an organized cloud in the ToF frame, a target colour camera
 * (model and pose), and a detector. filter(indices) keeps the points the camera sees; removed indices are
 * the occluded points and the non-finite ones (PCL's convention) and, unless setKeepOutside(true), the points
 * behind the camera or outside its image. setKeepOrganized(true) works as in every pcl::FilterIndices.
 * setNegative(true) keeps the removed points instead (non-finite points stay removed).
 *
 * Both filters run tricam::CameraVisibility, the kernel the fused pipeline runs.
 */
template <typename PointT>
class CameraOcclusionFilter : public pcl::FilterIndices<PointT> {
 protected:
  using pcl::Filter<PointT>::filter_name_;
  using pcl::Filter<PointT>::extract_removed_indices_;
  using pcl::Filter<PointT>::removed_indices_;
  using pcl::FilterIndices<PointT>::negative_;
  using pcl::PCLBase<PointT>::input_;
  using pcl::PCLBase<PointT>::indices_;

 public:
  explicit CameraOcclusionFilter(bool extract_removed_indices = false)
      : pcl::FilterIndices<PointT>(extract_removed_indices) {}

  /** \brief Sets the target camera: its intrinsics and the pose mapping cloud-frame points into it
   * (x_c = R x + t). `tof_fx` is the ToF focal length (the z-buffer footprint; ≤ 0 means 1:1). */
  void setCamera(const CameraModel& camera, const Pose& cloud_to_camera, double tof_fx = 0.0) {
    validateCameraModel(camera, getClassName() + ": camera");
    validatePose(cloud_to_camera, getClassName() + ": pose");
    view_ = CameraVisibility(camera, cloud_to_camera, tof_fx);
    has_camera_ = true;
  }
  void setParameters(const OcclusionParams& p) { params_ = p; }
  const OcclusionParams& getParameters() const { return params_; }
  /// Keep points that fall outside the image or behind the camera (default: remove them).
  void setKeepOutside(bool keep) { keep_outside_ = keep; }
  bool getKeepOutside() const { return keep_outside_; }
  /// Per-point status of the last filter() call (tricam::PointStatus), one entry per input point.
  const AlignedVector<std::uint8_t>& getStatus() const { return view_.status(); }
  const CameraVisibility& getView() const { return view_; }

  using pcl::Filter<PointT>::getClassName;

 protected:
  void applyFilter(pcl::Indices& indices) override;

  OcclusionParams params_;

 private:
  CameraVisibility view_;
  bool has_camera_ = false;
  bool keep_outside_ = false;
};

/** \brief The order-constraint detector as a PCL filter: paper mode (setMethod(kPaper), α via setAlpha) or
 * the improved scan (default). */
template <typename PointT>
class OrderConstraintOcclusion : public CameraOcclusionFilter<PointT> {
  using CameraOcclusionFilter<PointT>::params_;

 public:
  using Ptr = pcl::shared_ptr<OrderConstraintOcclusion<PointT>>;
  using ConstPtr = pcl::shared_ptr<const OrderConstraintOcclusion<PointT>>;
  explicit OrderConstraintOcclusion(bool extract_removed_indices = false)
      : CameraOcclusionFilter<PointT>(extract_removed_indices) {
    this->filter_name_ = "OrderConstraintOcclusion";
  }
  /// kPaper or kImproved; anything else throws std::invalid_argument.
  void setMethod(OcclusionMethod m) {
    if (m != OcclusionMethod::kPaper && m != OcclusionMethod::kImproved)
      throw std::invalid_argument("OrderConstraintOcclusion: method must be paper or improved");
    params_.method = m;
  }
  void setAlpha(float alpha) { params_.alpha = alpha; }
  float getAlpha() const { return params_.alpha; }
  void setDilation(int pixels) { params_.dilation = pixels; }
  void setOutlierGuard(float fraction) { params_.outlier_guard = fraction; }
};

/** \brief The z-buffer comparison detector as a PCL filter. */
template <typename PointT>
class ZBufferOcclusion : public CameraOcclusionFilter<PointT> {
  using CameraOcclusionFilter<PointT>::params_;

 public:
  using Ptr = pcl::shared_ptr<ZBufferOcclusion<PointT>>;
  using ConstPtr = pcl::shared_ptr<const ZBufferOcclusion<PointT>>;
  explicit ZBufferOcclusion(bool extract_removed_indices = false)
      : CameraOcclusionFilter<PointT>(extract_removed_indices) {
    this->filter_name_ = "ZBufferOcclusion";
    params_.method = OcclusionMethod::kZBuffer;
  }
  /// Relative depth tolerance (default 0.01).
  void setDepthTolerance(float t) { params_.zbuffer_tolerance = t; }
  /// Footprint scale (1 = one ToF pixel's projected size).
  void setFootprint(float f) { params_.zbuffer_footprint = f; }
};

}  // namespace tricam

#ifdef PCL_NO_PRECOMPILE
#include <tricam/filters/impl/camera_occlusion.hpp>
#endif
