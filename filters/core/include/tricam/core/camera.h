// tricam — camera model: pinhole with Brown–Conrady distortion.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace tricam {

/** \brief Intrinsics of one camera: pinhole plus Brown–Conrady distortion (OpenCV's k1 k2 p1 p2 k3 order).
 *
 * Pixel convention (OpenCV's): pixel (0, 0) has its centre at u = 0, v = 0; the image spans
 * u ∈ [−0.5, width − 0.5). A projection counts as inside the image when 0 ≤ u ≤ width − 1 and
 * 0 ≤ v ≤ height − 1, so that a bilinear sample never reads outside the image.
 */
struct CameraModel {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  /// k1, k2, p1, p2, k3.
  std::array<double, 5> dist{0, 0, 0, 0, 0};

  /// True when every distortion coefficient is zero.
  bool hasDistortion() const;

  /** \brief Applies distortion and intrinsics to a point on the normalized image plane (x = X/Z, y = Y/Z). */
  void normalizedToPixel(double x, double y, double& u, double& v) const;

  /** \brief Inverse of normalizedToPixel: Gauss–Newton on the distortion model, converges to < 1e-12 for
   * points inside the valid radius. Returns false if it did not converge. */
  bool pixelToNormalized(double u, double v, double& x, double& y) const;

  /** \brief Largest squared normalized radius r² up to which the distortion map is monotonic and which
   * still covers the image corners with a margin. Beyond it the polynomial folds back and a point far
   * outside the field of view could land inside the image: such points are treated as outside.
   * Computed from the coefficients; callers cache it (see Projector). */
  double maxValidRadius2() const;
};

/** \brief A rigid transform x_b = R x_a + t (row-major R). */
struct Pose {
  std::array<double, 9> R{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::array<double, 3> t{0, 0, 0};

  Pose inverse() const;
  /// (*this) ∘ other: first other, then this.
  Pose compose(const Pose& other) const;
  void apply(const double in[3], double out[3]) const;
  /// For x_b = R x_a + t: the origin of frame b expressed in frame a, −Rᵀt (a camera's centre in the ToF frame).
  std::array<double, 3> targetOriginInSource() const;

  /** \brief Relative pose between two cameras from their extrinsics w.r.t. a common board frame
   * (paper eq. 2): board→cam1 = (R1, t1), board→cam2 = (R2, t2) ⇒ cam1→cam2 = (R2 R1⁻¹, t2 − R2 R1⁻¹ t1). */
  static Pose fromBoardExtrinsics(const Pose& board_to_1, const Pose& board_to_2);
  /// Rodrigues rotation vector (radians) and translation.
  static Pose fromRvecTvec(const std::array<double, 3>& rvec, const std::array<double, 3>& tvec);
  std::array<double, 3> rvec() const;
};

}  // namespace tricam
