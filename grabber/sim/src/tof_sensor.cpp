// tricam — virtual rig: the SR4000 model (see sensors.h and TofParams).
#include <tricam/sim/sensors.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "random.h"

namespace tricam {
namespace sim {

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr double kTwoPi = 6.283185307179586;
constexpr int kAmplitudeMax = 8191;        // 13-bit amplitude value (raw = value << 2)
constexpr std::uint16_t kSaturatedDistance = 0xFFF8;
// Random streams (one per kind of draw, so that switching one effect on does not change the others).
enum Stream : std::uint64_t { kNoise = 1, kFpn = 2, kOutlier = 3, kOutlierValue = 4 };

Eigen::Vector3f unitRay(const CameraModel& m, double u, double v) {
  double x = 0, y = 0;
  if (!m.pixelToNormalized(u, v, x, y)) return Eigen::Vector3f::Constant(kNaN);
  return Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), 1.f).normalized();
}
}  // namespace

void TofFrame::resize(int w, int h) {
  TofImage::resize(w, h);
  const std::size_t n = size();
  work_distance.assign(n, kNaN);
  work_amplitude.assign(n, 0.f);
  work_coherence.assign(n, 0.f);
}

void TofTruth::resize(std::size_t n) {
  x.assign(n, kNaN);
  y.assign(n, kNaN);
  z.assign(n, kNaN);
  object.assign(n, -1);
  rgb.assign(n, 0);
  mixed.assign(n, 0);
}

TofSensor::TofSensor(const CameraModel& model, const TofParams& params)
    : model_(model), params_(params), range_(150.0 / params.modulation_mhz) {
  // σ = k √(A + B0) / A, fixed by σ(amplitude_ref) = sigma_ref_m.
  noise_k_ = params_.sigma_ref_m * params_.amplitude_ref / std::sqrt(params_.amplitude_ref + params_.background);
  const int w = model.width, h = model.height, n = params.supersample;
  centre_.resize(static_cast<std::size_t>(w) * h);
  sub_.resize(centre_.size() * n * n);
  vignetting_.resize(sub_.size());
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * w + c;
      centre_[i] = unitRay(model, c, r);
      for (int sy = 0; sy < n; ++sy) {
        for (int sx = 0; sx < n; ++sx) {
          const std::size_t k = i * n * n + sy * n + sx;
          sub_[k] = unitRay(model, c + (sx + 0.5) / n - 0.5, r + (sy + 0.5) / n - 0.5);
          vignetting_[k] = std::isfinite(sub_[k].z()) ? std::pow(sub_[k].z(), static_cast<float>(params.vignetting_power)) : 0.f;
        }
      }
    }
  }
  if (params_.fpn_sigma_m > 0) {
    fpn_.resize(centre_.size());
    // Static per seed of the *device*, not per frame: drawn with frame index 0 of a fixed stream.
    for (std::size_t i = 0; i < fpn_.size(); ++i)
      fpn_[i] = static_cast<float>(params_.fpn_sigma_m * rnd::normal(rnd::key(0x5E4000, 0, i, kFpn)));
  }
}

double TofSensor::sigma(double amplitude) const {
  if (!(amplitude > 0)) return std::numeric_limits<double>::infinity();
  return noise_k_ * std::sqrt(amplitude + params_.background) / amplitude;
}

