// The SR4000 model: noise statistics, amplitude law, phase wrapping, saturation, mixed pixels, encoding,
// and consistency of its points with the camera model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <tricam/sim/sensors.h>

namespace {

using tricam::CameraModel;
using namespace tricam::sim;

CameraModel sr4000() {
  CameraModel m;
  m.width = 176;
  m.height = 144;
  m.fx = m.fy = 250.6;
  m.cx = 88;
  m.cy = 72;
  m.dist = {-0.85, 0.54, 0, 0, 0};
  return m;
}

/// A scene of planes facing the camera (and optionally a box), as geometry + materials.
struct World {
  SceneGeometry geometry;
  std::vector<SceneObject> objects;
  void addWall(float z, float nir = 1.f, float size = 20.f) {
    SceneObject o;
    o.name = "wall" + std::to_string(objects.size());
    o.shape.type = ShapeType::kPlane;
    o.shape.size = Eigen::Vector3f(size, size, 0);
    o.shape.pose.translation() = Eigen::Vector3f(0, 0, z);
    o.material.nir = nir;
    geometry.add(o.shape, o.name);
    objects.push_back(o);
  }
  void addBox(const Eigen::Vector3f& centre, const Eigen::Vector3f& size, float nir = 0.8f) {
    SceneObject o;
    o.name = "box" + std::to_string(objects.size());
    o.shape.type = ShapeType::kBox;
    o.shape.size = size;
    o.shape.pose.translation() = centre;
    o.material.nir = nir;
    geometry.add(o.shape, o.name);
    objects.push_back(o);
  }
};

TofParams quiet() {
  TofParams p;
  p.noise = false;
  p.denoise = false;
  return p;
}

void renderRows(const TofSensor& s, const World& w, int frame, TofFrame& f, TofTruth* t, int r0, int r1,
                std::uint64_t seed = 1) {
  if (f.width == 0) f.resize(s.model().width, s.model().height);
  f.range_m = s.range();
  s.render(w.geometry, w.objects, Eigen::Isometry3f::Identity(), seed, frame, f, t, r0, r1);
  s.finish(f, r0, r1);
}

TEST(TofNoise, FlatWallSigmaWithinTenPercentOfModelOver1000Frames) {
  World w;
  w.addWall(2.0f, 0.8f);
  w.geometry.build();
  TofParams p;
  p.denoise = false;  // the raw shot-noise model, before the on-camera filter
  p.supersample = 1;
  const TofSensor s(sr4000(), p);
  const int r0 = 64, r1 = 80, width = 176, frames = 1000;
  const std::size_t n = static_cast<std::size_t>(r1 - r0) * width;
  std::vector<double> sum(n, 0), sum2(n, 0);
  TofFrame f;
  for (int k = 0; k < frames; ++k) {
    renderRows(s, w, k, f, nullptr, r0, r1);
    for (std::size_t j = 0; j < n; ++j) {
      const double d = f.distanceMetres(r0 * width + j);
      ASSERT_GT(d, 0) << "pixel " << j << " frame " << k;
      sum[j] += d;
      sum2[j] += d * d;
    }
  }
  std::vector<double> ratio;
  for (std::size_t j = 0; j < n; ++j) {
    const double mean = sum[j] / frames;
    const double sd = std::sqrt(std::max(0.0, sum2[j] / frames - mean * mean) * frames / (frames - 1));
    const double amp = (f.amplitude[r0 * width + j] & 0x7FFF) >> 2;
    ratio.push_back(sd / s.sigma(amp));
  }
  std::sort(ratio.begin(), ratio.end());
  EXPECT_NEAR(ratio[ratio.size() / 2], 1.0, 0.03);
  const auto outside = std::count_if(ratio.begin(), ratio.end(), [](double r) { return std::abs(r - 1) > 0.10; });
  EXPECT_LE(outside, static_cast<long>(n / 1000)) << "pixels whose sigma is off by more than 10 %";
  // The model itself: 4 mm at the reference amplitude, and σ ∝ √(A + B0) / A.
  EXPECT_NEAR(s.sigma(p.amplitude_ref), p.sigma_ref_m, 1e-12);
  EXPECT_NEAR(s.sigma(1000) / s.sigma(4000), std::sqrt(1500.0 / 4500.0) * 4.0, 1e-9);
}

TEST(TofNoise, DenoiseFilterLowersNoiseAndKeepsTheStepEdge) {
  World w;
  w.addWall(2.0f, 0.8f);
  w.addBox(Eigen::Vector3f(0.5f, 0, 1.4f), Eigen::Vector3f(1.0f, 2.0f, 0.1f));  // left edge at x = 0 (column ≈ 88)
  w.geometry.build();
  TofParams raw, anf;
  raw.denoise = false;
  anf.denoise = true;
  raw.supersample = anf.supersample = 1;
  const TofSensor sraw(sr4000(), raw), sanf(sr4000(), anf);
  const int row = 72, r0 = row - 2, r1 = row + 3, frames = 200;
  std::vector<double> s_raw(176, 0), s2_raw(176, 0), s_anf(176, 0), s2_anf(176, 0);
  TofFrame fr, fa;
  for (int k = 0; k < frames; ++k) {
    renderRows(sraw, w, k, fr, nullptr, r0, r1);
    renderRows(sanf, w, k, fa, nullptr, r0, r1);
    for (int c = 0; c < 176; ++c) {
      const double a = fr.distanceMetres(row * 176 + c), b = fa.distanceMetres(row * 176 + c);
      s_raw[c] += a;
      s2_raw[c] += a * a;
      s_anf[c] += b;
      s2_anf[c] += b * b;
    }
  }
  auto sd = [&](const std::vector<double>& s, const std::vector<double>& s2, int c) {
    const double m = s[c] / frames;
    return std::sqrt(std::max(0.0, s2[c] / frames - m * m));
  };
  // Flat parts (away from the edge): at least 2× less noise.
  for (int c : {30, 50, 120, 150}) EXPECT_LT(sd(s_anf, s2_anf, c), 0.5 * sd(s_raw, s2_raw, c)) << "column " << c;
  // The edge stays sharp: three columns either side keep their own surface's mean distance.
  int edge = -1;
  for (int c = 1; c < 176 && edge < 0; ++c)
    if (s_raw[c] / frames < 1.8 && s_raw[c - 1] / frames > 1.8) edge = c;
  ASSERT_GT(edge, 3);
  for (int c : {edge - 4, edge - 3, edge + 3, edge + 4}) {
    EXPECT_NEAR(s_anf[c] / frames, s_raw[c] / frames, 3 * sd(s_raw, s2_raw, c) / std::sqrt(frames) + 1e-3)
        << "column " << c << " (edge at " << edge << ")";
  }
}

TEST(TofModel, AmplitudeFallsWithTheSquareOfDistance) {
  TofFrame f1, f2;
  for (int k = 0; k < 2; ++k) {
    World w;
    w.addWall(k == 0 ? 1.5f : 3.0f, 0.5f);
    w.geometry.build();
    const TofSensor s(sr4000(), quiet());
    renderRows(s, w, 0, k == 0 ? f1 : f2, nullptr, 70, 74);
  }
  const std::size_t centre = 72 * 176 + 88;
  const double a1 = (f1.amplitude[centre] & 0x7FFF) >> 2, a2 = (f2.amplitude[centre] & 0x7FFF) >> 2;
  EXPECT_NEAR(a1 / a2, 4.0, 0.02);
  // K·ρ·T_int / r² with the default scale: 1590 · 0.5 · 10 / 1.5² ≈ 3533.
  EXPECT_NEAR(a1, 1590.0 * 0.5 * 10 / 2.25, 15);
}

TEST(TofModel, DistanceWrapsBeyondTheNonAmbiguousRange) {
  World w;
  w.addWall(6.5f, 1.0f, 60.f);
  w.geometry.build();
  const TofSensor s(sr4000(), quiet());  // 30 MHz: L = 5 m
  TofFrame f;
  renderRows(s, w, 0, f, nullptr, 70, 74);
  const std::size_t centre = 72 * 176 + 88;
  EXPECT_NEAR(s.range(), 5.0, 1e-12);
  EXPECT_NEAR(f.distanceMetres(centre), 1.5, 0.002);
  EXPECT_NEAR(f.z[centre], 1.5, 0.002);
}

TEST(TofModel, SaturationSetsTheFlagAndInvalidatesTheDistance) {
  World w;
  w.addWall(0.4f, 1.0f);
  w.geometry.build();
  TofParams p = quiet();
  p.integration_ms = 25;
  const TofSensor s(sr4000(), p);
  TofFrame f;
  renderRows(s, w, 0, f, nullptr, 70, 74);
  const std::size_t centre = 72 * 176 + 88;
  EXPECT_TRUE(f.amplitude[centre] & 0x8000);
  EXPECT_EQ(f.distance[centre], 0xFFF8);
  EXPECT_TRUE(std::isnan(f.z[centre]));
  EXPECT_EQ(f.distanceMetres(centre), 0.f);
}

TEST(TofModel, MixedPixelsAtDepthEdgesAreLabelledAndFly) {
  World w;
  w.addWall(2.5f, 0.8f);
  w.addBox(Eigen::Vector3f(0.5f, 0, 1.2f), Eigen::Vector3f(1.0f, 2.0f, 0.1f));  // front face at z = 1.15
  w.geometry.build();
  TofParams p = quiet();
  p.supersample = 4;
  const TofSensor s(sr4000(), p);
  TofFrame f;
  TofTruth t;
  t.resize(176 * 144);
  renderRows(s, w, 0, f, &t, 70, 75);
  int mixed = 0, flying = 0;
  for (int c = 0; c < 176; ++c) {
    const std::size_t i = 72 * 176 + c;
    const double d = f.distanceMetres(i);
    const double truth_r = std::sqrt(t.x[i] * t.x[i] + t.y[i] * t.y[i] + t.z[i] * t.z[i]);
    if (t.mixed[i]) {
      ++mixed;
      const double near_r = 1.15 / s.centreRay(i).z(), far_r = 2.5 / s.centreRay(i).z();
      if (d > near_r + 0.05 && d < far_r - 0.05) ++flying;
    } else {
      // A single surface: the measured radial distance is the true one up to quantisation and the
      // footprint's own depth spread.
      EXPECT_NEAR(d, truth_r, 0.004) << "column " << c;
    }
  }
  EXPECT_GE(mixed, 1);
  EXPECT_LE(mixed, 3);
  EXPECT_GE(flying, 1) << "a mixed pixel's phasor sum should put it between the surfaces";
}

TEST(TofModel, PointsLieOnTheirPixelRaysAndReprojectToThePixelCentre) {
  World w;
  w.addWall(2.0f);
  w.geometry.build();
  const CameraModel m = sr4000();
  const TofSensor s(m, quiet());
  TofFrame f;
  TofTruth t;
  t.resize(176 * 144);
  renderRows(s, w, 0, f, &t, 0, 144);
  double worst = 0;
  for (int r = 0; r < 144; r += 7) {
    for (int c = 0; c < 176; c += 5) {
      const std::size_t i = static_cast<std::size_t>(r) * 176 + c;
      auto check = [&](float X, float Y, float Z) {
        ASSERT_TRUE(std::isfinite(Z)) << r << "," << c;
        double u, v;
        m.normalizedToPixel(X / Z, Y / Z, u, v);
        worst = std::max(worst, std::hypot(u - c, v - r));
      };
      check(f.x[i], f.y[i], f.z[i]);  // the measured point
      check(t.x[i], t.y[i], t.z[i]);  // the true point
    }
  }
  EXPECT_LT(worst, 1e-3);
}

TEST(TofModel, EncodingFollowsTheDeviceFormat) {
  World w;
  w.addWall(2.0f, 0.7f);
  w.geometry.build();
  const TofSensor s(sr4000(), TofParams());
  TofFrame f;
  renderRows(s, w, 3, f, nullptr, 0, 144);
  for (std::size_t i = 0; i < f.distance.size(); i += 37) {
    EXPECT_EQ(f.distance[i] & 3, 0) << "two reserved LSBs of distance";
    EXPECT_EQ(f.amplitude[i] & 3, 0) << "two reserved LSBs of amplitude";
    const double d = f.distance[i] * 5.0 / 65535.0;
    EXPECT_NEAR(std::sqrt(f.x[i] * f.x[i] + f.y[i] * f.y[i] + f.z[i] * f.z[i]), d, 1e-5);
    EXPECT_GT(f.confidence[i], 0);
  }
}

}  // namespace
