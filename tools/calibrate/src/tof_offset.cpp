// Constant ToF distance offset against the board planes.
#include <tricam/calibrate/calibration.h>

#include <algorithm>
#include <cmath>

namespace tricam::calib {

DistanceOffsetFit fitTofDistanceOffset(const CameraModel& tof, const Board& board, const std::vector<cv::Mat>& distance,
                                       const std::vector<const Pose*>& board_to_tof) {
  board.validate();
  const double xmax = (board.corners.width - 1) * board.square, ymax = (board.corners.height - 1) * board.square;
  std::vector<double> residuals;
  for (std::size_t v = 0; v < distance.size() && v < board_to_tof.size(); ++v) {
    const cv::Mat& d = distance[v];
    const Pose* pose = board_to_tof[v];
    if (d.empty() || pose == nullptr) continue;
    if (d.type() != CV_32FC1 || d.cols != tof.width || d.rows != tof.height)
      throw CalibrationError("ToF distance image " + std::to_string(v) + ": expected " + std::to_string(tof.width) +
                             "x" + std::to_string(tof.height) + " CV_32F (metres)");
    // Board plane in the ToF frame: normal n = third column of R, through t.
    const cv::Vec3d n(pose->R[2], pose->R[5], pose->R[8]), t(pose->t.data());
    const Pose inv = pose->inverse();
    for (int r = 0; r < d.rows; ++r)
      for (int c = 0; c < d.cols; ++c) {
        const float measured = d.at<float>(r, c);
        if (!(measured > 0) || !std::isfinite(measured)) continue;
        double x, y;
        if (!tof.pixelToNormalized(c, r, x, y)) continue;
        const cv::Vec3d ray = cv::normalize(cv::Vec3d(x, y, 1.0));
        const double denom = n.dot(ray);
        if (std::abs(denom) < 1e-9) continue;
        const double s = n.dot(t) / denom;  // radial distance to the plane along the ray
        if (!(s > 0)) continue;
        const double p[3] = {s * ray[0], s * ray[1], s * ray[2]};
        double b[3];
        inv.apply(p, b);
        if (b[0] < 0 || b[0] > xmax || b[1] < 0 || b[1] > ymax) continue;  // only inside the inner corners
        residuals.push_back(measured - s);
      }
  }
  if (residuals.empty())
    throw CalibrationError("ToF distance offset: no valid distance pixel falls on a board (check the distance images "
                           "and that the ToF calibration used those views)");
  DistanceOffsetFit fit;
  fit.pixels = residuals.size();
  std::vector<double> sorted = residuals;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  fit.offset = sorted[sorted.size() / 2];
  double ss = 0;
  for (double r : residuals) ss += (r - fit.offset) * (r - fit.offset);
  fit.residual_rms = std::sqrt(ss / static_cast<double>(residuals.size()));
  return fit;
}

}  // namespace tricam::calib
