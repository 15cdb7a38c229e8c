// Checkerboard corner detection: upsampling of small images, subpixel refinement, a canonical corner order.
#include <tricam/calibrate/calibration.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace tricam::calib {

void Board::validate() const {
  const int c = corners.width, r = corners.height;
  if (c < 2 || r < 2)
    throw CalibrationError("board: expected at least 2×2 inner corners, got " + std::to_string(c) + "x" +
                           std::to_string(r));
  if (c == r)
    throw CalibrationError("board " + std::to_string(c) + "x" + std::to_string(r) +
                           ": the corner numbering is ambiguous (a quarter turn maps a square grid onto itself); "
                           "use a board with different inner-corner counts, e.g. 9x6 or 8x6");
  if (!(square > 0) || !std::isfinite(square))
    throw CalibrationError("board: expected a positive square size in metres, got " + std::to_string(square));
}

Board parseBoard(const std::string& corners, double square) {
  int c = 0, r = 0;
  char x = 0, rest = 0;
  if (corners.size() > 32 || std::sscanf(corners.c_str(), "%6d%c%6d%c", &c, &x, &r, &rest) != 3 ||
      (x != 'x' && x != 'X'))
    throw CalibrationError("board: expected COLSxROWS inner corners such as 9x6, got '" + corners + "'");
  if (c > 1000 || r > 1000)
    throw CalibrationError("board " + corners + ": expected at most 1000 inner corners a side");
  const Board board{cv::Size(c, r), square};
  board.validate();
  return board;
}

ImageListSpec parseImageListSpec(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
    throw CalibrationError("expected NAME=GLOB, got '" + spec + "'");
  return {spec.substr(0, eq), spec.substr(eq + 1)};
}

Pose Board::halfTurn() const {
  Pose p;
  p.R = {-1, 0, 0, 0, -1, 0, 0, 0, 1};
  p.t = {(corners.width - 1) * square, (corners.height - 1) * square, 0};
  return p;
}

std::vector<cv::Point3f> Board::objectPoints() const {
  std::vector<cv::Point3f> pts;
  pts.reserve(static_cast<std::size_t>(corners.area()));
  for (int j = 0; j < corners.height; ++j)
    for (int i = 0; i < corners.width; ++i)
      pts.emplace_back(static_cast<float>(i * square), static_cast<float>(j * square), 0.f);
  return pts;
}

namespace {

cv::Mat toGrey8(const cv::Mat& image) {
  if (image.empty()) throw CalibrationError("detectCorners: empty image");
  if (image.depth() != CV_8U) throw CalibrationError("detectCorners: expected an 8-bit image");
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return grey;
}

/// Smallest distance between neighbouring corners along rows and columns (pixels).
double cornerSpacing(const Corners& c, cv::Size pattern) {
  double best = 1e30;
  for (int j = 0; j < pattern.height; ++j)
    for (int i = 0; i < pattern.width; ++i) {
      const cv::Point2f p = c[j * pattern.width + i];
      if (i + 1 < pattern.width) best = std::min(best, cv::norm(c[j * pattern.width + i + 1] - p));
      if (j + 1 < pattern.height) best = std::min(best, cv::norm(c[(j + 1) * pattern.width + i] - p));
    }
  return best;
}

void refineSubpixel(const cv::Mat& grey, Corners& c, cv::Size pattern, int scale) {
  // Half-window well inside half a square, so that the window never reaches a neighbouring corner.
  const int half = std::clamp(static_cast<int>(0.35 * cornerSpacing(c, pattern)), 2, 11 * scale);
  cv::cornerSubPix(grey, c, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 40, 1e-3));
}

/// Mean intensity around the centre of the square whose corners are a, b, c, d.
double squareMean(const cv::Mat& grey, cv::Point2f a, cv::Point2f b, cv::Point2f c, cv::Point2f d, double spacing) {
  const cv::Point2f centre = (a + b + c + d) * 0.25f;
  const int half = std::max(1, static_cast<int>(0.15 * spacing));
  cv::Mat patch;
  cv::getRectSubPix(grey, cv::Size(2 * half + 1, 2 * half + 1), centre, patch, CV_32F);
  return cv::mean(patch)[0];
}

/** Puts the corners into the canonical order of Board: (1) the board's x (along a row) and y (along a
 * column) axes form a right-handed pair in the image (u right, v down), as they do for a board seen from
 * the front with z pointing away from the camera — otherwise each row is reversed; (2) the square between
 * corners 0, 1, cols, cols + 1 is darker than its neighbour between 1, 2, cols + 1, cols + 2 — otherwise the
 * order is reversed (a half turn). A half-turn-symmetric board (cols + rows even) has no such square: there
 * (2) puts corner 0 nearer the image's top-left corner than corner N − 1, and calibrateRig resolves the
 * rest across cameras. */
