// A synthetic rig and scene with an analytic occlusion ground truth (no PCL here).
//
// Rig: ToF 176×144 pinhole fx = fy = 250 at the origin; two colour cameras 1024×768, fx = fy = 1100,
// identity R, "left" centred at x = −0.06 m (pose t = −C = (+0.06, 0, 0)) and "right" at x = +0.06 m.
// Scene: a back wall at z = 2 m and, in front of it, a box face at z = 1 m spanning x ∈ [−0.0595, 0.0595],
// y ∈ [−0.207, 0.207] (ToF columns 73..102, rows 20..123). A wall point is occluded in a camera when the
// segment from that camera's centre to the point crosses the box face: columns 103..109 in the left camera,
// 66..72 in the right one, in rows 20..123.
//
// Why ±0.0595: the ToF samples the box edge at x = ±0.058 (columns 73 and 102), so the true edge can lie
// anywhere in that pixel's footprint, [0.058, 0.062). With this rig the sampled edge's shadow ends exactly on
// a wall sample (the parallax difference 1100·0.06·(1/1 − 1/2) = 33 px is 7.5 samples of 4.4 px), column 110
// (65), which a detector may call either way. The edge is put inside the footprint short of its middle so that
// the analytic truth for that column is unambiguous (visible): 2·0.0595 + 0.06 = 0.179 < 0.18.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <tricam/core/mapping.h>
#include <tricam/core/rig.h>

namespace tricam_test {

constexpr double kWallZ = 2.0, kBoxZ = 1.0;
constexpr double kBoxX0 = -0.0595, kBoxX1 = 0.0595, kBoxY0 = -0.207, kBoxY1 = 0.207;
constexpr int kBoxCol0 = 73, kBoxCol1 = 102, kBoxRow0 = 20, kBoxRow1 = 123;

inline tricam::Rig syntheticRig() {
  tricam::Rig rig;
  rig.tof_name = "tof";
  rig.tof.width = 176;
  rig.tof.height = 144;
  rig.tof.fx = rig.tof.fy = 250;
  rig.tof.cx = 87.5;
  rig.tof.cy = 71.5;
  for (int c = 0; c < 2; ++c) {
    tricam::ColorCamera cam;
    cam.name = c == 0 ? "left" : "right";
    cam.model.width = 1024;
    cam.model.height = 768;
    cam.model.fx = cam.model.fy = 1100;
    cam.model.cx = 511.5;
    cam.model.cy = 383.5;
    cam.pose.t = {c == 0 ? 0.06 : -0.06, 0.0, 0.0};  // t = −C
    rig.cameras.push_back(cam);
  }
  return rig;
}

struct Scene {
  tricam::Rig rig = syntheticRig();
  int width = 176, height = 144;
  std::vector<float> x, y, z;                 // planar ToF-frame points
  std::vector<std::uint8_t> valid;            // 1 = a real 3-D point
  std::vector<std::uint8_t> on_box;           // 1 = the point lies on the box face
  std::vector<std::uint8_t> gt_occluded[2];   // analytic ground truth per colour camera
  std::vector<std::uint8_t> images[2];        // left solid red, right solid blue (BGR in memory)

  std::size_t size() const { return static_cast<std::size_t>(width) * height; }
  std::size_t index(int row, int col) const { return static_cast<std::size_t>(row) * width + col; }

  tricam::XyzView view() const { return tricam::planarXyz(x.data(), y.data(), z.data(), width, height); }
  tricam::ImageView image(int c) const {
    tricam::ImageView im;
    im.data = images[c].data();
    im.width = 1024;
    im.height = 768;
    im.channels = 3;
    im.step = 1024 * 3;
    return im;
  }
  std::vector<tricam::ImageView> imageViews() const { return {image(0), image(1)}; }
};

/// Pixels with no valid depth: NaN at (0, 0) and (50, 20..22), zero at (100, 150).
inline bool isInvalidPixel(int row, int col) {
  return (row == 0 && col == 0) || (row == 50 && col >= 20 && col <= 22) || (row == 100 && col == 150);
}

inline Scene makeScene() {
  Scene s;
  const std::size_t n = s.size();
  s.x.resize(n);
  s.y.resize(n);
  s.z.resize(n);
  s.valid.assign(n, 1);
  s.on_box.assign(n, 0);
  s.gt_occluded[0].assign(n, 0);
  s.gt_occluded[1].assign(n, 0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int r = 0; r < s.height; ++r)
    for (int c = 0; c < s.width; ++c) {
      const std::size_t i = s.index(r, c);
      const double dx = (c - s.rig.tof.cx) / s.rig.tof.fx, dy = (r - s.rig.tof.cy) / s.rig.tof.fy;
      const bool box = dx * kBoxZ >= kBoxX0 && dx * kBoxZ <= kBoxX1 && dy * kBoxZ >= kBoxY0 && dy * kBoxZ <= kBoxY1;
      const double zz = box ? kBoxZ : kWallZ;
      double P[3] = {dx * zz, dy * zz, zz};
      if (isInvalidPixel(r, c)) {
        s.valid[i] = 0;
        const double v = (r == 100) ? 0.0 : nan;
        P[0] = P[1] = P[2] = v;
      }
      s.x[i] = static_cast<float>(P[0]);
      s.y[i] = static_cast<float>(P[1]);
      s.z[i] = static_cast<float>(P[2]);
      s.on_box[i] = box && s.valid[i];
      if (box || !s.valid[i]) continue;
      for (int cam = 0; cam < 2; ++cam) {
        const auto C = s.rig.cameras[cam].pose.targetOriginInSource();
        const double t = (kBoxZ - C[2]) / (P[2] - C[2]);  // where the segment C→P crosses z = 1
        const double X = C[0] + t * (P[0] - C[0]), Y = C[1] + t * (P[1] - C[1]);
        s.gt_occluded[cam][i] = (t > 0 && t < 1 && X >= kBoxX0 && X <= kBoxX1 && Y >= kBoxY0 && Y <= kBoxY1);
      }
    }
  for (int cam = 0; cam < 2; ++cam) {
    s.images[cam].resize(1024 * 768 * 3);
    for (std::size_t p = 0; p < 1024 * 768; ++p) {
      s.images[cam][3 * p + 0] = cam == 1 ? 255 : 0;  // B
      s.images[cam][3 * p + 1] = 0;                   // G
      s.images[cam][3 * p + 2] = cam == 0 ? 255 : 0;  // R
    }
  }
  return s;
}

struct F1 {
  int tp = 0, fp = 0, fn = 0;
  double precision() const { return tp + fp ? double(tp) / (tp + fp) : 1.0; }
  double recall() const { return tp + fn ? double(tp) / (tp + fn) : 1.0; }
  double f1() const { return 2.0 * tp / (2.0 * tp + fp + fn); }
};

/// F1 of `predicted` (non-zero = occluded) against `truth`, over valid points.
inline F1 scoreOcclusion(const std::vector<std::uint8_t>& predicted, const std::vector<std::uint8_t>& truth,
                         const std::vector<std::uint8_t>& valid) {
  F1 f;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (!valid[i]) continue;
    const bool p = predicted[i] != 0, t = truth[i] != 0;
    f.tp += p && t;
    f.fp += p && !t;
    f.fn += !p && t;
  }
  return f;
}

}  // namespace tricam_test
