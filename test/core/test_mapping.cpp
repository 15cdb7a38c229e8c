// Mapping kernels: Projector, RayTable, sampleBilinear, scanPlanFor.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <tricam/core/mapping.h>

#include "test_models.h"

namespace {

using namespace tricam;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

using tricam_test::colourModel;
using tricam_test::sr4000Model;

TEST(Projector, AgreesWithCvProjectPoints) {
  const CameraModel m = colourModel();
  const Pose pose = Pose::fromRvecTvec({0.01, -0.02, 0.015}, {0.06, -0.01, 0.02});
  const Projector proj(m, pose);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> dxy(-0.8f, 0.8f), dz(0.5f, 4.0f);
  const int n = 3000;
  std::vector<float> X(n), Y(n), Z(n);
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < n; ++i) {
    Z[i] = dz(rng);
    X[i] = dxy(rng) * Z[i] * 0.5f;
    Y[i] = dxy(rng) * Z[i] * 0.4f;
    pts.emplace_back(X[i], Y[i], Z[i]);
  }
  std::vector<cv::Point2d> ref;
  const cv::Matx33d K(m.fx, 0, m.cx, 0, m.fy, m.cy, 0, 0, 1);
  const auto rv = pose.rvec();
  cv::projectPoints(pts, cv::Vec3d(rv[0], rv[1], rv[2]), cv::Vec3d(pose.t[0], pose.t[1], pose.t[2]), K,
                    std::vector<double>(m.dist.begin(), m.dist.end()), ref);
  XyzView view;
  view.x = X.data();
  view.y = Y.data();
  view.z = Z.data();
  view.width = n;
  view.height = 1;
  std::vector<float> u(n), v(n), zc(n);
  std::vector<std::uint8_t> st(n);
  proj.project(view, u.data(), v.data(), zc.data(), st.data());
  int visible = 0;
  for (int i = 0; i < n; ++i) {
    const double x[3] = {X[i], Y[i], Z[i]};
    double xc[3];
    pose.apply(x, xc);
    EXPECT_NEAR(zc[i], xc[2], 1e-5);
    const bool inside = ref[i].x >= 0 && ref[i].x <= m.width - 1 && ref[i].y >= 0 && ref[i].y <= m.height - 1;
    if (std::abs(ref[i].x - 0) < 0.01 || std::abs(ref[i].x - (m.width - 1)) < 0.01 || std::abs(ref[i].y) < 0.01 ||
        std::abs(ref[i].y - (m.height - 1)) < 0.01)
      continue;  // too close to the border for a float/double status comparison
    EXPECT_EQ(st[i], inside ? kVisible : kOutside) << i;
    if (!inside) continue;
    ++visible;
    ASSERT_NEAR(u[i], ref[i].x, 2e-3) << i;
    ASSERT_NEAR(v[i], ref[i].y, 2e-3) << i;
    // projectPoint gives the same result as the batch.
    float uu, vv, zz;
    EXPECT_EQ(proj.projectPoint(X[i], Y[i], Z[i], uu, vv, zz), kVisible);
    EXPECT_EQ(uu, u[i]);
    EXPECT_EQ(vv, v[i]);
  }
  EXPECT_GT(visible, 1000);
}

TEST(Projector, PointBehindCameraIsOutsideWithNaNPixel) {
  CameraModel m = colourModel();
  // The camera sits 3 m in front of the ToF looking the same way: a ToF point at z = 1 is behind it.
  Pose pose;
  pose.t = {0, 0, -3};
  const Projector proj(m, pose);
  float u, v, zc;
  EXPECT_EQ(proj.projectPoint(0.0f, 0.0f, 1.0f, u, v, zc), kOutside);
  EXPECT_TRUE(std::isnan(u));
  EXPECT_TRUE(std::isnan(v));
  EXPECT_FLOAT_EQ(zc, -2.0f);
  // Even one that would hit the image through the sign flip of x/z.
  EXPECT_EQ(proj.projectPoint(0.05f, 0.05f, 2.0f, u, v, zc), kOutside);
  EXPECT_TRUE(std::isnan(u));
  // And a point exactly on the camera plane.
  EXPECT_EQ(proj.projectPoint(0.1f, 0.0f, 3.0f, u, v, zc), kOutside);
  EXPECT_TRUE(std::isnan(u));
}

TEST(Projector, PointOutsideImageIsOutside) {
  CameraModel m = colourModel();
  m.dist = {0, 0, 0, 0, 0};
  const Projector proj(m, Pose());
  float u, v, zc;
  // x/z = 0.6 is within the valid radius (corner r² ≈ 0.34, limit 2.25×) but u ≈ 1170 > 1023.
  EXPECT_EQ(proj.projectPoint(0.6f, 0.0f, 1.0f, u, v, zc), kOutside);
  EXPECT_GT(u, m.width - 1);
  EXPECT_EQ(proj.projectPoint(0.0f, -0.45f, 1.0f, u, v, zc), kOutside);
  EXPECT_LT(v, 0.0f);
  // Just inside for comparison.
  EXPECT_EQ(proj.projectPoint(0.4f, 0.0f, 1.0f, u, v, zc), kVisible);
}

