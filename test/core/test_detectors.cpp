// The point z-buffer with the real footprint, the mesh z-buffer and the 1-D visibility scan.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include <tricam/core/camera.h>
#include <tricam/core/occlusion.h>
#include <tricam/core/visibility.h>

namespace {

using namespace tricam;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// A rectified pair as the Middlebury rig builds it: colour u = x − d, so with parallax scale 1 a point's
// depth 1/d gives parallax d. One row: a far wall (disparity 2) and a 3-pixel near block (disparity 8).
struct Row {
  std::vector<float> u, v, z, fx, fy;
  std::vector<std::uint8_t> st;
  void add(float x, float d) {
    u.push_back(x - d);
    v.push_back(0.0f);
    z.push_back(1.0f / d);
    fx.push_back(0.5f);  // one ToF pixel at 1:1 resolution: half a colour pixel either side
    fy.push_back(0.5f);
    st.push_back(kVisible);
  }
};

Row wallWithBlock() {
  Row r;
  for (int x = 0; x < 30; ++x) r.add(static_cast<float>(x), x >= 20 && x < 23 ? 8.0f : 2.0f);
  return r;
}

// The wall points at x = 23 … 28 project to u = 21 … 26; the block covers u = 12 … 14 only, so nothing of the
// wall right of the block is hidden; the wall at x = 14 … 16 (u = 12 … 14) lies behind the block.
std::vector<int> occluded(const Row& r) {
  std::vector<int> out;
  for (std::size_t i = 0; i < r.st.size(); ++i)
    if (r.st[i] == kOccluded) out.push_back(static_cast<int>(i));
  return out;
}

TEST(PointZBuffer, OneToFPixelCoversExactlyItsColourPixel) {
  Row r = wallWithBlock();
  OcclusionParams p;
  p.method = OcclusionMethod::kZBuffer;
  std::vector<float> buf(32);
  detectOcclusionZBuffer(r.u.data(), r.v.data(), r.z.data(), r.fx.data(), r.fy.data(), r.st.data(), r.u.size(), 32,
                         1, p, buf.data(), 1.0f);
  EXPECT_EQ(occluded(r), (std::vector<int>{14, 15, 16}));
  // The buffer holds the block at its three pixels only (no 2-pixel splat).
  EXPECT_FLOAT_EQ(buf[11], 0.5f);
  EXPECT_FLOAT_EQ(buf[12], 0.125f);
  EXPECT_FLOAT_EQ(buf[14], 0.125f);
  EXPECT_FLOAT_EQ(buf[15], 0.5f);
}

TEST(PointZBuffer, ToleranceIsParallaxInColourPixels) {
  // A 1-pixel disparity step (2 → 3): a point 1 px behind is not occluded at tolerance 1, is at 0.5.
  for (float tol : {1.0f, 0.5f}) {
    Row r;
    for (int x = 0; x < 10; ++x) r.add(static_cast<float>(x), x >= 5 ? 3.0f : 2.0f);
    OcclusionParams p;
    p.zbuffer_tolerance_px = tol;
    std::vector<float> buf(16);
    detectOcclusionZBuffer(r.u.data(), r.v.data(), r.z.data(), r.fx.data(), r.fy.data(), r.st.data(), r.u.size(),
                           16, 1, p, buf.data(), 1.0f);
    // u of x = 4 (d 2) is 2, as is u of x = 5 (d 3): the far point shares the near point's pixel.
    EXPECT_EQ(occluded(r), tol < 1.0f ? std::vector<int>{4} : std::vector<int>{}) << tol;
  }
}

TEST(CameraVisibility, ZBufferFootprintIsOneToFPixel) {
  // Through CameraVisibility: identical pinholes, colour camera 0.1 to the right; a wall with a near block.
  CameraModel cam;
  cam.width = 40;
  cam.height = 3;
  cam.fx = cam.fy = 40;
  cam.cx = 19.5;
  cam.cy = 1;
  Pose pose;
  pose.t = {-0.1, 0, 0};
  CameraVisibility view(cam, pose, cam.fx);
  std::vector<float> x, y, z;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 40; ++c) {
      const double d = c >= 25 && c < 28 ? 8.0 : 2.0, Z = 40 * 0.1 / d;
      x.push_back(static_cast<float>((c - 19.5) * Z / 40));
      y.push_back(static_cast<float>((r - 1) * Z / 40));
      z.push_back(static_cast<float>(Z));
    }
  XyzView xyz;
  xyz.x = x.data();
  xyz.y = y.data();
  xyz.z = z.data();
  xyz.width = 40;
  xyz.height = 3;
  for (const auto m : {OcclusionMethod::kZBuffer, OcclusionMethod::kMesh, OcclusionMethod::kVisibility}) {
    OcclusionParams p;
    p.method = m;
    view.compute(xyz, p);
    std::vector<int> occ;
    for (int c = 0; c < 40; ++c)
      if (view.status()[40 + c] == kOccluded) occ.push_back(c);
    // The block (x = 25 … 27, u = 17 … 19) hides the wall at x = 19 … 21 (u = 17 … 19).
    EXPECT_EQ(occ, (std::vector<int>{19, 20, 21})) << toString(m);
  }
}

