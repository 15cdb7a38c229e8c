#ifndef TRICAM_FILTERS_IMPL_CAMERA_OCCLUSION_HPP_
#define TRICAM_FILTERS_IMPL_CAMERA_OCCLUSION_HPP_

#include <tricam/filters/camera_occlusion.h>

#include <tricam/cloud/cloud.h>

template <typename PointT>
void tricam::CameraOcclusionFilter<PointT>::applyFilter(pcl::Indices& indices) {
  indices.clear();
  removed_indices_->clear();
  if (!has_camera_) {
    PCL_ERROR("[tricam::%s::applyFilter] No target camera set (call setCamera first).\n", getClassName().c_str());
    return;
  }
  if (!input_->isOrganized()) {
    PCL_ERROR("[tricam::%s::applyFilter] The input cloud must be organized (width x height); got %u x %u.\n",
              getClassName().c_str(), input_->width, input_->height);
    return;
  }
  try {
    validate(params_);
  } catch (const std::exception& e) {
    PCL_ERROR("[tricam::%s::applyFilter] %s\n", getClassName().c_str(), e.what());
    return;
  }
  view_.compute(xyzView(*input_), params_, true);
  const AlignedVector<std::uint8_t>& st = view_.status();
  indices.reserve(indices_->size());
  if (extract_removed_indices_) removed_indices_->reserve(indices_->size());
  for (const auto idx : *indices_) {
    const std::uint8_t s = st[idx];
    if (s == kNoDepth) {  // non-finite points are always removed, negative or not
      if (extract_removed_indices_) removed_indices_->push_back(idx);
      continue;
    }
    const bool seen = s == kVisible || (keep_outside_ && s == kOutside);
    if (seen != negative_)
      indices.push_back(idx);
    else if (extract_removed_indices_)
      removed_indices_->push_back(idx);
  }
}

#define TRICAM_INSTANTIATE_CameraOcclusionFilters(T)       \
  template class tricam::CameraOcclusionFilter<T>;         \
  template class tricam::OrderConstraintOcclusion<T>;      \
  template class tricam::ZBufferOcclusion<T>;

#endif
