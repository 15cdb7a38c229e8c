// tricam — virtual rig: the SR4000 time-of-flight model and the CCD colour-camera model. Both precompute
// their per-pixel rays (through the distorted lens model) once per calibration; render() casts them.
#pragma once
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <tricam/core/camera.h>
#include <tricam/core/tof_image.h>
#include <tricam/sim/raycast.h>
#include <tricam/sim/scene.h>

namespace tricam {
namespace sim {

/** \brief One rendered SR4000 frame: the device's channels (TofImage, whose documentation describes them;
 * the simulator delivers x, y, z in the optical frame, as a hardware device does after converting) plus the
 * renderer's scratch buffers. */
struct TofFrame : TofImage {
  /// Scratch of the renderer between TofSensor::render and TofSensor::finish (before filtering and
  /// encoding): distance in metres (NaN = no valid return), amplitude, phasor coherence.
  std::vector<float> work_distance, work_amplitude, work_coherence;
  /// Sizes the channels (TofImage::resize) and the scratch.
  void resize(int w, int h);
};

/** \brief Exact ground truth for the ToF pixels: the surface point the pixel's centre ray meets (ToF frame,
 * NaN if none), that surface's object index (−1 = none) and albedo (0xFFRRGGBB, encoded as the CCD would
 * show it under ambient + full diffuse light = 1), and whether the pixel's sub-rays straddle a depth edge
 * (a "mixed" or flying pixel: returns from different surfaces — objects, or faces of one object — more than
 * TofParams::mixed_depth_m apart, whose summed phase puts the point more than that from each of them). */
struct TofTruth {
  std::vector<float> x, y, z;
  std::vector<int> object;
  std::vector<std::uint32_t> rgb;
  std::vector<std::uint8_t> mixed;
  void resize(std::size_t n);
};

/** \brief SR4000 model: supersampled rays through the distorted lens, each return a phasor of amplitude
 * K·ρ_nir·cosθ·T_int·cos^p(α)/r² and phase 2πr/L, summed per pixel (mixed pixels arise by themselves);
 * phase wrapping beyond L; shot noise σ_d = k·√(A + B0)/A; optional fixed-pattern noise, outliers and a
 * one-bounce multipath term; saturation; 16-bit encoding. See TofParams for every parameter. */
class TofSensor {
 public:
  TofSensor() = default;
  TofSensor(const CameraModel& model, const TofParams& params);
  const CameraModel& model() const { return model_; }
  const TofParams& params() const { return params_; }
  double range() const { return range_; }
  /// The model's distance noise (1σ, metres) at a decoded amplitude value.
  double sigma(double amplitude) const;
  /// Renders rows [row_begin, row_end) of a frame into the scratch buffers and `amplitude`. `tof_to_world`
  /// poses the camera; `objects` gives the materials (index = SceneGeometry object index). `truth` may be
  /// null. Call finish() for every row once all rows are rendered. (`out.range_m` is the caller's to set:
  /// rows may be rendered on several threads.)
  void render(const SceneGeometry& geometry, const std::vector<SceneObject>& objects,
              const Eigen::Isometry3f& tof_to_world, std::uint64_t seed, int frame, TofFrame& out,
              TofTruth* truth, int row_begin, int row_end) const;
  /// Rows [row_begin, row_end): the on-camera filter (TofParams::denoise), 16-bit encoding, xyz, confidence.
  void finish(TofFrame& out, int row_begin, int row_end) const;
  /// Unit ray of pixel i's centre in the ToF frame.
  Eigen::Vector3f centreRay(std::size_t i) const { return centre_[i]; }

 private:
  CameraModel model_;
  TofParams params_;
  double range_ = 5.0;
  double noise_k_ = 0;
  std::vector<Eigen::Vector3f> centre_;  ///< per pixel
  std::vector<Eigen::Vector3f> sub_;     ///< per pixel × supersample²
  std::vector<float> vignetting_;        ///< per sub-ray cos^p(α)
  std::vector<float> fpn_;               ///< per pixel, metres (empty when off)
};

/** \brief CCD model: one (or supersample²) ray per pixel through the distorted lens, albedo from the
 * material, Lambert shading with ambient + one directional light, exposure gain, gamma encoding through a
 * table, and Gaussian sensor noise (4096 normal quantiles indexed by a per-pixel hash); 8-bit BGR output. A ray that meets nothing is black. */
class ColorSensor {
 public:
  ColorSensor() = default;
  ColorSensor(const CameraModel& model, const ColorParams& params);
  const CameraModel& model() const { return model_; }
  /// Renders rows [row_begin, row_end) into `out` (CV_8UC3, allocated by the caller at the model's size).
  void render(const SceneGeometry& geometry, const std::vector<SceneObject>& objects,
              const Eigen::Isometry3f& cam_to_world, const Light& light, std::uint64_t seed, int frame,
              std::uint64_t stream, cv::Mat& out, int row_begin, int row_end) const;
  /// Unit ray (camera frame) through pixel (u, v) — the inverse of the lens model; false outside its range.
  bool rayThrough(float u, float v, Eigen::Vector3f& dir) const;
  /// Shading of a hit as render() does it, before noise: linear RGB.
  static Eigen::Vector3f shade(const Hit& hit, const Material& m, const Light& light, const Eigen::Vector3f& ray_dir);

 private:
  CameraModel model_;
  ColorParams params_;
  std::vector<Eigen::Vector3f> rays_;  ///< per pixel × supersample²
  std::vector<std::uint8_t> gamma_lut_;
  /// Per tile of kTile × kTile pixels (row-major): a cone (camera frame) holding all its rays, as
  /// axis x, y, z, cos and sin of the half-angle (padded); half-angle < 0 (cos > 1) for a tile without rays.
  std::vector<double> tile_cones_;
  int tiles_x_ = 0, tiles_y_ = 0;
};

}  // namespace sim
}  // namespace tricam
