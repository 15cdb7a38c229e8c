// Camera model (Brown–Conrady) and rigid poses.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <tricam/core/camera.h>

#include "test_models.h"

namespace {

using tricam::CameraModel;
using tricam::Pose;

using tricam_test::colourModel;
using tricam_test::sr4000Model;

// A strongly distorted (fisheye-like) model whose radial polynomial r(1 + k1 r²) folds at r² = 1/(3·0.6) ≈ 0.556,
// inside 2.25× the corner radius (corner r² ≈ 0.31).
CameraModel foldingModel() {
  CameraModel m = sr4000Model();
  m.dist = {-0.6, 0.0, 0.0, 0.0, 0.0};
  return m;
}

void opencvProject(const CameraModel& m, const std::vector<cv::Point3d>& pts, std::vector<cv::Point2d>& out) {
  const cv::Matx33d K(m.fx, 0, m.cx, 0, m.fy, m.cy, 0, 0, 1);
  const std::vector<double> dist(m.dist.begin(), m.dist.end());
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, out);
}

// r² of the four corner pixels on the normalized (undistorted) plane.
std::vector<double> cornerRadii2(const CameraModel& m) {
  std::vector<double> r2;
  for (double u : {0.0, m.width - 1.0})
    for (double v : {0.0, m.height - 1.0}) {
      double x, y;
      EXPECT_TRUE(m.pixelToNormalized(u, v, x, y)) << "corner " << u << "," << v;
      r2.push_back(x * x + y * y);
    }
  return r2;
}

// Smallest r² > 0 where d/dr [r (1 + k1 r² + k2 r⁴ + k3 r⁶)] = 0, or +inf.
double foldRadius2(const CameraModel& m) {
  const double k1 = m.dist[0], k2 = m.dist[1], k3 = m.dist[4];
  for (double s = 1e-6; s < 100.0; s += 1e-6) {
    if (1.0 + 3.0 * k1 * s + 5.0 * k2 * s * s + 7.0 * k3 * s * s * s <= 0.0) return s;
  }
  return INFINITY;
}

TEST(CameraModel, NormalizedToPixelMatchesOpenCvProjectPoints) {
  for (const CameraModel& m : {colourModel(), sr4000Model()}) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> d(-0.5, 0.5);
    std::vector<cv::Point3d> pts;
    for (int i = 0; i < 2000; ++i) pts.emplace_back(d(rng), d(rng), 1.0);
    std::vector<cv::Point2d> ref;
    opencvProject(m, pts, ref);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      double u, v;
      m.normalizedToPixel(pts[i].x, pts[i].y, u, v);
      ASSERT_NEAR(u, ref[i].x, 1e-6) << "point " << i;
      ASSERT_NEAR(v, ref[i].y, 1e-6) << "point " << i;
    }
  }
}

TEST(CameraModel, PixelToNormalizedInvertsNormalizedToPixelInsideImage) {
  for (const CameraModel& m : {colourModel(), sr4000Model()}) {
    // pixel → normalized → pixel, on a grid that includes the borders and corners.
    int checked = 0;
    for (int iu = 0; iu <= 40; ++iu)
      for (int iv = 0; iv <= 40; ++iv) {
        const double u = (m.width - 1.0) * iu / 40.0, v = (m.height - 1.0) * iv / 40.0;
        double x, y, uu, vv;
        ASSERT_TRUE(m.pixelToNormalized(u, v, x, y)) << u << "," << v;
        m.normalizedToPixel(x, y, uu, vv);
        ASSERT_NEAR(uu, u, 1e-9);
        ASSERT_NEAR(vv, v, 1e-9);
        ++checked;
      }
    EXPECT_EQ(checked, 41 * 41);
    // normalized → pixel → normalized, for normalized points that land inside the image.
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> d(-0.8, 0.8);
    int inside = 0;
    for (int i = 0; i < 3000; ++i) {
      const double x = d(rng), y = d(rng);
      double u, v;
      m.normalizedToPixel(x, y, u, v);
      if (!(u >= 0 && u <= m.width - 1 && v >= 0 && v <= m.height - 1)) continue;
      double xx, yy;
      ASSERT_TRUE(m.pixelToNormalized(u, v, xx, yy));
      ASSERT_NEAR(xx, x, 1e-9);
      ASSERT_NEAR(yy, y, 1e-9);
      ++inside;
    }
    EXPECT_GT(inside, 500);
  }
}