void TofSensor::render(const SceneGeometry& geometry, const std::vector<SceneObject>& objects,
                       const Eigen::Isometry3f& tof_to_world, std::uint64_t seed, int frame, TofFrame& out,
                       TofTruth* truth, int row_begin, int row_end) const {
  const int w = model_.width, n = params_.supersample, nn = n * n;
  const Eigen::Matrix3f R = tof_to_world.linear();
  const Eigen::Vector3f origin = tof_to_world.translation();
  const float k_amp = static_cast<float>(params_.amplitude_scale * params_.integration_ms);
  const double phase_per_m = kTwoPi / range_;
  Hit hit;
  for (int r = row_begin; r < row_end; ++r) {
    for (int c = 0; c < w; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * w + c;
      double re = 0, im = 0, sum_amp = 0;
      float dmin = std::numeric_limits<float>::infinity(), dmax = 0;
      int first_object = -1, first_primitive = -1, hits = 0, misses = 0;
      bool several_faces = false;
      bool mixed = false;
      float hit_depth[64];  // the sub-rays' hit distances (supersample <= 8; more are not kept)
      int nhit = 0;
      for (int s = 0; s < nn; ++s) {
        const std::size_t k = i * nn + s;
        Ray ray;
        ray.origin = origin;
        ray.dir = R * sub_[k];
        if (!std::isfinite(ray.dir.x()) || !geometry.intersect(ray, hit)) {
          ++misses;
          continue;
        }
        if (hits++ == 0) {
          first_object = hit.object;
          first_primitive = hit.primitive;
        } else if (first_object != hit.object || first_primitive != hit.primitive) {
          several_faces = true;
        }
        dmin = std::min(dmin, hit.t);
        dmax = std::max(dmax, hit.t);
        if (nhit < 64) hit_depth[nhit++] = hit.t;
        Eigen::Vector3f albedo;
        float nir = 0;
        objects[hit.object].material.sample(hit.uv, hit.primitive, albedo, nir);
        const float cos_theta = std::abs(hit.normal.dot(ray.dir));
        const float a = k_amp * nir * cos_theta * vignetting_[k] / (hit.t * hit.t);
        double path = hit.t;
        re += a * std::cos(phase_per_m * path);
        im += a * std::sin(phase_per_m * path);
        sum_amp += a;
        if (params_.multipath_gain > 0) {
          // One bounce along the mirror direction: light that reaches the pixel's surface point via another
          // surface travels the longer path (r0 + r1 + r2) / 2 in distance terms.
          Ray bounce;
          bounce.dir = ray.dir - 2.f * ray.dir.dot(hit.normal) * hit.normal;
          bounce.origin = hit.point + 1e-4f * hit.normal;
          Hit h2;
          if (geometry.intersect(bounce, h2)) {
            Eigen::Vector3f alb2;
            float nir2 = 0;
            objects[h2.object].material.sample(h2.uv, h2.primitive, alb2, nir2);
            const float back = (h2.point - origin).norm();
            const float total = hit.t + h2.t + back;
            const float a2 = static_cast<float>(params_.multipath_gain) * k_amp * nir * nir2 *
                             std::abs(h2.normal.dot(bounce.dir)) * vignetting_[k] * 4.f / (total * total);
            const double p2 = 0.5 * total;
            re += a2 * std::cos(phase_per_m * p2);
            im += a2 * std::sin(phase_per_m * p2);
            sum_amp += a2;
          }
        }
      }
      // Mixed (a flying pixel): returns from different surfaces (objects, or faces of one object: a box edge, a
      // mesh folding over itself) more than mixed_depth_m apart, whose summed phase puts the point more than
      // mixed_depth_m from every one of them: on neither surface. A pixel whose returns are dominated by one
      // surface measures that surface; two surfaces at the same depth (an object standing on another) give
      // the right depth, and so does a pixel whose other rays meet nothing (they return no light). One face
      // seen at a grazing angle spreads in depth too, but it is one continuous surface.
      if (several_faces && dmax - dmin > params_.mixed_depth_m && (re != 0 || im != 0)) {
        double d0 = std::atan2(im, re) / phase_per_m;  // the noiseless measurement
        d0 = std::fmod(d0, range_);
        if (d0 < 0) d0 += range_;
        bool on_a_surface = false;
        for (int k = 0; k < nhit; ++k) on_a_surface = on_a_surface || std::abs(d0 - hit_depth[k]) <= params_.mixed_depth_m;
        mixed = !on_a_surface;
      }

      if (truth) {
        Ray ray;
        ray.origin = origin;
        ray.dir = R * centre_[i];
        truth->mixed[i] = mixed ? 1 : 0;
        if (std::isfinite(ray.dir.x()) && geometry.intersect(ray, hit)) {
          const Eigen::Vector3f p = centre_[i] * hit.t;
          truth->x[i] = p.x();
          truth->y[i] = p.y();
          truth->z[i] = p.z();
          truth->object[i] = hit.object;
          Eigen::Vector3f albedo;
          float nir = 0;
          objects[hit.object].material.sample(hit.uv, hit.primitive, albedo, nir);
          std::uint32_t rgb = 0xFF000000u;
          for (int ch = 0; ch < 3; ++ch) {
            const double v = 255.0 * std::pow(std::clamp(static_cast<double>(albedo[ch]), 0.0, 1.0), 1.0 / 2.2);
            rgb |= static_cast<std::uint32_t>(std::lround(v)) << (8 * (2 - ch));
          }
          truth->rgb[i] = rgb;
        } else {
          truth->x[i] = truth->y[i] = truth->z[i] = kNaN;
          truth->object[i] = -1;
          truth->rgb[i] = 0;
        }
      }

      const double amp = std::sqrt(re * re + im * im) / nn;
      out.work_distance[i] = kNaN;
      out.work_amplitude[i] = static_cast<float>(amp);
      out.work_coherence[i] = sum_amp > 0 ? static_cast<float>(std::sqrt(re * re + im * im) / sum_amp) : 0.f;
      if (!(amp > 0)) {
        out.amplitude[i] = 0;
        continue;
      }
      if (amp > params_.saturation) {
        out.amplitude[i] = static_cast<std::uint16_t>(0x8000 | (kAmplitudeMax << 2));
        continue;
      }
      const int amp_value = std::min(kAmplitudeMax, static_cast<int>(std::lround(amp)));
      out.amplitude[i] = static_cast<std::uint16_t>(amp_value << 2);
      if (amp < params_.amplitude_threshold) continue;
      double d = std::atan2(im, re) / phase_per_m;  // (−L/2, L/2]
      if (params_.noise) d += sigma(amp) * rnd::normal(rnd::key(seed, frame, i, kNoise));
      if (!fpn_.empty()) d += fpn_[i];
      if (params_.outlier_fraction > 0 && rnd::uniform(rnd::key(seed, frame, i, kOutlier)) < params_.outlier_fraction)
        d = range_ * rnd::uniform(rnd::key(seed, frame, i, kOutlierValue));
      d = std::fmod(d, range_);
      if (d < 0) d += range_;  // phase wrapping: [0, L)
      out.work_distance[i] = static_cast<float>(d);
    }
  }
}

