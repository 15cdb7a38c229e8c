// Camera models shared by the camera and mapping tests.
#pragma once

#include <tricam/core/camera.h>

namespace tricam_test {

inline tricam::CameraModel colourModel() {
  tricam::CameraModel m;
  m.width = 1024;
  m.height = 768;
  m.fx = 1100;
  m.fy = 1095;
  m.cx = 515.3;
  m.cy = 380.1;
  m.dist = {-0.21, 0.08, 0.0012, -0.0007, -0.015};
  return m;
}

// SR4000-like ToF model with strong barrel distortion. 1 + 3 k1 r² + 5 k2 r⁴ has no real root
// (discriminant 2.55² − 12 < 0), so the radial map is monotonic and the Gauss–Newton inverse converges.
inline tricam::CameraModel sr4000Model() {
  tricam::CameraModel m;
  m.width = 176;
  m.height = 144;
  m.fx = m.fy = 250;
  m.cx = 87.5;
  m.cy = 71.5;
  m.dist = {-0.85, 0.6, 0.0, 0.0, 0.0};
  return m;
}

}  // namespace tricam_test
