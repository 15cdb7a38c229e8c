// tricam — virtual rig: the scene description (objects, materials, motion, light, sensor parameters) and
// its file format.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <tricam/core/rig.h>
#include <tricam/sim/raycast.h>

namespace tricam {
namespace sim {

/** \brief A rectangular patch in a shape's uv space that overrides the base material there (a label, a logo,
 * a coloured stripe: what tells two look-alike products apart). `face` restricts it to one box face or
 * cylinder part (Hit::primitive), −1 = every face. */
struct Patch {
  Eigen::Vector2f uv_min = Eigen::Vector2f::Zero();
  Eigen::Vector2f uv_max = Eigen::Vector2f::Ones();
  int face = -1;
  Eigen::Vector3f color = Eigen::Vector3f::Ones();  ///< linear RGB in [0, 1]
  cv::Mat texture;                                  ///< CV_8UC3 BGR, or empty (then `color`)
  std::string texture_path;
  float nir = -1;  ///< near-infrared reflectivity inside the patch; < 0 = the material's
};

/** \brief Surface appearance. The visible albedo is `color`, or `texture` sampled at the hit's uv (scaled by
 * `uv_scale`, wrapped; u = 0 at the image's first column, v = 0 at its first row), or a checkerboard when `checker_cols` > 0 (uv split into cols × rows squares, square
 * (0, 0) dark; a white border of `checker_border` in uv units surrounds it). `nir` is the reflectivity at
 * the SR4000's 850 nm, which sets the ToF amplitude; the checker's dark squares use `checker_nir_dark`. */
struct Material {
  Eigen::Vector3f color{0.7f, 0.7f, 0.7f};
  cv::Mat texture;                 ///< CV_8UC3 BGR
  std::string texture_path;
  Eigen::Vector2f uv_scale{1.f, 1.f};
  float nir = 0.7f;
  int checker_cols = 0, checker_rows = 0;
  float checker_border = 0.f;
  Eigen::Vector3f checker_dark{0.05f, 0.05f, 0.05f};
  float checker_nir_dark = 0.08f;
  std::vector<Patch> patches;

  /// Albedo (linear RGB, [0, 1]) and NIR reflectivity at a hit (uv, face).
  void sample(const Eigen::Vector2f& uv, int face, Eigen::Vector3f& rgb, float& nir_out) const;
};

/** \brief Motion over frames. kTurntable: rotation about the world axis `axis` through `center`,
 * `deg_per_frame` (plus `start_deg`); kKeyframes: pose keyframes (frame index, pose), linearly
 * interpolated (slerp), held outside their range; kNone: static. */
struct Motion {
  enum class Type { kNone, kTurntable, kKeyframes };
  Type type = Type::kNone;
  Eigen::Vector3f axis = Eigen::Vector3f::UnitY();
  Eigen::Vector3f center = Eigen::Vector3f::Zero();
  float deg_per_frame = 0.f, start_deg = 0.f;
  std::vector<int> key_frames;
  std::vector<Eigen::Isometry3f> key_poses;
  /// The transform applied after the base pose at `frame` (kTurntable) or the pose itself (kKeyframes).
  Eigen::Isometry3f at(int frame, const Eigen::Isometry3f& base) const;
};

struct SceneObject {
  std::string name;
  Shape shape;          ///< shape.pose = the base pose (object → world)
  std::string mesh_path;
  Material material;
  Motion motion;
};

/** \brief SR4000 model parameters (defaults from the SR4000 notes; every one settable under `tof:`). */
struct TofParams {
  int supersample = 2;              ///< sub-pixel rays per axis (2 → 4 rays per pixel)
  double modulation_mhz = 30.0;     ///< non-ambiguous range L = 150 / f m
  double integration_ms = 10.0;
  /// Amplitude (raw units) of a white (nir 1) wall facing the camera at 1 m with 1 ms integration.
  /// 1590 makes a white wall at 1.3 m and 8.5 ms read ≈ 8000, as measured by Chiabrando et al.
  double amplitude_scale = 1590.0;
  double vignetting_power = 4.0;    ///< amplitude × cos^p of the ray's angle to the optical axis
  double saturation = 32764.0;      ///< amplitude above this saturates (amplitude bit 15, distance invalid)
  double amplitude_threshold = 20;  ///< distance reported as 0 (invalid) where the amplitude is below this
  bool noise = true;
  /// Shot-noise model σ_d = k √(A + B0) / A; k is set so that σ = `sigma_ref_m` at amplitude `amplitude_ref`.
  double sigma_ref_m = 0.004;
  double amplitude_ref = 3975.0;    ///< a white wall at 2 m, 10 ms, centre pixel
  double background = 500.0;        ///< B0: ambient plus dark offset (raw units)
  /// AM_DENOISE_ANF, the SR4000's 5 × 5 adaptive neighbourhood filter, which MESA suggests (and drivers
  /// set) by default: emulated as an amplitude- and range-weighted average (see TofSensor::finish).
  bool denoise = true;
  double fpn_sigma_m = 0.0;         ///< fixed-pattern offset per pixel (static for a seed); 0 = off
  double outlier_fraction = 0.0;    ///< fraction of pixels replaced by a random distance; 0 = off
  double multipath_gain = 0.0;      ///< one specular-direction bounce, scaled; 0 = off
  double mixed_depth_m = 0.02;      ///< ground truth: a pixel is "mixed" if its sub-rays' depths differ more
};

/** \brief CCD model parameters (under `ccd:`). */
struct ColorParams {
  int supersample = 1;          ///< rays per axis per pixel
  double noise_sigma = 1.5;     ///< Gaussian sensor noise, 8-bit units
  double gain = 1.0;            ///< exposure gain applied to the shaded linear colour
  double gamma = 2.2;           ///< output encoding: 255 · (linear)^(1/gamma)
};

struct Light {
  Eigen::Vector3f direction{0.3f, 0.8f, 0.5f};  ///< towards the light, world frame (normalized on load)
  float ambient = 0.35f;
  float diffuse = 0.75f;
};

/** \brief A virtual-rig scene. World frame = the ToF camera's optical frame at frame 0 (x right, y down,
 * z forward, metres) unless `rig_motion` moves the rig.
 *
 * File format: see data/scenes/README.md. Loading rejects unknown keys, missing textures or meshes,
 * degenerate meshes and non-finite numbers with a SceneError naming the file, the object and the field. */
struct Scene {
  std::string name;
  std::string source;  ///< file it was loaded from
  Rig rig;
  std::string rig_path;
  Motion rig_motion;   ///< the ToF pose in the world (kKeyframes), identity by default
  std::vector<SceneObject> objects;
  Light light;
  TofParams tof;
  ColorParams ccd;
  std::uint64_t seed = 1;
  int frames = 1;
  double fps = 30.0;

  static Scene load(const std::string& path);
};

class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace sim
}  // namespace tricam