TEST(Projector, InvalidDepthIsNoDepth) {
  const Projector proj(colourModel(), Pose());
  float u, v, zc;
  for (float z : {kNaN, 0.0f, -1.0f, -std::numeric_limits<float>::infinity(),
                  std::numeric_limits<float>::infinity()}) {
    EXPECT_EQ(proj.projectPoint(0.0f, 0.0f, z, u, v, zc), kNoDepth) << z;
    EXPECT_TRUE(std::isnan(u));
    EXPECT_TRUE(std::isnan(v));
  }
  EXPECT_EQ(proj.projectPoint(kNaN, 0.0f, 1.0f, u, v, zc), kNoDepth);
  EXPECT_EQ(proj.projectPoint(0.0f, kNaN, 1.0f, u, v, zc), kNoDepth);
}

TEST(Projector, FarOutsideFovDoesNotFoldBackIntoImage) {
  // r (1 − 0.6 r²) folds at r² = 1/1.8: a point at x/z = 1.35 has a distorted radius of −0.126, which
  // the polynomial puts back inside a 176×144 image.
  CameraModel m = sr4000Model();
  m.dist = {-0.6, 0, 0, 0, 0};
  double pu, pv;
  m.normalizedToPixel(1.35, 0.0, pu, pv);
  ASSERT_GE(pu, 0.0);
  ASSERT_LE(pu, m.width - 1.0);
  ASSERT_GE(pv, 0.0);
  ASSERT_LE(pv, m.height - 1.0);
  const Projector proj(m, Pose());
  float u, v, zc;
  EXPECT_EQ(proj.projectPoint(1.35f, 0.0f, 1.0f, u, v, zc), kOutside);
  EXPECT_TRUE(std::isnan(u));
  EXPECT_EQ(proj.projectPoint(-1.0f, 1.0f, 1.0f, u, v, zc), kOutside);
  // A point in the field of view is still fine.
  EXPECT_EQ(proj.projectPoint(0.2f, 0.1f, 1.0f, u, v, zc), kVisible);
  // Also with the SR4000 model, which never folds: far outside is outside.
  const Projector sr(sr4000Model(), Pose());
  EXPECT_EQ(sr.projectPoint(3.0f, 0.0f, 1.0f, u, v, zc), kOutside);
}

