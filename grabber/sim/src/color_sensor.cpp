// tricam — virtual rig: the CCD model (see sensors.h and ColorParams).
#include <tricam/sim/sensors.h>

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "coherent.h"
#include "random.h"
#include "texture.h"

namespace tricam {
namespace sim {

namespace {
constexpr int kLutSize = 4096;  // linear intensity [0, 1] in 4096 steps → 8-bit gamma-encoded
constexpr int kTile = 8;        // pixels per side of a coherent-ray tile (see coherent.h)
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
  // Tile cones: axis = the mean ray, half-angle = the widest ray from it, padded by 1e-4 rad.
  tiles_x_ = (w + kTile - 1) / kTile;
  tiles_y_ = (h + kTile - 1) / kTile;
  tile_cones_.assign(static_cast<std::size_t>(tiles_x_) * tiles_y_ * 5, 0.0);
  for (int ty = 0; ty < tiles_y_; ++ty) {
    for (int tx = 0; tx < tiles_x_; ++tx) {
      double* cone = &tile_cones_[(static_cast<std::size_t>(ty) * tiles_x_ + tx) * 5];
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      const int r1 = std::min(h, (ty + 1) * kTile), c1 = std::min(w, (tx + 1) * kTile);
      for (int r = ty * kTile; r < r1; ++r)
        for (int c = tx * kTile; c < c1; ++c)
          for (int s = 0; s < n * n; ++s) {
            const Eigen::Vector3f& d = rays_[(static_cast<std::size_t>(r) * w + c) * n * n + s];
            if (std::isfinite(d.x())) sum += d.cast<double>().normalized();
          }
      if (!(sum.norm() > 0)) {
        cone[3] = 2.0;  // no rays
        continue;
      }
      const Eigen::Vector3d axis = sum.normalized();
      double cmin = 1.0;
      for (int r = ty * kTile; r < r1; ++r)
        for (int c = tx * kTile; c < c1; ++c)
          for (int s = 0; s < n * n; ++s) {
            const Eigen::Vector3f& d = rays_[(static_cast<std::size_t>(r) * w + c) * n * n + s];
            if (std::isfinite(d.x())) cmin = std::min(cmin, axis.dot(d.cast<double>().normalized()));
          }
      const double theta = std::min(M_PI, std::acos(std::clamp(cmin, -1.0, 1.0)) + 1e-4);
      cone[0] = axis.x();
      cone[1] = axis.y();
      cone[2] = axis.z();
      cone[3] = std::cos(theta);
      cone[4] = std::sin(theta);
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
  const float noise_sigma = sigma > 0 ? sigma : 0.f;
  const std::uint8_t* const lut = gamma_lut_.data();
  Ray ray;
  ray.origin = cam_to_world.translation();
  Hit hit;
  const float inf = std::numeric_limits<float>::infinity();
  // Per-frame object data: bounding spheres (for the tile candidate lists) and which materials read uv.
  const int nobj = geometry.size();
  std::vector<ObjectSphere> spheres;
  CoherentCaster::boundingSpheres(geometry, spheres);
  std::vector<std::uint8_t> need_uv(nobj, 1);
  for (int o = 0; o < nobj && o < static_cast<int>(objects.size()); ++o) {
    const Material& m = objects[o].material;
    need_uv[o] = (!m.patches.empty() || (m.checker_cols > 0 && m.checker_rows > 0) || !m.texture.empty()) ? 1 : 0;
  }
  // Materials by raw data for the common cases (0: plain colour, 1: plain texture; 2: the general sample()).
  struct Fast {
    int mode;
    Eigen::Vector3f color;
    Eigen::Vector2f scale;
    tex::View view;
  };
  std::vector<Fast> fast(nobj);
  for (int o = 0; o < nobj; ++o) {
    Fast& f = fast[o];
    f.mode = 2;
    if (o >= static_cast<int>(objects.size())) continue;
    const Material& m = objects[o].material;
    if (!m.patches.empty() || (m.checker_cols > 0 && m.checker_rows > 0)) continue;
    f.color = m.color;
    f.scale = m.uv_scale;
    if (m.texture.empty()) {
      f.mode = 0;
    } else if (m.texture.type() == CV_8UC3) {
      f.mode = 1;
      f.view.data = m.texture.ptr<std::uint8_t>(0);
      f.view.step = m.texture.step[0];
      f.view.cols = m.texture.cols;
      f.view.rows = m.texture.rows;
    }
  }
  const Eigen::Matrix3d Rd = R.cast<double>();
  const Eigen::Vector3d od = ray.origin.cast<double>();
  // Per object and frame: the parts of the tile tests that do not depend on the tile.
  struct ObjectPre {
    Eigen::Vector3d v;  // sphere centre − origin
    double L, sa, ca, lo;
    bool inside;
    int sign[3];        // per object-frame slab: 0 origin inside it, −1 above it, +1 below it
    double dist[3];     // distance from the origin to the slab's near face
  };
  std::vector<ObjectPre> pre(nobj);
  for (int o = 0; o < nobj; ++o) {
    const ObjectSphere& sp = spheres[o];
    ObjectPre& pr = pre[o];
    pr.v = Eigen::Vector3d(sp.cx - od.x(), sp.cy - od.y(), sp.cz - od.z());
    pr.L = pr.v.norm();
    pr.inside = !(pr.L > sp.r);
    pr.sa = pr.inside ? 1.0 : sp.r / pr.L;
    pr.ca = std::sqrt(std::max(0.0, 1 - pr.sa * pr.sa));
    pr.lo = pr.inside ? 0.0 : (pr.L - sp.r) * (1 - 1e-6);
    const Eigen::Vector3d q(od.x() - sp.px, od.y() - sp.py, od.z() - sp.pz);
    for (int k = 0; k < 3; ++k) {
      const double* row = &sp.rt[3 * k];
      const double ok = row[0] * q.x() + row[1] * q.y() + row[2] * q.z();
      pr.sign[k] = 0;
      pr.dist[k] = 0;
      if (ok > sp.hi[k]) {
        pr.sign[k] = -1;
        pr.dist[k] = ok - sp.hi[k];
      } else if (ok < sp.lo[k]) {
        pr.sign[k] = 1;
        pr.dist[k] = sp.lo[k] - ok;
      }
    }
  }
  std::vector<int> cand(static_cast<std::size_t>(tiles_x_) * nobj);
  std::vector<float> tlow(cand.size());
  std::vector<int> ncand(tiles_x_);
  std::vector<Hit> row_hits(static_cast<std::size_t>(w) * nn);
  int tile_row = -1;
  for (int r = row_begin; r < row_end; ++r) {
    if (r / kTile != tile_row) {
      // Candidate lists of this row of tiles: objects whose sphere meets the tile's cone, by distance bound.
      tile_row = r / kTile;
      for (int tx = 0; tx < tiles_x_; ++tx) {
        const double* cone = &tile_cones_[(static_cast<std::size_t>(tile_row) * tiles_x_ + tx) * 5];
        int* cl = &cand[static_cast<std::size_t>(tx) * nobj];
        float* tl = &tlow[static_cast<std::size_t>(tx) * nobj];
        int m = 0;
        if (cone[3] <= 1.0) {
          const Eigen::Vector3d axis = Rd * Eigen::Vector3d(cone[0], cone[1], cone[2]);
          for (int o = 0; o < nobj; ++o) {
            const ObjectPre& pr = pre[o];
            double lo = 0;
            if (!pr.inside) {
              // β ≤ θ + α ⟺ cos β ≥ cos(θ + α) (θ + α < π: α < π/2 and the tiles are narrow).
              if (cone[3] > 0 && axis.dot(pr.v) < pr.L * (cone[3] * pr.ca - cone[4] * pr.sa)) continue;
              lo = pr.lo;
            }
            // The object-frame box, slab by slab: from outside a slab a ray must cross its near face, which
            // needs a direction towards it and at least (distance / the cone's largest cosine to it).
            bool reject = false;
            double tb = 0;
            for (int k = 0; k < 3; ++k) {
              if (pr.sign[k] == 0) continue;
              const double* row = &spheres[o].rt[3 * k];
              // cos of the axis' angle to the near face's inward normal
              const double cphi = pr.sign[k] * (row[0] * axis.x() + row[1] * axis.y() + row[2] * axis.z());
              // Largest cosine over the cone: cos(max(0, φ − θ)).
              double cmax = 1.0;
              if (cphi < cone[3]) {
                const double sphi = std::sqrt(std::max(0.0, 1 - cphi * cphi));
                cmax = cphi * cone[3] + sphi * cone[4];
              }
              if (!(cmax > 1e-9)) {
                if (cone[3] > 0) {
                  reject = true;
                  break;
                }
                continue;
              }
              tb = std::max(tb, pr.dist[k] / cmax);
            }
            if (reject) continue;
            lo = std::max(lo, tb * (1 - 1e-5));
            // Insert sorted by the bound.
            int j = m++;
            const float lf = static_cast<float>(lo);
            for (; j > 0 && tl[j - 1] > lf; --j) {
              tl[j] = tl[j - 1];
              cl[j] = cl[j - 1];
            }
            tl[j] = lf;
            cl[j] = o;
          }
        }
        ncand[tx] = m;
      }
    }
    std::uint8_t* const px = out.ptr<std::uint8_t>(r);
    int hint = -1;  // the object the previous pixel of this row saw (reset per row: same result per thread split)
    // Pass 1: the row's hits (object −1: none). Pass 2 shades them: a short loop whose per-pixel latency
    // chains (uv → texel address → bilinear → shading) overlap, instead of waiting behind each ray cast.
    for (int c = 0; c < w; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * w + c;
      const int tx = c / kTile;
      const int* cl = &cand[static_cast<std::size_t>(tx) * nobj];
      const float* tl = &tlow[static_cast<std::size_t>(tx) * nobj];
      for (int s = 0; s < nn; ++s) {
        Hit& h = row_hits[static_cast<std::size_t>(c) * nn + s];
        h.object = -1;
        const Eigen::Vector3f& d = rays_[i * nn + s];
        if (!std::isfinite(d.x())) continue;
        ray.dir = R * d;
        if (CoherentCaster::intersect(geometry, ray, h, 1e-5f, inf, hint, cl, tl, ncand[tx], need_uv.data()))
          hint = h.object;
        else
          h.object = -1;
      }
    }
    for (int c = 0; c < w; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * w + c;
      Eigen::Vector3f lin = Eigen::Vector3f::Zero();
      for (int s = 0; s < nn; ++s) {
        const Hit& h = row_hits[static_cast<std::size_t>(c) * nn + s];
        if (h.object < 0) continue;
        const Fast& f = fast[h.object];
        if (f.mode == 2) {
          lin += shade(h, objects[h.object].material, light, R * rays_[i * nn + s]);
        } else {
          // shade() inlined: the same arithmetic.
          const Eigen::Vector3f albedo =
              f.mode == 0 ? f.color : tex::sample(f.view, h.uv.x() * f.scale.x(), h.uv.y() * f.scale.y());
          const float lambert = std::max(0.f, h.normal.dot(light.direction));
          lin += albedo * (light.ambient + light.diffuse * lambert);
        }
      }
      lin *= gain;
      const std::uint64_t pixel_key = rnd::at(noise_key, i);  // 3 × 12 bits: one normal draw per channel
      // Branchless clamps (minss/maxss; equal to std::clamp for non-NaN values; noise near 0 or 255 made the
      // branches unpredictable). With σ ≤ 0 the noise term is ±0, which leaves the encoded value unchanged.
#if defined(__SSE2__)
      {
        const __m128 v = _mm_min_ps(_mm_max_ps(_mm_setr_ps(lin[0], lin[1], lin[2], 0.f), _mm_setzero_ps()),
                                    _mm_set1_ps(1.f));
        alignas(16) std::int32_t idx[4];
        _mm_store_si128(reinterpret_cast<__m128i*>(idx),
                        _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(v, _mm_set1_ps(static_cast<float>(kLutSize))),
                                                    _mm_set1_ps(0.5f))));
        const __m128 enc = _mm_cvtepi32_ps(_mm_setr_epi32(lut[idx[0]], lut[idx[1]], lut[idx[2]], 0));
        const __m128 q = _mm_setr_ps(normal_q[pixel_key & 4095], normal_q[(pixel_key >> 12) & 4095],
                                     normal_q[(pixel_key >> 24) & 4095], 0.f);
        const __m128 e = _mm_add_ps(enc, _mm_mul_ps(_mm_set1_ps(noise_sigma), q));
        const __m128 cl = _mm_min_ps(_mm_max_ps(e, _mm_setzero_ps()), _mm_set1_ps(255.f));
        alignas(16) std::int32_t o8[4];
        _mm_store_si128(reinterpret_cast<__m128i*>(o8), _mm_cvttps_epi32(_mm_add_ps(cl, _mm_set1_ps(0.5f))));
        px[3 * c + 2] = static_cast<std::uint8_t>(o8[0]);
        px[3 * c + 1] = static_cast<std::uint8_t>(o8[1]);
        px[3 * c] = static_cast<std::uint8_t>(o8[2]);
      }
#else
      for (int ch = 0; ch < 3; ++ch) {
        const float v = std::min(std::max(lin[ch], 0.f), 1.f);
        float enc = static_cast<float>(lut[static_cast<int>(v * kLutSize + 0.5f)]);
        enc += noise_sigma * normal_q[(pixel_key >> (12 * ch)) & 4095];
        px[3 * c + (2 - ch)] = static_cast<std::uint8_t>(static_cast<int>(std::min(std::max(enc, 0.f), 255.f) + 0.5f));
      }
#endif
    }
  }
}

}  // namespace sim
}  // namespace tricam
