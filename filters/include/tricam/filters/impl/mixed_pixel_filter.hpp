#ifndef TRICAM_FILTERS_IMPL_MIXED_PIXEL_FILTER_HPP_
#define TRICAM_FILTERS_IMPL_MIXED_PIXEL_FILTER_HPP_

#include <tricam/filters/mixed_pixel_filter.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include <pcl/common/point_tests.h>
#include <pcl/type_traits.h>

namespace tricam {
namespace detail {
/// The point's amplitude in the SR4000's raw encoding (value << 2), where PointT has a decoded `amplitude`.
template <typename PointT, typename = void>
struct RawAmplitude {
  static constexpr bool kHas = false;
  static std::uint16_t get(const PointT&) { return 0; }
};
template <typename PointT>
struct RawAmplitude<PointT, std::void_t<decltype(std::declval<PointT>().amplitude)>> {
  static constexpr bool kHas = true;
  static std::uint16_t get(const PointT& p) {
    const float a = p.amplitude;
    if (!(a > 0.0f)) return 0;
    return static_cast<std::uint16_t>(std::min(8191.0f, a)) << 2;
  }
};
}  // namespace detail
}  // namespace tricam

template <typename PointT>
void tricam::MixedPixelFilter<PointT>::applyFilter(pcl::Indices& indices) {
  indices.clear();
  removed_indices_->clear();
  if (!input_->isOrganized()) {
    PCL_ERROR("[tricam::%s::applyFilter] The input cloud must be organized (width x height); got %u x %u.\n",
              getClassName().c_str(), input_->width, input_->height);
    return;
  }
  const int w = static_cast<int>(input_->width), h = static_cast<int>(input_->height);
  const std::size_t n = input_->size();
  if (w != width_ || h != height_) {
    detector_ = MixedPixelDetector(w, h, params_);
    width_ = w;
    height_ = h;
    z_.resize(n);
    amplitude_.resize(n);
  } else if (params_changed_) {
    detector_.setParams(params_);
  }
  params_changed_ = false;
  mixed_.assign(n, 0);
  // The amplitude is used when the type has one and every finite point carries a finite value (a cloud built
  // without the ToF's amplitude has NaN there).
  bool amplitude_ok = detail::RawAmplitude<PointT>::kHas && use_amplitude_;
  for (std::size_t i = 0; i < n; ++i) {
    const PointT& p = (*input_)[i];
    const bool finite = pcl::isFinite(p);
    z_[i] = finite ? p.z : std::numeric_limits<float>::quiet_NaN();
    if constexpr (detail::RawAmplitude<PointT>::kHas) {
      amplitude_[i] = detail::RawAmplitude<PointT>::get(p);
      if (finite && !std::isfinite(p.amplitude)) amplitude_ok = false;
    }
  }
  detector_.detect(z_.data(), amplitude_ok ? amplitude_.data() : nullptr, mixed_.data());
  indices.reserve(indices_->size());
  if (extract_removed_indices_) removed_indices_->reserve(indices_->size());
  for (const auto idx : *indices_) {
    if (!pcl::isFinite((*input_)[idx])) {  // non-finite points are always removed, negative or not
      if (extract_removed_indices_) removed_indices_->push_back(idx);
      continue;
    }
    const bool keep = (mixed_[idx] == 0) != negative_;
    if (keep)
      indices.push_back(idx);
    else if (extract_removed_indices_)
      removed_indices_->push_back(idx);
  }
}

#define TRICAM_INSTANTIATE_MixedPixelFilter(T) template class tricam::MixedPixelFilter<T>;

#endif
