// tricam — the rig: one ToF camera plus N ≥ 1 colour cameras posed in the ToF frame.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <tricam/core/camera.h>

namespace tricam {

/** \brief Configuration error: the message names the file and the field and says what was expected. */
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/** \brief A colour camera of the rig. `pose` maps ToF-frame points into this camera: x_c = R x_tof + t. */
struct ColorCamera {
  std::string name;
  CameraModel model;
  Pose pose;
};

/** \brief One ToF camera plus one or more colour cameras.
 *
 * YAML layout (OpenCV FileStorage; `tricam-calibrate` writes it, the grabber reads it):
 * \code
 * %YAML:1.0
 * ---
 * tof:
 *    name: tof
 *    width: 176
 *    height: 144
 *    fx: 250.
 *    fy: 250.
 *    cx: 87.5
 *    cy: 71.5
 *    distortion: [ -0.85, 0.6, 0., 0., 0. ]   # k1 k2 p1 p2 k3 (optional, default 0)
 * cameras:
 *    - name: left
 *      width: 1024
 *      height: 768
 *      fx: 1100.
 *      ...
 *      R: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]  # row-major, ToF → camera; or rvec: [ rx, ry, rz ]
 *      t: [ 0.06, 0., 0. ]                         # metres
 * \endcode
 * The first line, OpenCV's "%YAML:1.0", may be left out (load() then supplies it), so plain YAML written by hand or
 * by other tools loads as well; a syntax error is reported with the file's line number.
 * Instead of R/rvec and t a camera may give its extrinsics with respect to a calibration board,
 * `board_R` (or `board_rvec`) and `board_t`, when the ToF entry gives them too; the pose in the ToF frame
 * is then derived with paper eq. 2 (Pose::fromBoardExtrinsics).
 */
struct Rig {
  std::string tof_name = "tof";
  CameraModel tof;
  std::vector<ColorCamera> cameras;

  /// Throws ConfigError naming `source` (a file name or a label) and the field that is wrong.
  void validate(const std::string& source = "rig") const;

  /// Index of the camera with this name, or −1.
  int findCamera(const std::string& name) const;

  static Rig load(const std::string& path);
  void save(const std::string& path) const;
};

/// The largest image side (pixels) a camera model may have.
constexpr int kMaxImageSide = 16384;

/// Validates one camera model; `field` is the prefix used in messages (e.g. "rig.yaml: cameras[0]").
void validateCameraModel(const CameraModel& m, const std::string& field);
/// Validates that R is orthonormal with det +1 and that R and t are finite.
void validatePose(const Pose& p, const std::string& field);

}  // namespace tricam
