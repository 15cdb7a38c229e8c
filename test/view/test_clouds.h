// Small, hand-checkable clouds for the tricam-view tests, written as PCD files.
#pragma once

#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <tricam/cloud/point_types.h>

namespace tricam::view::test {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// The default ToF model of tricam-view: 176 × 144, f = 250, c = (88, 72).
constexpr int kW = 176, kH = 144;
constexpr double kF = 250.0, kCx = 88.0, kCy = 72.0;

/// Masks of one validity category for a two-camera rig (camera 0 = left, 1 = right).
struct Masks {
  float visible, occluded, source;
};
inline Masks seenByAll() { return {3, 0, 1}; }
inline Masks seenBySome() { return {1, 0, 1}; }       // inside left only
inline Masks occludedLeft() { return {0, 1, 0}; }     // detected, not compensated
inline Masks occludedRight() { return {1, 2, 1}; }    // left colours it
inline Masks compensated() { return {2, 1, 2}; }      // occluded in left, coloured by right
inline Masks noColour() { return {0, 0, 0}; }         // outside both

/** \brief An organized 176 × 144 PointFused cloud: pixel (u, v) back-projected with the default ToF model at
 * depth z(u) = 1 + u / 176 m, so that the ToF view at 176 × 144 puts point (u, v) exactly on pixel (u, v).
 * Six vertical bands of 24 columns from u = 8 carry the six categories in order seen-by-all, seen-by-some,
 * occluded-left, occluded-right, compensated, no-colour; columns < 8 and ≥ 152 and rows < 8 or ≥ 136 are
 * invalid (NaN), as is the one-column gap at the start of each band. Colour: red for valid colour. */
inline int bandOf(int u) { return (u >= 8 && u < 152) ? (u - 8) / 24 : -1; }
inline bool validPixel(int u, int v) { return bandOf(u) >= 0 && (u - 8) % 24 != 0 && v >= 8 && v < 136; }
inline Masks masksOfBand(int band) {
  const Masks m[6] = {seenByAll(), seenBySome(), occludedLeft(), occludedRight(), compensated(), noColour()};
  return m[band];
}

inline pcl::PointCloud<PointFused> bandCloud() {
  pcl::PointCloud<PointFused> c(kW, kH);
  c.is_dense = false;
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      PointFused& p = c.at(u, v);
      p.amplitude = static_cast<float>(u);
      p.confidence = static_cast<float>(v);
      if (!validPixel(u, v)) {
        p.x = p.y = p.z = kNaN;
        p.rgba = 0;
        p.visible = p.occluded = p.source = 0;
        continue;
      }
      const double z = 1.0 + u / 176.0;
      p.x = static_cast<float>((u - kCx) / kF * z);
      p.y = static_cast<float>((v - kCy) / kF * z);
      p.z = static_cast<float>(z);
      const Masks m = masksOfBand(bandOf(u));
      p.visible = m.visible;
      p.occluded = m.occluded;
      p.source = m.source;
      p.rgba = m.source > 0 ? 0xffc81e1eu : 0u;  // (200, 30, 30), alpha 255; none: 0
    }
  return c;
}

/// A point at ToF pixel (u, v) and depth z (default model), with colour rgb (alpha 255).
inline pcl::PointXYZRGBA pointAtPixel(double u, double v, double z, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  pcl::PointXYZRGBA p;
  p.x = static_cast<float>((u - kCx) / kF * z);
  p.y = static_cast<float>((v - kCy) / kF * z);
  p.z = static_cast<float>(z);
  p.r = r;
  p.g = g;
  p.b = b;
  p.a = 255;
  return p;
}

inline void writeText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

/// A valid PCD header with zero points (PCL's writer refuses empty clouds).
inline void writeEmptyPcd(const std::string& path) {
  writeText(path,
            "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT 1\n"
            "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n");
}

}  // namespace tricam::view::test
