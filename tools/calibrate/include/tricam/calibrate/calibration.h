// tricam — checkerboard calibration of the rig (Zhang's method): corner detection, per-camera intrinsics,
// each camera's pose relative to a reference camera, an optional joint refinement and the ToF distance offset.
//
// Pure functions on images and corner lists: no file or console I/O (tricam-calibrate does that). Errors
// that the user can fix (board not found, too few views, image sizes that differ within a camera) throw
// CalibrationError with a message naming the camera and the files (the `labels` of CameraViews).
#pragma once

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <tricam/core/camera.h>
#include <tricam/core/rig.h>

namespace tricam::calib {

/** \brief A problem with the calibration input; the message names the camera and the files concerned. */
class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/** \brief A planar checkerboard.
 *
 * Board frame: origin at the first inner corner, x along a row of inner corners, y along a column, z = 0 on
 * the board (into the board seen from the front). Corner k sits at (k % cols, k / cols) · square, the order
 * of cv::findChessboardCorners. The square between corners 0, 1, cols and cols + 1 is the *dark* one: the
 * detector reverses the corner order when it finds it light, so that every camera numbers the corners of the
 * same physical board alike. That works when cols + rows is odd (e.g. 9×6). With cols + rows even (e.g. 8×6
 * inner corners, a 9×7-square board) a half turn maps the board onto itself, so a single image cannot fix the
 * numbering: the detector then puts corner 0 nearer the image's top-left corner, and calibrateRig makes the
 * numbering agree across cameras from the simultaneous views (alignHalfTurns). Square grids (cols = rows)
 * are rejected: a quarter turn maps them onto themselves.
 */
struct Board {
  cv::Size corners;    ///< inner corners, columns × rows (e.g. 9×6)
  double square = 0;   ///< side of one square, metres

  /// Throws CalibrationError unless cols, rows ≥ 2, cols ≠ rows and square > 0.
  void validate() const;
  /// Whether a half turn maps the board onto itself (cols + rows even): then the corner order of a view
  /// is only defined up to a reversal, which calibrateRig resolves across cameras.
  bool halfTurnSymmetric() const { return (corners.width + corners.height) % 2 == 0; }
  /// The board → camera pose change that reversing a view's corner order amounts to: a half turn about the
  /// board normal through the board centre (corner k ↔ corner N−1−k), x ↦ ((cols−1)s − x, (rows−1)s − y, 0).
  Pose halfTurn() const;
  /// Corner positions in the board frame, metres (z = 0), in detection order.
  std::vector<cv::Point3f> objectPoints() const;
};

/** \brief Parses a board given as "COLSxROWS" inner corners (e.g. "9x6") with the side of one square in
 * metres, and validates it. Throws CalibrationError quoting `corners` when it is not two whole numbers joined
 * by 'x' (or 'X'), or when Board::validate() rejects the board. */
Board parseBoard(const std::string& corners, double square);

/// One camera's image list as given on the command line: "NAME=GLOB".
struct ImageListSpec {
  std::string name, glob;
};
/// Parses "NAME=GLOB"; throws CalibrationError quoting `spec` when the name or the pattern is missing.
ImageListSpec parseImageListSpec(const std::string& spec);

/// Corners of one image, pixels (OpenCV convention: the centre of pixel (0, 0) is at (0, 0)).
using Corners = std::vector<cv::Point2f>;

/** \brief Corner detection settings. */
struct DetectionOptions {
  /// Images whose larger side is below this (pixels) are upsampled before detection (the 176×144 ToF
  /// amplitude image); corners are refined on the upsampled image and scaled back.
  int upsample_below = 400;
  int upsample_factor = 4;   ///< with INTER_CUBIC
  /// kAuto: cv::findChessboardCornersSB first on upsampled images, else cv::findChessboardCorners +
  /// cornerSubPix first; either way the other one when the first fails. kClassic / kSectorBased: only that one.
  enum class Method { kAuto, kClassic, kSectorBased } method = Method::kAuto;
};

/** \brief Finds the board's inner corners in one 8-bit image (grey or BGR), refined to subpixel.
 *
 * Classic detector (adaptive threshold, normalised image) then cornerSubPix with a window sized from the
 * corner spacing, or the sector-based detector (see DetectionOptions::Method). The corner order is
 * normalised (see Board).
 * \return the corners in original-image pixels, or nullopt if the board was not found. */
std::optional<Corners> detectCorners(const cv::Mat& image, const Board& board, const DetectionOptions& opts = {});

/** \brief The SR4000's raw amplitude image as an 8-bit image for corner detection.
 *
 * `raw`: CV_16U, value = (raw & 0x7FFF) >> 2, bit 15 = saturated (saturated pixels become white). With a
 * `distance` image (CV_32F, metres, same size; ≤ 0 or non-finite = unknown) the amplitude is first multiplied
 * by distance², as the SR4000's AM_CONV_GRAY does, which evens out the 1/d² fall-off. The result is scaled so
 * that the `percentile` of the valid (non-zero) pixels maps to 255, and clipped. */
cv::Mat tofAmplitudeImage(const cv::Mat& raw, const cv::Mat& distance = {}, double percentile = 0.99);

/** \brief Everything one camera saw: per view (index = capture index, simultaneous across cameras) a label
 * for messages (the file name), the image size and the detected corners (nullopt: board not found). */
struct CameraViews {
  std::string name;
  std::vector<std::string> labels;
  std::vector<cv::Size> sizes;
  std::vector<std::optional<Corners>> corners;

