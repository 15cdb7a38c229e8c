#include <tricam/core/visibility.h>

#include <cmath>

namespace tricam {

CameraVisibility::CameraVisibility(const CameraModel& camera, const Pose& tof_to_camera, double tof_fx)
    : projector_(camera, tof_to_camera), plan_(scanPlanFor(tof_to_camera)) {
  const auto o = tof_to_camera.targetOriginInSource();
  for (int k = 0; k < 3; ++k) centre_[k] = o[k];
  footprint_scale_ = static_cast<float>(0.5 * (tof_fx > 0 ? camera.fx / tof_fx : 1.0));
  key_footprint_u_ = 2.0f * footprint_scale_;
  key_footprint_v_ = key_footprint_u_ * static_cast<float>(camera.fy / camera.fx);
  // Parallax in colour pixels of a point at camera depth z is parallax_scale_ / z (focal length × baseline).
  parallax_scale_ = static_cast<float>(std::hypot(camera.fx * o[0], camera.fy * o[1]));
}

void CameraVisibility::reserve(std::size_t n, const OcclusionParams& p) {
  if (u_.size() != n) {
    u_.resize(n);
    v_.resize(n);
    zc_.resize(n);
    status_.resize(n);
  }
  if (p.method == OcclusionMethod::kZBuffer || p.method == OcclusionMethod::kMesh) {
    const CameraModel& m = projector_.model();
    if (p.method == OcclusionMethod::kZBuffer) {
      fpx_.resize(n);
      fpy_.resize(n);
    }
    zbuf_.resize(static_cast<std::size_t>(m.width) * m.height);
  }
}

void CameraVisibility::compute(const XyzView& xyz, const OcclusionParams& p, bool detect) {
  const std::size_t n = xyz.size();
  reserve(n, p);
  projector_.project(xyz, u_.data(), v_.data(), zc_.data(), status_.data());
  if (detect) this->detect(xyz, p, status_.data());
}

void CameraVisibility::detect(const XyzView& xyz, const OcclusionParams& p, std::uint8_t* status) {
  const std::size_t n = xyz.size();
  const CameraModel& m = projector_.model();
  switch (p.method) {
    case OcclusionMethod::kNone: break;
    case OcclusionMethod::kPaper:
    case OcclusionMethod::kImproved:
    case OcclusionMethod::kVisibility:
      detectOcclusionScan(u_.data(), v_.data(), zc_.data(), status, xyz.width, xyz.height, plan_, p,
                          plan_.along_rows ? key_footprint_u_ : key_footprint_v_);
      break;
    case OcclusionMethod::kZBuffer: {
      const float aspect = static_cast<float>(m.fy / m.fx);
      for (std::size_t i = 0; i < n; ++i) {
        // Half a ToF pixel's extent in colour pixels: (f_c / f_tof) · z_tof / z_c / 2.
        const float f = footprint_scale_ * xyz.z[static_cast<std::ptrdiff_t>(i) * xyz.stride] / zc_[i];
        fpx_[i] = f;
        fpy_[i] = f * aspect;
      }
      detectOcclusionZBuffer(u_.data(), v_.data(), zc_.data(), fpx_.data(), fpy_.data(), status, n, m.width,
                             m.height, p, zbuf_.data(), parallax_scale_);
      break;
    }
    case OcclusionMethod::kMesh:
      detectOcclusionMesh(u_.data(), v_.data(), zc_.data(), status, xyz.width, xyz.height, m.width, m.height,
                          p, zbuf_.data(), parallax_scale_);
      break;
  }
}

}  // namespace tricam