// The batch projection (vectorized, with AVX2 / AVX-512 copies picked at run time; TRICAM_SIMD=sse2 or avx2
// caps the level) gives exactly the bits of projectPoint, for planar and strided input, every kind of
// invalid point, and sizes that are not a multiple of any vector width or of the internal chunk.
TEST(Projector, BatchIsBitIdenticalToProjectPoint) {
  const Pose pose = Pose::fromRvecTvec({0.01, -0.02, 0.015}, {0.06, -0.01, 0.02});
  CameraModel undistorted = colourModel();
  undistorted.dist = {0, 0, 0, 0, 0};
  const float inf = std::numeric_limits<float>::infinity();
  // A camera 1 m in front of the ToF: a good part of the valid points is behind it (kOutside, NaN pixel).
  const Pose ahead = Pose::fromRvecTvec({0.01, -0.02, 0.015}, {0.06, -0.01, -1.0});
  const CameraModel distorted = colourModel();
  CameraModel no_k3 = colourModel();  // the batch's radial polynomial without the k3 term
  no_k3.dist[4] = 0.0;
  ASSERT_NE(distorted.dist[4], 0.0);
  const CameraModel* models[3] = {&distorted, &undistorted, &no_k3};
  for (int c = 0; c < 6; ++c) {
    const Projector proj(*models[c % 3], c >= 3 ? ahead : pose);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> dxy(-1.5f, 1.5f), dz(-0.5f, 4.0f), pick(0.0f, 1.0f);
    const int n = 1000 + 3;  // two internal chunks of 512, the second one partial
    std::vector<float> pts(4 * n);  // x, y, z, padding: also read with stride 4
    // Also denormals (positive z > 0, negative not) and the largest finite values.
    const float specials[] = {kNaN,   inf,    -inf,   0.0f,   -0.0f,  1e-7f,   -1e-7f,
                              3e38f,  -3e38f, 1e-30f, 1e-40f, -1e-40f, FLT_MAX, -FLT_MAX};
    constexpr std::size_t kSpecials = sizeof(specials) / sizeof(specials[0]);
    for (int i = 0; i < n; ++i) {
      float z = dz(rng);
      float x = dxy(rng) * std::abs(z), y = dxy(rng) * std::abs(z);
      const float r = pick(rng);
      const float sp = specials[static_cast<std::size_t>(pick(rng) * kSpecials) % kSpecials];
      if (r < 0.05f) x = sp;
      else if (r < 0.10f) y = sp;
      else if (r < 0.15f) z = sp;
      else if (r < 0.18f) x = y = z = sp;
      pts[4 * i] = x;
      pts[4 * i + 1] = y;
      pts[4 * i + 2] = z;
      pts[4 * i + 3] = kNaN;
    }
    std::vector<float> X(n), Y(n), Z(n);
    for (int i = 0; i < n; ++i) {
      X[i] = pts[4 * i];
      Y[i] = pts[4 * i + 1];
      Z[i] = pts[4 * i + 2];
    }
    XyzView planar;
    planar.x = X.data();
    planar.y = Y.data();
    planar.z = Z.data();
    planar.width = n;
    planar.height = 1;
    XyzView strided = planar;
    strided.x = &pts[0];
    strided.y = &pts[1];
    strided.z = &pts[2];
    strided.stride = 4;
    for (const XyzView& view : {planar, strided})
      for (int len : {n, 513, 512, 17, 16, 7, 1}) {
        XyzView part = view;
        part.width = len;
        std::vector<float> u(len), v(len), zc(len);
        std::vector<std::uint8_t> st(len);
        proj.project(part, u.data(), v.data(), zc.data(), st.data());
        int behind = 0;  // valid points with zc ≤ 1e-6
        for (int i = 0; i < len; ++i) behind += st[i] == kOutside && zc[i] <= 1e-6f;
        if (c >= 3 && len == n) {
          EXPECT_GT(behind, 100);
        }
        for (int i = 0; i < len; ++i) {
          float uu, vv, zz;
          const std::uint8_t s = proj.projectPoint(X[i], Y[i], Z[i], uu, vv, zz);
          ASSERT_EQ(st[i], s) << i;
          ASSERT_EQ(std::memcmp(&u[i], &uu, 4), 0) << i << ": " << u[i] << " vs " << uu;
          ASSERT_EQ(std::memcmp(&v[i], &vv, 4), 0) << i << ": " << v[i] << " vs " << vv;
          ASSERT_EQ(std::memcmp(&zc[i], &zz, 4), 0) << i << ": " << zc[i] << " vs " << zz;
        }
      }
  }
}

TEST(RayTable, DistanceGivesPointOnOwnPixel) {
  const CameraModel m = sr4000Model();
  const RayTable rays(m);
  ASSERT_EQ(rays.width(), 176);
  ASSERT_EQ(rays.height(), 144);
  const std::size_t n = 176 * 144;
  std::vector<float> dist(n), x(n), y(n), z(n);
  for (std::size_t i = 0; i < n; ++i) dist[i] = 0.5f + 4.0f * static_cast<float>(i % 97) / 97.0f;
  rays.toXyz(dist.data(), x.data(), y.data(), z.data());
  for (int r = 0; r < 144; ++r)
    for (int c = 0; c < 176; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * 176 + c;
      ASSERT_TRUE(std::isfinite(x[i]) && std::isfinite(y[i]) && std::isfinite(z[i])) << r << "," << c;
      const double d = std::sqrt(double(x[i]) * x[i] + double(y[i]) * y[i] + double(z[i]) * z[i]);
      ASSERT_NEAR(d, dist[i], 1e-5 * dist[i]);
      double u, v;
      m.normalizedToPixel(double(x[i]) / z[i], double(y[i]) / z[i], u, v);
      ASSERT_NEAR(u, c, 1e-3) << r << "," << c;
      ASSERT_NEAR(v, r, 1e-3) << r << "," << c;
    }
  // Invalid distances give NaN points.
  std::vector<float> bad = {0.0f, -1.0f, kNaN, std::numeric_limits<float>::infinity()};
  bad.resize(n, 1.0f);
  rays.toXyz(bad.data(), x.data(), y.data(), z.data());
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(std::isnan(x[i]) && std::isnan(y[i]) && std::isnan(z[i])) << i;
  EXPECT_TRUE(std::isfinite(z[4]));
}

// A 3×2 BGR image:  row 0: (B,G,R) = (10,20,30) (20,40,60) (100,0,200)
//                   row 1:           (30,40,50) (41,0,255) (0,0,0)
struct SmallImage {
  std::uint8_t data[2][16] = {{10, 20, 30, 20, 40, 60, 100, 0, 200, 0xEE, 0xEE, 0xEE, 0xEE, 0xEE, 0xEE, 0xEE},
                              {30, 40, 50, 41, 0, 255, 0, 0, 0, 0xEE, 0xEE, 0xEE, 0xEE, 0xEE, 0xEE, 0xEE}};
  ImageView view() const {
    ImageView v;
    v.data = &data[0][0];
    v.width = 3;
    v.height = 2;
    v.channels = 3;
    v.step = 16;  // padded rows
    return v;
  }
};