void canonicalOrder(const cv::Mat& grey, Corners& c, cv::Size pattern) {
  const int w = pattern.width;
  const cv::Point2f ex = c[w - 1] - c[0], ey = c[c.size() - w] - c[0];
  if (ex.x * ey.y - ex.y * ey.x < 0)
    for (int j = 0; j < pattern.height; ++j) std::reverse(c.begin() + j * w, c.begin() + (j + 1) * w);
  if ((pattern.width + pattern.height) % 2 == 0) {
    if (c.front().x + c.front().y > c.back().x + c.back().y) std::reverse(c.begin(), c.end());
    return;
  }
  const double spacing = cornerSpacing(c, pattern);
  const double first = squareMean(grey, c[0], c[1], c[w], c[w + 1], spacing);
  const double next = squareMean(grey, c[1], c[2], c[w + 1], c[w + 2], spacing);
  if (first > next) std::reverse(c.begin(), c.end());
}

}  // namespace

cv::Mat tofAmplitudeImage(const cv::Mat& raw, const cv::Mat& distance, double percentile) {
  if (raw.empty() || raw.type() != CV_16UC1) throw CalibrationError("tofAmplitudeImage: expected a 16-bit raw amplitude image");
  if (!distance.empty() && (distance.type() != CV_32FC1 || distance.size() != raw.size()))
    throw CalibrationError("tofAmplitudeImage: the distance image must be CV_32F of the amplitude's size");
  cv::Mat value(raw.size(), CV_32F);
  cv::Mat saturated(raw.size(), CV_8U, cv::Scalar(0));
  std::vector<float> valid;
  valid.reserve(raw.total());
  for (int y = 0; y < raw.rows; ++y)
    for (int x = 0; x < raw.cols; ++x) {
      const std::uint16_t r = raw.at<std::uint16_t>(y, x);
      float v = static_cast<float>((r & 0x7FFF) >> 2);
      if (!distance.empty()) {
        const float d = distance.at<float>(y, x);
        v = std::isfinite(d) && d > 0 ? v * d * d : 0.f;
      }
      value.at<float>(y, x) = v;
      if (r & 0x8000) saturated.at<std::uint8_t>(y, x) = 1;
      else if (v > 0) valid.push_back(v);
    }
  float top = 1;
  if (!valid.empty()) {
    const std::size_t k = std::min(valid.size() - 1, static_cast<std::size_t>(percentile * static_cast<double>(valid.size())));
    std::nth_element(valid.begin(), valid.begin() + static_cast<std::ptrdiff_t>(k), valid.end());
    top = std::max(valid[k], 1e-6f);
  }
  cv::Mat out;
  value.convertTo(out, CV_8U, 255.0 / top);  // saturating
  out.setTo(255, saturated);
  return out;
}

std::optional<Corners> detectCorners(const cv::Mat& image, const Board& board, const DetectionOptions& opts) {
  const cv::Mat grey = toGrey8(image);
  const int scale =
      std::max(grey.cols, grey.rows) < opts.upsample_below ? std::max(1, opts.upsample_factor) : 1;
  cv::Mat work = grey;
  if (scale > 1) cv::resize(grey, work, cv::Size(), scale, scale, cv::INTER_CUBIC);

  // Sector-based first on upsampled (small) images, classic + cornerSubPix first on the others: on rendered
  // 176×144 boards the former is 2–4× more accurate, on OpenCV's 640×480 stereo sample the latter (Zhang RMS
  // 0.18 px against 0.25 px).
  const bool sb_first = opts.method == DetectionOptions::Method::kSectorBased ||
                        (opts.method == DetectionOptions::Method::kAuto && scale > 1);
  const bool classic_allowed = opts.method != DetectionOptions::Method::kSectorBased;
  const bool sb_allowed = opts.method != DetectionOptions::Method::kClassic;
  auto sectorBased = [&](Corners& out) {
    return cv::findChessboardCornersSB(work, board.corners, out,
                                       cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
  };
  auto classic = [&](Corners& out) {
    if (!cv::findChessboardCorners(work, board.corners, out, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
      return false;
    refineSubpixel(work, out, board.corners, scale);
    return true;
  };
  Corners c;
  bool found = sb_first && sectorBased(c);
  if (!found && classic_allowed) found = classic(c);
  if (!found && sb_allowed && !sb_first) found = sectorBased(c);
  if (!found || c.size() != static_cast<std::size_t>(board.corners.area())) return std::nullopt;
  canonicalOrder(work, c, board.corners);
  if (scale > 1) {
    // cv::resize puts the centre of destination pixel x at source (x + 0.5) / scale − 0.5.
    for (auto& p : c) p = (p + cv::Point2f(0.5f, 0.5f)) / static_cast<float>(scale) - cv::Point2f(0.5f, 0.5f);
  }
  return c;
}

}  // namespace tricam::calib
