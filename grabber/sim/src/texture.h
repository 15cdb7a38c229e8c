// tricam — virtual rig, private: the 8-bit texture lookup shared by Material::sample and the CCD's inlined
// fast path (raw pointers, so that the per-pixel path makes no cv::Mat calls).
#pragma once
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

namespace tricam {
namespace sim {
namespace tex {

/// x − ⌊x⌋. Written out because std::floor is a library call on the x86-64 baseline (no SSE4.1 roundss),
/// and this runs for every textured sample.
inline float wrap01(float x) {
  float f = static_cast<float>(static_cast<int>(x));
  if (f > x) f -= 1.f;
  const float w = x - f;
  return w < 1.f ? w : 0.f;
}

/// Decode of an 8-bit texture value to linear intensity (a square: cheap and monotonic).
inline float decode8(float s) {
  const float lin = s * (1.f / 255.f);
  return lin * lin;
}

/// A CV_8UC3 BGR image by raw pointer.
struct View {
  const std::uint8_t* data = nullptr;
  std::size_t step = 0;
  int cols = 0, rows = 0;
};

/// Bilinear lookup in an 8-bit BGR texture with wrap-around; returns linear RGB in [0, 1]. The textures stay
/// 8-bit: a float copy would be four times the bytes in the cache.
inline Eigen::Vector3f sample(const View& tex, float u, float v) {
  const float x = wrap01(u) * tex.cols - 0.5f;  // in [−0.5, cols − 0.5)
  const float y = wrap01(v) * tex.rows - 0.5f;  // v = 0 at the image's first row
  const int x0 = static_cast<int>(x + 1.f) - 1, y0 = static_cast<int>(y + 1.f) - 1;  // floor, x > −1
  const float fx = x - x0, fy = y - y0;
  // Wrap-around neighbours without a modulo: x0 ∈ [−1, cols − 1].
  const int xa = x0 < 0 ? tex.cols - 1 : x0, xb = x0 + 1 >= tex.cols ? 0 : x0 + 1;
  const int ya = y0 < 0 ? tex.rows - 1 : y0, yb = y0 + 1 >= tex.rows ? 0 : y0 + 1;
  const float w00 = (1 - fx) * (1 - fy), w01 = fx * (1 - fy), w10 = (1 - fx) * fy, w11 = fx * fy;
  const std::uint8_t* ra = tex.data + tex.step * static_cast<std::size_t>(ya);
  const std::uint8_t* rb = tex.data + tex.step * static_cast<std::size_t>(yb);
  Eigen::Vector3f out;
  for (int c = 0; c < 3; ++c) {
    const float s = w00 * ra[3 * xa + c] + w01 * ra[3 * xb + c] + w10 * rb[3 * xa + c] + w11 * rb[3 * xb + c];
    out[2 - c] = decode8(s);  // BGR → RGB
  }
  return out;
}

}  // namespace tex
}  // namespace sim
}  // namespace tricam