TEST(CameraModel, PixelToNormalizedWithoutDistortionIsExact) {
  CameraModel m = colourModel();
  m.dist = {0, 0, 0, 0, 0};
  double x, y;
  ASSERT_TRUE(m.pixelToNormalized(615.3, 180.1, x, y));
  EXPECT_DOUBLE_EQ(x, 100.0 / 1100.0);
  EXPECT_DOUBLE_EQ(y, -200.0 / 1095.0);
}

TEST(CameraModel, MaxValidRadiusCoversCornersAndStopsBeforeFold) {
  // Mild and monotonic models: the limit covers the corners (with the documented 1.5x radius margin).
  for (const CameraModel& m : {colourModel(), sr4000Model()}) {
    const double lim = m.maxValidRadius2();
    double cmax = 0;
    for (double r2 : cornerRadii2(m)) {
      EXPECT_GT(lim, r2);
      cmax = std::max(cmax, r2);
    }
    EXPECT_GE(lim, 2.0 * cmax);
  }
  // No distortion: same rule.
  {
    CameraModel m = colourModel();
    m.dist = {0, 0, 0, 0, 0};
    for (double r2 : cornerRadii2(m)) EXPECT_GT(m.maxValidRadius2(), r2);
  }
  // Strongly distorted: the fold lies within the corner margin, the limit must stay below it.
  const CameraModel m = foldingModel();
  const double fold = foldRadius2(m);
  ASSERT_NEAR(fold, 1.0 / 1.8, 1e-5);
  const double lim = m.maxValidRadius2();
  EXPECT_LT(lim, fold);
  for (double r2 : cornerRadii2(m)) EXPECT_GT(lim, r2);
  // The distorted radius is strictly increasing on [0, sqrt(lim)].
  double prev = -1;
  for (int i = 0; i <= 1000; ++i) {
    const double r = std::sqrt(lim) * i / 1000.0;
    double u, v;
    m.normalizedToPixel(r, 0.0, u, v);
    EXPECT_GT(u, prev) << "r = " << r;
    prev = u;
  }
}

// ---- Pose ----

Pose samplePose(double a, double b, double c, double tx, double ty, double tz) {
  return Pose::fromRvecTvec({a, b, c}, {tx, ty, tz});
}

void expectPoseNear(const Pose& a, const Pose& b, double tol) {
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(a.R[i], b.R[i], tol) << "R[" << i << "]";
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a.t[i], b.t[i], tol) << "t[" << i << "]";
}

TEST(Pose, InverseAndComposeIdentities) {
  const Pose p = samplePose(0.3, -0.2, 0.9, 0.1, -0.25, 1.5);
  const Pose q = samplePose(-1.1, 0.4, 0.05, -0.3, 0.02, 0.7);
  const Pose r = samplePose(0.0, 2.5, -0.3, 1.0, 2.0, 3.0);
  const Pose I;
  expectPoseNear(p.compose(p.inverse()), I, 1e-14);
  expectPoseNear(p.inverse().compose(p), I, 1e-14);
  expectPoseNear(p.inverse().inverse(), p, 1e-14);
  expectPoseNear(p.compose(I), p, 0);
  expectPoseNear(I.compose(p), p, 0);
  expectPoseNear(p.compose(q).compose(r), p.compose(q.compose(r)), 1e-14);
  expectPoseNear(p.compose(q).inverse(), q.inverse().compose(p.inverse()), 1e-14);
  // compose = first other, then this.
  const double x[3] = {0.3, -1.2, 2.2};
  double a[3], b[3], c[3];
  q.apply(x, a);
  p.apply(a, b);
  p.compose(q).apply(x, c);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(b[k], c[k], 1e-14);
  // inverse maps back.
  p.inverse().apply(b, c);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], a[k], 1e-14);
  // target origin in the source frame: the point that maps to 0.
  const auto o = p.targetOriginInSource();
  p.apply(o.data(), c);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], 0.0, 1e-14);
}

