// tricam — virtual rig: the CCD model (see sensors.h and ColorParams).
#include <tricam/sim/sensors.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "random.h"

namespace tricam {
namespace sim {

namespace {
constexpr int kLutSize = 4096;  // linear intensity [0, 1] in 4096 steps → 8-bit gamma-encoded
}

ColorSensor::ColorSensor(const CameraModel& model, const ColorParams& params) : model_(model), params_(params) {
  const int w = model.width, h = model.height, n = params.supersample;
  rays_.resize(static_cast<std::size_t>(w) * h * n * n);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      for (int sy = 0; sy < n; ++sy) {
        for (int sx = 0; sx < n; ++sx) {
          Eigen::Vector3f d;
          if (!rayThrough(static_cast<float>(c + (sx + 0.5) / n - 0.5), static_cast<float>(r + (sy + 0.5) / n - 0.5), d))
            d = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
          rays_[((static_cast<std::size_t>(r) * w + c) * n + sy) * n + sx] = d;
        }
      }
    }
  }
  gamma_lut_.resize(kLutSize + 1);
  for (int i = 0; i <= kLutSize; ++i)
    gamma_lut_[i] = static_cast<std::uint8_t>(std::lround(255.0 * std::pow(static_cast<double>(i) / kLutSize, 1.0 / params.gamma)));
}

bool ColorSensor::rayThrough(float u, float v, Eigen::Vector3f& dir) const {
  double x = 0, y = 0;
  if (!model_.pixelToNormalized(u, v, x, y)) return false;
  dir = Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), 1.f).normalized();
  return true;
}

Eigen::Vector3f ColorSensor::shade(const Hit& hit, const Material& m, const Light& light, const Eigen::Vector3f& ray_dir) {
  (void)ray_dir;
  Eigen::Vector3f albedo;
  float nir = 0;
  m.sample(hit.uv, hit.primitive, albedo, nir);
  const float lambert = std::max(0.f, hit.normal.dot(light.direction));
  return albedo * (light.ambient + light.diffuse * lambert);
}

void ColorSensor::render(const SceneGeometry& geometry, const std::vector<SceneObject>& objects,
                         const Eigen::Isometry3f& cam_to_world, const Light& light, std::uint64_t seed, int frame,
                         std::uint64_t stream, cv::Mat& out, int row_begin, int row_end) const {
  const int w = model_.width, n = params_.supersample, nn = n * n;
  const Eigen::Matrix3f R = cam_to_world.linear();
  const float gain = static_cast<float>(params_.gain) / static_cast<float>(nn);
  const float sigma = static_cast<float>(params_.noise_sigma);
  const std::uint64_t noise_key = rnd::frameKey(seed, static_cast<std::uint64_t>(frame), 100 + stream);
  const float* normal_q = rnd::normalTable().q;
  Ray ray;
  ray.origin = cam_to_world.translation();
  Hit hit;
  const float inf = std::numeric_limits<float>::infinity();
  for (int r = row_begin; r < row_end; ++r) {
    std::uint8_t* row = out.ptr<std::uint8_t>(r);
    int hint = -1;  // the object the previous pixel of this row saw (reset per row: same result per thread split)
    for (int c = 0; c < w; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * w + c;
      Eigen::Vector3f lin = Eigen::Vector3f::Zero();
      for (int s = 0; s < nn; ++s) {
        const Eigen::Vector3f& d = rays_[i * nn + s];
        if (!std::isfinite(d.x())) continue;
        ray.dir = R * d;
        if (geometry.intersect(ray, hit, 1e-5f, inf, hint)) {
          lin += shade(hit, objects[hit.object].material, light, ray.dir);
          hint = hit.object;
        }
      }
      lin *= gain;
      const std::uint64_t pixel_key = rnd::at(noise_key, i);  // 3 × 12 bits: one normal draw per channel
      for (int ch = 0; ch < 3; ++ch) {
        const float v = std::clamp(lin[ch], 0.f, 1.f);
        float enc = gamma_lut_[static_cast<int>(v * kLutSize + 0.5f)];
        if (sigma > 0) enc += sigma * normal_q[(pixel_key >> (12 * ch)) & 4095];
        row[3 * c + (2 - ch)] = static_cast<std::uint8_t>(std::clamp(enc, 0.f, 255.f) + 0.5f);
      }
    }
  }
}

}  // namespace sim
}  // namespace tricam