void TofSensor::finish(TofFrame& out, int row_begin, int row_end) const {
  const int w = model_.width, h = model_.height, rad = params_.denoise ? 2 : 0;
  for (int r = row_begin; r < row_end; ++r) {
    for (int c = 0; c < w; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * w + c;
      out.x[i] = out.y[i] = out.z[i] = kNaN;
      const float amp = out.work_amplitude[i];
      if (!(amp > 0) || amp < params_.amplitude_threshold) {
        out.distance[i] = 0;
        out.confidence[i] = 0;
        continue;
      }
      if (amp > params_.saturation) {
        out.distance[i] = kSaturatedDistance;
        out.confidence[i] = 0;
        continue;
      }
      double d = out.work_distance[i];
      if (!std::isfinite(d)) {
        out.distance[i] = 0;
        out.confidence[i] = 0;
        continue;
      }
      if (rad > 0) {
        // AM_DENOISE_ANF stand-in: a 5 × 5 adaptive neighbourhood filter — neighbours weighted by their
        // amplitude and by how well their distance agrees with this pixel's (within ~2σ of its own noise),
        // so that noise on a continuous surface averages out while depth edges stay sharp.
        const double h2 = 2.0 * std::pow(2.0 * sigma(amp), 2);
        double sw = 0, sd = 0;
        for (int dy = -rad; dy <= rad; ++dy) {
          const int rr = r + dy;
          if (rr < 0 || rr >= h) continue;
          for (int dx = -rad; dx <= rad; ++dx) {
            const int cc = c + dx;
            if (cc < 0 || cc >= w) continue;
            const std::size_t j = static_cast<std::size_t>(rr) * w + cc;
            const double dj = out.work_distance[j];
            if (!std::isfinite(dj)) continue;
            const double diff = dj - out.work_distance[i];
            const double wgt = out.work_amplitude[j] * std::exp(-diff * diff / h2);
            sw += wgt;
            sd += wgt * dj;
          }
        }
        if (sw > 0) d = sd / sw;
      }
      std::uint32_t raw = static_cast<std::uint32_t>(std::lround(d / range_ * 65535.0));
      raw = std::min<std::uint32_t>(raw, 0xFFF4u) & ~3u;
      if (raw == 0) raw = 4;  // 0 means "invalid"; the nearest representable valid distance is one step
      out.distance[i] = static_cast<std::uint16_t>(raw);
      const float dq = static_cast<float>(raw * range_ / 65535.0);
      out.x[i] = dq * centre_[i].x();
      out.y[i] = dq * centre_[i].y();
      out.z[i] = dq * centre_[i].z();
      // Confidence surrogate: amplitude ramp × phasor coherence² (mixed returns cancel and lose coherence).
      const double ramp = std::clamp((amp - params_.amplitude_threshold) / 1000.0, 0.0, 1.0);
      const double coh = out.work_coherence[i];
      out.confidence[i] = static_cast<std::uint16_t>(std::lround(65535.0 * ramp * coh * coh));
    }
  }
}

}  // namespace sim
}  // namespace tricam