  std::size_t size() const { return labels.size(); }
  /// Throws CalibrationError if the three vectors differ in length or the image sizes differ (naming a
  /// file of each size); returns the common image size.
  cv::Size imageSize() const;
};

/// A view left out of a calibration, and why ("board not found", "outlier: RMS 2.1 px > 3 × median 0.3 px").
struct DroppedView {
  std::size_t view = 0;
  std::string reason;
};

/** \brief Settings of the per-camera (intrinsic) calibration. */
struct IntrinsicsOptions {
  /// Views with a reprojection RMS above outlier_factor × median are dropped (worst first, one at a time,
  /// recalibrating in between); never below outlier_floor pixels, and never below min_views views.
  double outlier_factor = 3.0;
  double outlier_floor = 0.1;  ///< px; keeps noise-free synthetic data from losing views
  std::size_t min_views = 3;
  /// k3: kAuto estimates it only when that lowers the RMS by more than k3_min_gain (relative) over k3 = 0 —
  /// with a small field of view (the SR4000) a free k3 barely changes the fit but trades off against k2 and
  /// makes the distortion map blow up in image corners the board did not reach. kFree / kZero force it.
  enum class K3 { kAuto, kFree, kZero } k3 = K3::kAuto;
  double k3_min_gain = 0.02;
  /// Tangential distortion p1, p2 (default kFree): kAuto estimates them only when that lowers the RMS
  /// (k3 = 0) by more than tangential_min_gain over p1 = p2 = 0. On boards that stay near the image centre
  /// free p1, p2 trade off against the principal point; but fixing small true p1, p2 (virtual rig: 5e-4)
  /// at 0 biases it as much, and the RMS gain does not tell the two apart (< 1 % either way).
  enum class Tangential { kAuto, kFree, kZero } tangential = Tangential::kFree;
  double tangential_min_gain = 0.02;
};

/** \brief Result of calibrating one camera on its own. */
struct CameraCalibration {
  std::string name;
  CameraModel model;                ///< k1 k2 p1 p2 k3
  double rms = 0;                   ///< px, over the views used
  std::vector<std::size_t> views;   ///< the views used (indices into CameraViews)
  std::vector<double> view_rms;     ///< px, per used view
  std::vector<Pose> board_poses;    ///< board → camera, per used view (x_cam = R x_board + t, metres)
  std::vector<DroppedView> dropped; ///< board not found, or outlier
  bool k3_free = false;             ///< whether k3 was estimated (else fixed at 0)
  double rms_k3_zero = 0;           ///< px, the RMS with k3 = 0 (for the report)
  bool tangential_free = true;      ///< whether p1, p2 were estimated (else fixed at 0)
  double rms_tangential_zero = 0;   ///< px, the RMS with p1 = p2 = k3 = 0 (for the report)
  /// Half-turn-symmetric boards only (see Board): the views whose detected corner order alignHalfTurns
  /// reversed so that it agrees with the reference camera's (their board_poses are already turned).
  std::vector<std::size_t> half_turned;

