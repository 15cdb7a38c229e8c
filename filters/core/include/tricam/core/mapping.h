// tricam — ToF → colour-camera mapping kernels (paper eq. 1–3 with distortion) on plain buffers.
// Everything that depends only on the calibration is computed once, in the make() functions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <tricam/core/aligned.h>
#include <tricam/core/camera.h>
#include <tricam/core/occlusion.h>

namespace tricam {

/** \brief A strided view of organized 3-D points: point i is (x[i*stride], y[i*stride], z[i*stride]).
 * Planar SR4000 buffers have stride 1; a PCL cloud has stride sizeof(PointT) / sizeof(float). */
struct XyzView {
  const float* x = nullptr;
  const float* y = nullptr;
  const float* z = nullptr;
  std::ptrdiff_t stride = 1;
  int width = 0;
  int height = 0;
  std::size_t size() const { return static_cast<std::size_t>(width) * height; }
};

/// A view of planar buffers (stride 1), as the SR4000 and the virtual rig deliver them.
inline XyzView planarXyz(const float* x, const float* y, const float* z, int width, int height) {
  XyzView v;
  v.x = x;
  v.y = y;
  v.z = z;
  v.stride = 1;
  v.width = width;
  v.height = height;
  return v;
}

/** \brief An 8-bit image: 1 (grey), 3 (BGR, OpenCV's order) or 4 (BGRA) channels, rows `step` bytes apart. */
struct ImageView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  int channels = 3;
  std::size_t step = 0;
};

/// Packs r, g, b, a into PCL's rgba layout (0xAARRGGBB).
inline std::uint32_t packRgba(std::uint8_t r, std::uint8_t g, std::uint8_t b, std::uint8_t a = 255) {
  return (static_cast<std::uint32_t>(a) << 24) | (static_cast<std::uint32_t>(r) << 16) |
         (static_cast<std::uint32_t>(g) << 8) | b;
}

/** \brief Bilinear colour sample at (u, v), which must satisfy 0 ≤ u ≤ w−1, 0 ≤ v ≤ h−1; alpha 255. */
std::uint32_t sampleBilinear(const ImageView& img, float u, float v);

/** \brief Projection of ToF-frame points into one colour camera, precomputed per calibration. */
class Projector {
 public:
  Projector() = default;
  /// `tof_to_cam` maps ToF-frame points into the camera: x_c = R x + t.
  Projector(const CameraModel& cam, const Pose& tof_to_cam);

  /** \brief Projects n points. Writes the pixel (u, v) — NaN when the point is behind the camera or beyond
   * the distortion model's valid radius —, the depth in the camera frame z_c, and the status (kNoDepth,
   * kOutside or kVisible). Points whose z is NaN, zero or negative get kNoDepth. */
  void project(const XyzView& pts, float* u, float* v, float* zc, std::uint8_t* status) const;

  /// Projects one point (camera frame result); returns its status.
  std::uint8_t projectPoint(float x, float y, float z, float& u, float& v, float& zc) const;

  const CameraModel& model() const { return model_; }
  const Pose& pose() const { return pose_; }

 private:
  CameraModel model_;
  Pose pose_;
  float R_[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  float t_[3] = {0, 0, 0};
  float fx_ = 0, fy_ = 0, cx_ = 0, cy_ = 0;
  float k1_ = 0, k2_ = 0, p1_ = 0, p2_ = 0, k3_ = 0;
  float r2max_ = 0;
  float umax_ = 0, vmax_ = 0;
  bool distorted_ = false;
};

/** \brief Per-pixel unit rays of the ToF camera (undistorted through its model), computed once, so that a
 * radial-distance image becomes xyz with one multiply per coordinate. */
class RayTable {
 public:
  RayTable() = default;
  explicit RayTable(const CameraModel& tof);
  /// xyz (planar, width × height each) = distance × ray; distance ≤ 0 or non-finite ⇒ NaN point.
  void toXyz(const float* distance, float* x, float* y, float* z) const;
  int width() const { return width_; }
  int height() const { return height_; }
  const float* rx() const { return rx_.data(); }
  const float* ry() const { return ry_.data(); }
  const float* rz() const { return rz_.data(); }

 private:
  int width_ = 0, height_ = 0;
  AlignedVector<float> rx_, ry_, rz_;
};

/** \brief The scan plan for a camera from the rig geometry: the camera centre's offset from the ToF centre
 * picks rows (mostly horizontal baseline) or columns, and the direction: a camera left of the ToF (x < 0)
 * scans left→right, one to the right scans right→left; above (y < 0) scans top→bottom. */
ScanPlan scanPlanFor(const Pose& tof_to_cam);

}  // namespace tricam
