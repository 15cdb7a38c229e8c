// tricam — a PCL filter that removes the mixed (flying) pixels of an organized ToF cloud.
#pragma once

#include <cstdint>
#include <vector>

#include <pcl/filters/filter_indices.h>

#include <tricam/core/mixed_pixels.h>

namespace tricam {

/** \brief Removes mixed (flying) pixels from an organized cloud: points whose depth lies between two surfaces
 * (tricam::MixedPixelDetector; the depth is the point's z). Where PointT has an `amplitude` field (decoded SR4000
 * amplitude, as tricam::PointFused carries it) the tolerance follows the amplitude's noise; otherwise
 * MixedPixelParams' depth tolerances alone apply. Non-finite points are always removed (PCL's convention);
 * setNegative(true) keeps the mixed points instead; setKeepOrganized(true) keeps width × height and sets the
 * removed points' xyz to the user filter value (NaN), as every pcl::FilterIndices does. */
template <typename PointT>
class MixedPixelFilter : public pcl::FilterIndices<PointT> {
 protected:
  using pcl::Filter<PointT>::filter_name_;
  using pcl::Filter<PointT>::extract_removed_indices_;
  using pcl::Filter<PointT>::removed_indices_;
  using pcl::FilterIndices<PointT>::negative_;
  using pcl::PCLBase<PointT>::input_;
  using pcl::PCLBase<PointT>::indices_;

 public:
  using Ptr = pcl::shared_ptr<MixedPixelFilter<PointT>>;
  using ConstPtr = pcl::shared_ptr<const MixedPixelFilter<PointT>>;

  explicit MixedPixelFilter(bool extract_removed_indices = false)
      : pcl::FilterIndices<PointT>(extract_removed_indices) {
    filter_name_ = "MixedPixelFilter";
  }
  /// The detector's parameters (validated; throws std::invalid_argument).
  void setParameters(const MixedPixelParams& p) {
    validate(p);
    params_ = p;
    params_changed_ = true;
  }
  const MixedPixelParams& getParameters() const { return params_; }
  /// Whether to use the cloud's `amplitude` field, where PointT has one (default true).
  void setUseAmplitude(bool use) { use_amplitude_ = use; }
  /// Per input point of the last filter() call: 1 = mixed.
  const std::vector<std::uint8_t>& getMixed() const { return mixed_; }

  using pcl::Filter<PointT>::getClassName;

 protected:
  void applyFilter(pcl::Indices& indices) override;

 private:
  MixedPixelParams params_;
  bool use_amplitude_ = true;
  bool params_changed_ = false;
  MixedPixelDetector detector_;
  int width_ = -1, height_ = -1;
  std::vector<float> z_;
  std::vector<std::uint16_t> amplitude_;
  std::vector<std::uint8_t> mixed_;
};

}  // namespace tricam

#ifdef PCL_NO_PRECOMPILE
#include <tricam/filters/impl/mixed_pixel_filter.hpp>
#endif