TEST(SampleBilinear, ExactValuesOnSmallImage) {
  const SmallImage img;
  const ImageView v = img.view();
  // Corners: the pixel itself, BGR → r, g, b, alpha 255.
  EXPECT_EQ(sampleBilinear(v, 0, 0), packRgba(30, 20, 10));
  EXPECT_EQ(sampleBilinear(v, 2, 0), packRgba(200, 0, 100));
  EXPECT_EQ(sampleBilinear(v, 0, 1), packRgba(50, 40, 30));
  EXPECT_EQ(sampleBilinear(v, 2, 1), packRgba(0, 0, 0));
  EXPECT_EQ(sampleBilinear(v, 1, 1), packRgba(255, 0, 41));
  // Horizontal midpoint: (10+20)/2 = 15, (20+40)/2 = 30, (30+60)/2 = 45.
  EXPECT_EQ(sampleBilinear(v, 0.5f, 0), packRgba(45, 30, 15));
  // Vertical midpoint: (10+30)/2 = 20, (20+40)/2 = 30, (30+50)/2 = 40.
  EXPECT_EQ(sampleBilinear(v, 0, 0.5f), packRgba(40, 30, 20));
  // Centre of the first four pixels: B (10+20+30+41)/4 = 25.25 → 25, G (20+40+40+0)/4 = 25, R (30+60+50+255)/4
  // = 98.75 → 99.
  EXPECT_EQ(sampleBilinear(v, 0.5f, 0.5f), packRgba(99, 25, 25));
  // Rounding: a quarter of the way, B 10 + 0.25·10 = 12.5 → 13, G 25, R 37.5 → 38.
  EXPECT_EQ(sampleBilinear(v, 0.25f, 0), packRgba(38, 25, 13));
  // The u = w − 1 edge, between rows: (100+0)/2 = 50, 0, (200+0)/2 = 100.
  EXPECT_EQ(sampleBilinear(v, 2.0f, 0.5f), packRgba(100, 0, 50));
  // The u = w − 1, v = h − 1 corner is the last pixel, not a read past the row (which holds 0xEE padding).
  EXPECT_EQ(sampleBilinear(v, 2.0f, 1.0f), packRgba(0, 0, 0));
}

TEST(SampleBilinear, GreyAndBgra) {
  const std::uint8_t grey[4] = {0, 100, 200, 51};
  ImageView g;
  g.data = grey;
  g.width = 2;
  g.height = 2;
  g.channels = 1;
  g.step = 2;
  EXPECT_EQ(sampleBilinear(g, 0.5f, 0), packRgba(50, 50, 50));
  EXPECT_EQ(sampleBilinear(g, 1.0f, 1.0f), packRgba(51, 51, 51));
  const std::uint8_t bgra[8] = {1, 2, 3, 4, 11, 12, 13, 14};
  ImageView c;
  c.data = bgra;
  c.width = 2;
  c.height = 1;
  c.channels = 4;
  c.step = 8;
  EXPECT_EQ(sampleBilinear(c, 1.0f, 0.0f), packRgba(13, 12, 11));
  EXPECT_EQ(sampleBilinear(c, 0.0f, 0.0f), packRgba(3, 2, 1));
}

TEST(ScanPlanFor, DirectionFollowsCameraCentre) {
  Pose left;  // centre at x = −0.06: t = −C = (+0.06, 0, 0)
  left.t = {0.06, 0, 0};
  ScanPlan p = scanPlanFor(left);
  EXPECT_TRUE(p.along_rows);
  EXPECT_FALSE(p.reverse);

  Pose right;
  right.t = {-0.06, 0, 0};
  p = scanPlanFor(right);
  EXPECT_TRUE(p.along_rows);
  EXPECT_TRUE(p.reverse);

  Pose above;  // centre (−0.01, −0.06, 0): mostly vertical, above the ToF
  above.t = {0.01, 0.06, 0};
  p = scanPlanFor(above);
  EXPECT_FALSE(p.along_rows);
  EXPECT_FALSE(p.reverse);

  Pose below;  // centre (−0.01, +0.06, 0)
  below.t = {0.01, -0.06, 0};
  p = scanPlanFor(below);
  EXPECT_FALSE(p.along_rows);
  EXPECT_TRUE(p.reverse);

  // A forward offset does not change the decision.
  Pose ahead;
  ahead.t = {-0.06, 0.0, -0.2};
  p = scanPlanFor(ahead);
  EXPECT_TRUE(p.along_rows);
  EXPECT_TRUE(p.reverse);
}

}  // namespace
