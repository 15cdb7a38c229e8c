// Synthetic calibration data: a known SR4000-like ToF camera (176×144, strong barrel distortion), a known
// 1024×768 colour camera at a known pose, board poses, projected corners and rendered board images.
#pragma once

#include <cmath>
#include <optional>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <tricam/calibrate/calibration.h>

namespace tricam::test {

inline CameraModel tofModel() {
  CameraModel m;
  m.width = 176;
  m.height = 144;
  m.fx = 250.3;
  m.fy = 251.1;
  m.cx = 88.6;
  m.cy = 71.2;
  m.dist = {-0.85, 0.5, 0.001, -0.0005, 0.0};
  return m;
}

inline CameraModel colourModel() {
  CameraModel m;
  m.width = 1024;
  m.height = 768;
  m.fx = 1100.0;
  m.fy = 1102.5;
  m.cx = 515.3;
  m.cy = 380.7;
  m.dist = {-0.12, 0.08, 0.0005, -0.0003, 0.0};
  return m;
}

/// ToF → colour: 6 cm to the side, slightly rotated.
inline Pose tofToColour() { return Pose::fromRvecTvec({0.01, -0.02, 0.005}, {0.06, 0.002, -0.005}); }

/// 9×6 inner corners, 4 cm squares: ≈ 10 px per square in the ToF image at 1 m.
inline calib::Board board() { return {cv::Size(9, 6), 0.04}; }

inline Pose rotXYZ(double ax, double ay, double az) {
  cv::Matx33d Rx(1, 0, 0, 0, std::cos(ax), -std::sin(ax), 0, std::sin(ax), std::cos(ax));
  cv::Matx33d Ry(std::cos(ay), 0, std::sin(ay), 0, 1, 0, -std::sin(ay), 0, std::cos(ay));
  cv::Matx33d Rz(std::cos(az), -std::sin(az), 0, std::sin(az), std::cos(az), 0, 0, 0, 1);
  const cv::Matx33d R = Rx * Ry * Rz;
  Pose p;
  for (int i = 0; i < 9; ++i) p.R[i] = R.val[i];
  return p;
}

/// Board → ToF: the board centre at (dx, dy, z) in the ToF frame, tilted by (ax, ay) and turned by az.
inline Pose boardPose(double ax, double ay, double az, double dx, double dy, double z, const calib::Board& b) {
  Pose p = rotXYZ(ax, ay, az);
  const double c[3] = {0.5 * (b.corners.width - 1) * b.square, 0.5 * (b.corners.height - 1) * b.square, 0};
  double rc[3];
  Pose rot = p;
  rot.t = {0, 0, 0};
  rot.apply(c, rc);
  p.t = {dx - rc[0], dy - rc[1], z - rc[2]};
  return p;
}

/// `n` board poses spread over tilts, turns, distances and a 3×3 grid of positions that takes the board into
/// every part of the ToF image, as a careful calibration would (deterministic).
inline std::vector<Pose> boardPoses(int n, const calib::Board& b) {
  std::vector<Pose> out;
  for (int k = 0; k < n; ++k) {
    const int ix = k % 3 - 1, iy = (k / 3) % 3 - 1;
    const double ax = 0.5 * std::sin(1.3 * k + 0.2), ay = 0.5 * std::cos(0.9 * k + 0.5);
    const double az = 0.12 * std::sin(2.1 * k);
    const double z = 1.05 + 0.1 * std::sin(0.7 * k);
    const double dx = 0.115 * ix + 0.01 * std::sin(1.7 * k), dy = 0.085 * iy + 0.01 * std::cos(1.1 * k);
    out.push_back(boardPose(ax, ay, az, dx, dy, z, b));
  }
  return out;
}

/// Projected corners of the board, or nullopt if any falls within `margin` px of the image border.
inline std::optional<calib::Corners> project(const CameraModel& m, const Pose& board_to_cam, const calib::Board& b,
                                             double margin = 3.0) {
  calib::Corners c;
  cv::projectPoints(b.objectPoints(), cv::Vec3d(board_to_cam.rvec().data()), cv::Vec3d(board_to_cam.t.data()),
                    calib::cameraMatrix(m), calib::distortion(m), c);
  for (const auto& p : c)
    if (p.x < margin || p.y < margin || p.x > m.width - 1 - margin || p.y > m.height - 1 - margin) return std::nullopt;
  return c;
}

inline void addNoise(calib::Corners& c, cv::RNG& rng, double sigma) {
  for (auto& p : c) {
    p.x += static_cast<float>(rng.gaussian(sigma));
    p.y += static_cast<float>(rng.gaussian(sigma));
  }
}

/** Renders the board (dark square between corners 0, 1, cols, cols + 1; one square of white margin around the
 * squares, grey background) through the camera model with 4×4 supersampling. */
inline cv::Mat renderBoard(const CameraModel& m, const Pose& board_to_cam, const calib::Board& b) {
  const Pose cam_to_board = board_to_cam.inverse();
  const double s = b.square, cols = b.corners.width, rows = b.corners.height;
  const double o[3] = {0, 0, 0};
  double eye[3];
  cam_to_board.apply(o, eye);  // camera centre in the board frame
  cv::Mat img(m.height, m.width, CV_8UC1);
  const int ss = 4;
  for (int v = 0; v < m.height; ++v)
    for (int u = 0; u < m.width; ++u) {
      double acc = 0;
      for (int j = 0; j < ss; ++j)
        for (int i = 0; i < ss; ++i) {
          double x, y;
          double value = 128;
          if (m.pixelToNormalized(u + (i + 0.5) / ss - 0.5, v + (j + 0.5) / ss - 0.5, x, y)) {
            const double ray_c[3] = {x, y, 1}, zero[3] = {0, 0, 0};
            double p1[3], p0[3];
            cam_to_board.apply(ray_c, p1);
            cam_to_board.apply(zero, p0);
            const double d[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
            if (std::abs(d[2]) > 1e-12) {
              const double t = -eye[2] / d[2];
              if (t > 0) {
                const double X = (eye[0] + t * d[0]) / s, Y = (eye[1] + t * d[1]) / s;
                if (X >= -1 && X < cols && Y >= -1 && Y < rows) {
                  const int ix = static_cast<int>(std::floor(X)) + 1, iy = static_cast<int>(std::floor(Y)) + 1;
                  value = (ix + iy) % 2 == 0 ? 25 : 230;
                } else if (X >= -2 && X < cols + 1 && Y >= -2 && Y < rows + 1) {
                  value = 230;  // white margin
                }
              }
            }
          }
          acc += value;
        }
      img.at<unsigned char>(v, u) = cv::saturate_cast<unsigned char>(acc / (ss * ss));
    }
  return img;
}

}  // namespace tricam::test