  /// Board pose of view `view`, or nullptr if the view was not used.
  const Pose* boardPose(std::size_t view) const;
};

/** \brief Zhang calibration of one camera (cv::calibrateCamera, k1 k2 p1 p2 k3): first with k3 fixed at 0,
 * then (see IntrinsicsOptions::k3) with all five coefficients from that start.
 * Throws CalibrationError naming the files if the board was found nowhere or fewer than min_views are left. */
CameraCalibration calibrateIntrinsics(const CameraViews& views, const Board& board, const IntrinsicsOptions& opts = {});

/// The corners of `view` as the calibration uses them: reversed when the view is in `cal.half_turned`.
Corners viewCorners(const CameraViews& views, const CameraCalibration& cal, std::size_t view);

/** \brief For a half-turn-symmetric board (Board::halfTurnSymmetric; a no-op otherwise): makes every camera's
 * corner numbering agree with the reference camera's, view by view, so that simultaneous views share one
 * board frame.
 *
 * A camera's pose relative to the reference follows from each view both cameras used, once as detected and
 * once with the camera's corners reversed (board pose ∘ Board::halfTurn()); the two differ by a half turn
 * about the board normal. The relative rotation that the most views agree with (within 3°) is taken as the
 * truth and each view gets the order closer to it. Views the reference did not use are aligned with the
 * first already aligned camera that used them. Records the reversed views in `CameraCalibration::half_turned`
 * and turns their board poses. Cameras sharing no view with the reference are left as they are. */
void alignHalfTurns(std::vector<CameraCalibration>& cals, std::size_t reference, const Board& board);

/** \brief Pose of one camera relative to the reference camera and the stereo errors of the pair. */
struct PairCalibration {
  std::string reference, camera;
  Pose pose;                         ///< reference → camera: x_cam = R x_ref + t (metres)
  double rms = 0;                    ///< px: stereo reprojection RMS over both cameras' corners
  /// px: per corner, the distance to the epipolar line of its partner in the other image plus the same the
  /// other way round, averaged over corners, on undistorted corners — the number OpenCV's stereo_calib
  /// sample prints as "average epipolar err". The mean one-way distance is half of it.
  double epipolar_error = 0;
  std::vector<std::size_t> views;    ///< views where both cameras' corners were used
  std::vector<double> view_rms;      ///< px, per view (both cameras)
  std::vector<DroppedView> skipped;  ///< views one of the two cameras could not contribute, and why
};

/** \brief cv::stereoCalibrate with CALIB_FIX_INTRINSIC over the views both cameras used for their intrinsics.
 * Throws CalibrationError naming both cameras if they share fewer than `min_views` views. */
PairCalibration calibratePair(const CameraViews& ref_views, const CameraCalibration& ref, const CameraViews& cam_views,
                              const CameraCalibration& cam, const Board& board, std::size_t min_views = 3);

/** \brief Mean epipolar error (see PairCalibration::epipolar_error) of corresponding corners in two cameras.
 * Corners are undistorted to the pinhole image of each camera; F = K_b⁻ᵀ [t]ₓ R K_a⁻¹ with a_to_b = (R, t). */
double epipolarError(const CameraModel& a, const CameraModel& b, const Pose& a_to_b, const std::vector<Corners>& pa,
                     const std::vector<Corners>& pb);

/** \brief Reprojection RMS (px) of corners given a model and board → camera poses, one per view. */
double reprojectionRms(const CameraModel& model, const Board& board, const std::vector<Pose>& board_poses,
                       const std::vector<Corners>& corners);

/** \brief Settings of calibrateRig. */
struct RigOptions {
  IntrinsicsOptions intrinsics;
  std::size_t min_pair_views = 3;
  /// Joint refinement: a bundle adjustment over every camera's intrinsics, every camera's pose w.r.t. the
  /// reference and every view's board pose, minimising all cameras' reprojection errors together (for two
  /// cameras the problem cv::stereoCalibrate solves without CALIB_FIX_INTRINSIC).
  bool joint = false;
};

/** \brief The whole rig: per-camera results, per-pair results (one per non-reference camera, in the order
 * of `cameras`) and the rig (the reference camera as `rig.tof`, the others as `rig.cameras`). */
struct RigCalibration {
  std::vector<CameraCalibration> cameras;  ///< same order as the input
  std::size_t reference = 0;
  std::vector<PairCalibration> pairs;
  bool joint = false;
  double joint_rms = 0;                    ///< px, over all cameras' corners (joint only)
  std::vector<double> camera_joint_rms;    ///< px, per camera after the joint refinement (joint only)
  Rig rig;
};

/** \brief Calibrates every camera, then (half-turn-symmetric boards) aligns their corner numbering
 * (alignHalfTurns), then each camera relative to `reference` (then optionally jointly).
 * Needs at least two cameras with the same number of views. */
RigCalibration calibrateRig(const std::vector<CameraViews>& cameras, std::size_t reference, const Board& board,
                            const RigOptions& opts = {});

/** \brief Joint refinement (bundle adjustment, Levenberg–Marquardt) of an existing rig calibration in place
 * (`cameras`: the views calibrateRig was given; corners are taken through viewCorners):
 * intrinsics (fx fy cx cy k1 k2 p1 p2, and k3 where the camera's calibration estimated it) of every camera, poses of the non-reference cameras and one board
 * pose per view seen by any camera used. Updates `cal.cameras[i].model`, `cal.pairs` (pose, rms,
 * epipolar_error, view_rms), `cal.joint_rms`, `cal.camera_joint_rms` and `cal.rig`. */
void refineJointly(RigCalibration& cal, const std::vector<CameraViews>& cameras, const Board& board);

/** \brief Result of the ToF distance-offset fit: measured = true + offset. */
struct DistanceOffsetFit {
  double offset = 0;        ///< metres (median of measured − true radial distance)
  double residual_rms = 0;  ///< metres, after removing the offset
  std::size_t pixels = 0;   ///< pixels used
};

/** \brief Fits a constant offset of the ToF radial distance against the board planes.
 *
 * For each view with a distance image (CV_32F, radial distance along the pixel's ray in metres; ≤ 0 or
 * non-finite = invalid) and the board pose in the ToF frame (from the ToF's own calibration, e.g.
 * CameraCalibration::boardPose), every pixel whose ray meets the board inside the rectangle of inner corners
 * (edge pixels, which mix board and background, are excluded) contributes measured − true distance.
 * Views are matched by index; a view with an empty image or no pose is skipped.
 * Throws CalibrationError if no pixel could be used. */
DistanceOffsetFit fitTofDistanceOffset(const CameraModel& tof, const Board& board, const std::vector<cv::Mat>& distance,
                                       const std::vector<const Pose*>& board_to_tof);

/// Pose from an OpenCV rotation (3×3 or Rodrigues 3×1) and translation (3×1), any float type.
Pose poseFromCv(const cv::Mat& rotation, const cv::Mat& t);
/// 3×3 intrinsic matrix and 1×5 distortion of a model.
cv::Matx33d cameraMatrix(const CameraModel& m);
cv::Mat distortion(const CameraModel& m);

}  // namespace tricam::calib