TEST(MeshZBuffer, TrianglesFillBetweenPointsButNotAcrossEdges) {
  // Two rows: wall at disparity 2, a near block at disparity 8 for x = 20 … 23 (u = 12 … 15).
  const int W = 30, H = 2;
  std::vector<float> u, v, z;
  std::vector<std::uint8_t> st;
  for (int r = 0; r < H; ++r)
    for (int x = 0; x < W; ++x) {
      const float d = x >= 20 && x < 24 ? 8.0f : 2.0f;
      u.push_back(x - d);
      v.push_back(static_cast<float>(r));
      z.push_back(1.0f / d);
      st.push_back(kVisible);
    }
  OcclusionParams p;
  p.method = OcclusionMethod::kMesh;
  std::vector<float> buf(32 * H);
  detectOcclusionMesh(u.data(), v.data(), z.data(), st.data(), W, H, 32, H, p, buf.data(), 1.0f);
  std::vector<int> occ;
  for (int x = 0; x < W; ++x)
    if (st[x] == kOccluded) occ.push_back(x);
  EXPECT_EQ(occ, (std::vector<int>{14, 15, 16, 17}));  // the wall at u = 12 … 15
  // The edge between wall and block (parallax step 6) is not bridged: u = 16 … 17 hold the wall (x = 18, 19),
  // not an interpolation towards the block.
  for (int c = 16; c <= 17; ++c) EXPECT_FLOAT_EQ(buf[c], 2.0f) << c;
}

std::vector<int> visibilityLine(const std::vector<float>& u, const OcclusionParams& p, float sign = 1.0f) {
  std::vector<std::uint8_t> st(u.size(), kVisible);
  detectVisibilityLine(u.data(), sign, st.data(), 0, 1, static_cast<int>(u.size()), p, 1.0f);
  std::vector<int> out;
  for (std::size_t i = 0; i < st.size(); ++i)
    if (st[i] == kOccluded) out.push_back(static_cast<int>(i));
  return out;
}

TEST(VisibilityScan, ThinPoleHidesOnlyWhatIsBehindIt) {
  // Keys along the scan: wall (parallax 0) 0 … 9, a 2-point pole 6 px nearer (keys 16, 17), then the wall
  // again from 12: the wall at keys 12 … 15 lies in the gap left of the pole and is seen, 16 and 17 are hidden.
  std::vector<float> k;
  for (int i = 0; i < 10; ++i) k.push_back(static_cast<float>(i));
  k.push_back(16);
  k.push_back(17);
  for (int i = 12; i < 22; ++i) k.push_back(static_cast<float>(i - 0));
  OcclusionParams p;
  p.visibility_extent = 0.0f;
  EXPECT_EQ(visibilityLine(k, p), (std::vector<int>{16, 17}));
}

TEST(VisibilityScan, SteepSurfaceStaysOneSurface) {
  // A board seen at a grazing angle: its keys advance by 3 per point (parallax step 2 footprints, beyond the
  // discontinuity), then a wall far behind continues. With slope continuation the board is one surface and
  // hides the wall points whose keys fall between its samples; without it, they fall through the gaps.
  std::vector<float> k = {0, 1, 2, 3, 6, 9, 12, 15, 18};
  for (int i = 0; i < 12; ++i) k.push_back(4.5f + i);  // wall: keys 4.5 … 15.5 lie behind the board
  OcclusionParams with;
  with.visibility_extent = 0.0f;
  OcclusionParams without = with;
  without.visibility_slope = 0.0f;
  std::vector<int> hidden_with = visibilityLine(k, with), hidden_without = visibilityLine(k, without);
  std::vector<int> behind;
  for (int i = 9; i < 21; ++i) behind.push_back(i);
  EXPECT_EQ(hidden_with, behind);
  EXPECT_LT(hidden_without.size(), behind.size());
}

TEST(VisibilityScan, LongRunsGiveTheSameResultInBothScanDirections) {
  // 30 in-order points (parallax 0), a surface 20 px behind whose keys 10 … 29 lie under them, then 20 more
  // in-order points: long enough for the block-wise in-order test and the hidden-run loop. The same line is
  // scanned forward (stride 1) and stored reversed with negated keys (stride −1, sign −1).
  std::vector<float> k;
  for (int i = 0; i < 30; ++i) k.push_back(static_cast<float>(i));
  for (int i = 0; i < 20; ++i) k.push_back(10.0f + i);
  for (int i = 0; i < 20; ++i) k.push_back(30.0f + i);
  std::vector<int> expected;
  for (int i = 30; i < 50; ++i) expected.push_back(i);
  const OcclusionParams p;
  EXPECT_EQ(visibilityLine(k, p), expected);
  const int n = static_cast<int>(k.size());
  std::vector<float> r(k.rbegin(), k.rend());
  for (float& x : r) x = -x;
  std::vector<std::uint8_t> st(r.size(), kVisible);
  detectVisibilityLine(r.data(), -1.0f, st.data(), n - 1, -1, n, p, 1.0f);
  std::vector<int> got;
  for (int i = 0; i < n; ++i)
    if (st[n - 1 - i] == kOccluded) got.push_back(i);
  EXPECT_EQ(got, expected);
}

TEST(VisibilityScan, GuardSkipsAnIsolatedNearOutlier) {
  std::vector<float> k;
  for (int i = 0; i < 20; ++i) k.push_back(static_cast<float>(i));
  k[5] = 12.0f;  // one point 7 px nearer than both neighbours
  OcclusionParams p;
  EXPECT_TRUE(visibilityLine(k, p).empty());
  p.visibility_guard = false;
  EXPECT_EQ(visibilityLine(k, p), (std::vector<int>{12}));
  (void)kNaN;
}

TEST(VisibilityScan, ParseAndDefault) {
  EXPECT_EQ(parseOcclusionMethod("mesh"), OcclusionMethod::kMesh);
  EXPECT_EQ(parseOcclusionMethod("visibility"), OcclusionMethod::kVisibility);
  EXPECT_EQ(OcclusionParams{}.method, OcclusionMethod::kVisibility);
  EXPECT_STREQ(toString(OcclusionMethod::kMesh), "mesh");
}

}  // namespace