TEST(Pose, FromRvecTvecMatchesCvRodrigues) {
  const std::vector<cv::Vec3d> rvecs = {{0, 0, 0},          {1e-9, 0, 0},      {0.1, -0.2, 0.3},
                                        {1.2, 0.3, -0.7},   {0, 0, M_PI / 2},  {-2.0, 1.0, 0.5},
                                        {0, 3.0, 0.0},      {0.0, 0.0, -3.1}};
  for (const cv::Vec3d& rv : rvecs) {
    cv::Matx33d R;
    cv::Rodrigues(rv, R);
    const Pose p = Pose::fromRvecTvec({rv[0], rv[1], rv[2]}, {0.5, -0.25, 2.0});
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(p.R[r * 3 + c], R(r, c), 1e-12) << rv;
    EXPECT_EQ(p.t[0], 0.5);
    EXPECT_EQ(p.t[1], -0.25);
    EXPECT_EQ(p.t[2], 2.0);
  }
}

TEST(Pose, RvecRoundTrip) {
  const std::vector<std::array<double, 3>> rvecs = {
      {0, 0, 0}, {1e-7, -2e-7, 3e-7}, {0.1, -0.2, 0.3}, {1.2, 0.3, -0.7}, {-2.0, 1.0, 0.5}, {0, 0, 3.0},
      {2.0, -2.0, 0.5}};
  for (const auto& rv : rvecs) {
    const auto back = Pose::fromRvecTvec(rv, {0, 0, 0}).rvec();
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(back[k], rv[k], 1e-9) << rv[0] << "," << rv[1] << "," << rv[2];
    // cv::Rodrigues agrees on the way back too (it rounds rotations below ~1e-6 rad to zero, so only above).
    if (std::abs(rv[0]) + std::abs(rv[1]) + std::abs(rv[2]) < 1e-4) continue;
    cv::Matx33d R;
    cv::Rodrigues(cv::Vec3d(rv[0], rv[1], rv[2]), R);
    cv::Vec3d cvrv;
    cv::Rodrigues(R, cvrv);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(back[k], cvrv[k], 1e-9);
  }
  // Half turns: the axis sign is ambiguous, the rotation is not.
  const double s = M_PI / std::sqrt(2.0);
  const std::vector<std::array<double, 3>> half_turns = {
      {M_PI, 0, 0}, {0, M_PI, 0}, {0, 0, M_PI}, {s, s, 0}, {s, -s, 0}, {0, s, -s}, {-s, 0, s},
      {M_PI / std::sqrt(3.0), -M_PI / std::sqrt(3.0), M_PI / std::sqrt(3.0)}};
  for (const auto& rv : half_turns) {
    const Pose p = Pose::fromRvecTvec(rv, {0, 0, 0});
    const auto back = p.rvec();
    EXPECT_NEAR(std::sqrt(back[0] * back[0] + back[1] * back[1] + back[2] * back[2]), M_PI, 1e-6);
    expectPoseNear(Pose::fromRvecTvec(back, {0, 0, 0}), p, 1e-6);
  }
}

TEST(Pose, FromBoardExtrinsicsImplementsPaperEq2) {
  const Pose b1 = samplePose(0.2, -0.4, 0.1, 0.05, -0.1, 1.2);   // board → cam1
  const Pose b2 = samplePose(-0.1, 0.35, -0.2, -0.12, 0.03, 1.1);  // board → cam2
  const Pose rel = Pose::fromBoardExtrinsics(b1, b2);             // cam1 → cam2

  // R = R2 R1⁻¹, t = t2 − R2 R1⁻¹ t1, computed independently with cv::Matx.
  const cv::Matx33d R1(b1.R.data()), R2(b2.R.data());
  const cv::Vec3d t1(b1.t[0], b1.t[1], b1.t[2]), t2(b2.t[0], b2.t[1], b2.t[2]);
  const cv::Matx33d R = R2 * R1.inv();
  const cv::Vec3d t = t2 - R * t1;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(rel.R[r * 3 + c], R(r, c), 1e-12);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(rel.t[k], t[k], 1e-12);

  // A board point through cam1 and then the relative pose lands where board → cam2 puts it.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-0.5, 0.5);
  for (int i = 0; i < 100; ++i) {
    const double xb[3] = {d(rng), d(rng), 0.0};
    double x1[3], x2[3], x2direct[3];
    b1.apply(xb, x1);
    rel.apply(x1, x2);
    b2.apply(xb, x2direct);
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(x2[k], x2direct[k], 1e-12);
  }
}

}  // namespace
