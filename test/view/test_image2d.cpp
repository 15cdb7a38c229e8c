// The 2-D path (grid images, composition), colouring of loaded clouds and the camera maths, pixel-exact.
#include <cmath>

#include <gtest/gtest.h>

#include <tricam/view/cloud.h>
#include <tricam/view/image2d.h>
#include <tricam/view/scene.h>

namespace tricam::view {
namespace {

const float kNaN = std::nanf("");

/// A 3 × 2 organized cloud; point 4 (u = 1, v = 1) has no depth.
Cloud smallCloud() {
  Cloud c;
  c.path = "small.pcd";
  c.width = 3;
  c.height = 2;
  c.x = {0, 1, 2, 0, kNaN, 2};
  c.y = {0, 0, 0, 1, 1, 1};
  c.z = {1, 2, 3, 4, 5, 6};
  c.rgba = {0xff0a141eu, 0xff28323cu, 0x00ffffffu, 0xff465a64u, 0xff000000u, 0xff6e7882u};
  c.has_alpha = true;
  c.field_names = {"x", "y", "z", "rgba", "visible", "occluded", "source"};
  // seen by all, compensated, no colour, occluded in right, (invalid), occluded in left
  c.scalars["visible"] = {3, 2, 0, 1, 0, 0};
  c.scalars["occluded"] = {0, 1, 0, 2, 0, 1};
  c.scalars["source"] = {1, 2, 0, 1, 0, 0};
  return c;
}

const Rgb kBg{5, 6, 7};

TEST(Grid, OnePixelPerPointBackgroundWhereNoDepth) {
  const Cloud c = smallCloud();
  const ColourContext ctx = makeContext({c}, parseMode("validity"), 0, {});
  const cv::Mat img = gridImage(c, colourise(c, parseMode("validity"), ctx), kBg, 1);
  ASSERT_EQ(img.cols, 3);
  ASSERT_EQ(img.rows, 2);
  EXPECT_EQ(pixelAt(img, 0, 0), categoryColour(Category::kSeenByAll));
  EXPECT_EQ(pixelAt(img, 1, 0), categoryColour(Category::kCompensated));
  EXPECT_EQ(pixelAt(img, 2, 0), categoryColour(Category::kNoColour));
  EXPECT_EQ(pixelAt(img, 0, 1), categoryColour(Category::kOccludedOther));
  EXPECT_EQ(pixelAt(img, 1, 1), kBg);
  EXPECT_EQ(pixelAt(img, 2, 1), categoryColour(Category::kOccludedFirst));
}

TEST(Grid, RgbUpscaledBlocks) {
  const Cloud c = smallCloud();
  const cv::Mat img = gridImage(c, colourise(c, parseMode("rgb"), {}), kBg, 3);
  ASSERT_EQ(img.cols, 9);
  ASSERT_EQ(img.rows, 6);
  for (int dy = 0; dy < 3; ++dy)
    for (int dx = 0; dx < 3; ++dx) {
      EXPECT_EQ(pixelAt(img, dx, dy), (Rgb{10, 20, 30}));
      EXPECT_EQ(pixelAt(img, 3 + dx, dy), (Rgb{40, 50, 60}));
      EXPECT_EQ(pixelAt(img, 6 + dx, dy), kNoColour);  // source 0 (its alpha 0 too)
      EXPECT_EQ(pixelAt(img, 3 + dx, 3 + dy), kBg);
      EXPECT_EQ(pixelAt(img, 6 + dx, 3 + dy), kNoColour);  // source 0 although alpha 255
    }
}

TEST(Grid, UnorganizedIsAnErrorNamingTheFile) {
  Cloud c = smallCloud();
  c.width = 6;
  c.height = 1;
  try {
    gridImage(c, std::vector<Rgb>(6), kBg, 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("small.pcd: not an organized cloud"), std::string::npos);
  }
}

TEST(Colourise, RgbWithoutSourceUsesAlphaAndRgbFieldHasNoAlpha) {
  Cloud c = smallCloud();
  c.scalars.clear();
  std::vector<Rgb> col = colourise(c, parseMode("rgb"), {});
  EXPECT_EQ(col[2], kNoColour);          // alpha 0
  EXPECT_EQ(col[4], (Rgb{0, 0, 0}));     // alpha 255, black
  c.has_alpha = false;                   // an `rgb` field: every point coloured
  col = colourise(c, parseMode("rgb"), {});
  EXPECT_EQ(col[2], (Rgb{255, 255, 255}));
}

TEST(Colourise, OverlayTintsOccludedPoints) {
  const Cloud c = smallCloud();
  const std::vector<Rgb> col = colourise(c, parseMode("overlay"), {});
  EXPECT_EQ(col[0], (Rgb{10, 20, 30}));                                                 // not occluded
  EXPECT_EQ(col[1], blend({40, 50, 60}, categoryColour(Category::kOccludedFirst), 0.5));  // compensated
  EXPECT_EQ(col[3], blend({70, 90, 100}, categoryColour(Category::kOccludedOther), 0.5));
  EXPECT_EQ(col[5], blend(kNoColour, categoryColour(Category::kOccludedFirst), 0.5));
}

TEST(Colourise, DepthRangeOverFinitePointsOnly) {
  const Cloud c = smallCloud();
  const ModeSpec depth = parseMode("depth");
  const ColourContext ctx = makeContext({c}, depth, 0, {});
  EXPECT_DOUBLE_EQ(ctx.min, 1.0);
  EXPECT_DOUBLE_EQ(ctx.max, 6.0);  // z = 5 belongs to the point without x
  const std::vector<Rgb> col = colourise(c, depth, ctx);
  EXPECT_EQ(col[0], colormap(0.0));
  EXPECT_EQ(col[5], colormap(1.0));
  EXPECT_EQ(col[2], colormap(0.4));
  const double range[2] = {0.0, 2.0};
  const ColourContext fixed = makeContext({c}, depth, 0, {}, range);
  EXPECT_EQ(colourise(c, depth, fixed)[0], colormap(0.5));
  const Legend l = makeLegend(depth, ctx);
  EXPECT_TRUE(l.bar);
  EXPECT_DOUBLE_EQ(l.max, 6.0);
}

TEST(Colourise, CameraCountFromRigOrMasks) {
  Cloud c = smallCloud();
  EXPECT_EQ(makeContext({c}, parseMode("validity"), 0, {}).num_cameras, 2);
  EXPECT_EQ(makeContext({c}, parseMode("validity"), 3, {}).num_cameras, 3);
  c.scalars["visible"][0] = 7;
  EXPECT_EQ(makeContext({c}, parseMode("validity"), 0, {}).num_cameras, 3);
}

TEST(Colourise, MissingScalarNamesFileAndField) {
  const Cloud c = smallCloud();
  try {
    colourise(c, parseMode("field:bogus"), {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("small.pcd: no field 'bogus'"), std::string::npos);
  }
}

TEST(Legend, EntriesPerMode) {
  ColourContext ctx;
  EXPECT_EQ(makeLegend(parseMode("validity"), ctx).entries.size(), static_cast<std::size_t>(kCategoryCount));
  EXPECT_EQ(makeLegend(parseMode("source"), ctx).entries.size(), 3u);  // none, left, right
  EXPECT_EQ(makeLegend(parseMode("rgb"), ctx).entries.size(), 1u);
}

TEST(Compose, SideBySideWithTitlesAndLegend) {
  cv::Mat a(30, 40, CV_8UC3, cv::Scalar(0, 0, 255)), b(20, 40, CV_8UC3, cv::Scalar(255, 0, 0));
  Legend legend;
  legend.entries = {{"x", Rgb{1, 200, 3}}};
  Layout l;
  const cv::Mat img = compose({a, b}, {"A", "B"}, legend, kBg, &l);
  EXPECT_EQ(l.panel_width, 40);
  EXPECT_EQ(l.panel_height, 30);
  EXPECT_EQ(l.title_height, kTitleHeight);
  EXPECT_GT(l.legend_height, 0);
  EXPECT_EQ(img.cols, 80);
  EXPECT_EQ(img.rows, kTitleHeight + 30 + l.legend_height);
  EXPECT_EQ(pixelAt(img, 0, kTitleHeight), (Rgb{255, 0, 0}));
  EXPECT_EQ(pixelAt(img, 39, kTitleHeight + 29), (Rgb{255, 0, 0}));
  EXPECT_EQ(pixelAt(img, 40, kTitleHeight), (Rgb{0, 0, 255}));
  EXPECT_EQ(pixelAt(img, 79, kTitleHeight + 19), (Rgb{0, 0, 255}));
  EXPECT_EQ(pixelAt(img, 79, kTitleHeight + 20), kBg);  // the shorter panel is padded
  int swatch = 0, title_ink = 0;
  for (int y = kTitleHeight + 30; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) swatch += pixelAt(img, x, y) == (Rgb{1, 200, 3});
  for (int y = 0; y < kTitleHeight; ++y)
    for (int x = 0; x < img.cols; ++x) title_ink += pixelAt(img, x, y) != kBg;
  EXPECT_EQ(swatch, 14 * 14);
  EXPECT_GT(title_ink, 10);
}

TEST(Compose, NoTitlesNoLegendIsThePanel) {
  cv::Mat a(3, 4, CV_8UC3, cv::Scalar(1, 2, 3));
  const cv::Mat img = compose({a}, {}, Legend{}, kBg);
  ASSERT_EQ(img.cols, 4);
  ASSERT_EQ(img.rows, 3);
  EXPECT_EQ(pixelAt(img, 3, 2), (Rgb{3, 2, 1}));
}

TEST(Camera, TofDefaultPinhole) {
  const CameraModel m = defaultTofModel();
  int w = 0, h = 0;
  defaultPanelSize(m, w, h);
  EXPECT_EQ(w, 704);
  EXPECT_EQ(h, 576);
  const CameraSetup s = pinholeSetup(m, Pose{}, 176, 144);
  EXPECT_NEAR(s.view_angle_deg, 2 * std::atan(72.0 / 250.0) * 180 / M_PI, 1e-12);
  EXPECT_NEAR(s.window_center_x, -1.0 / 176, 1e-15);  // cx = 88 is right of the centre 87.5
  EXPECT_NEAR(s.window_center_y, 1.0 / 144, 1e-15);
  EXPECT_EQ(s.position, (std::array<double, 3>{0, 0, 0}));
  EXPECT_EQ(s.focal_point, (std::array<double, 3>{0, 0, 1}));
  EXPECT_EQ(s.view_up, (std::array<double, 3>{0, -1, 0}));
  // 4× panel: same angle, principal point (88 + 0.5) · 4 − 0.5 = 353.5 → centre (704 − 1 − 707) / 704.
  const CameraSetup s4 = pinholeSetup(m, Pose{}, 704, 576);
  EXPECT_NEAR(s4.view_angle_deg, s.view_angle_deg, 1e-12);
  EXPECT_NEAR(s4.window_center_x, -4.0 / 704, 1e-15);
}

TEST(Camera, ColourCameraCentreAndAxes) {
  // Camera rotated 90° about y: x_c = R x + t with R = [[0,0,-1],[0,1,0],[1,0,0]], t = (0.1, 0.2, 0.3).
  Pose p;
  p.R = {0, 0, -1, 0, 1, 0, 1, 0, 0};
  p.t = {0.1, 0.2, 0.3};
  CameraModel m = defaultTofModel();
  const CameraSetup s = pinholeSetup(m, p, 176, 144);
  // centre −Rᵀt = −(0.3, 0.2, −0.1); optical axis Rᵀ e_z = (1, 0, 0); up Rᵀ(−e_y) = (0, −1, 0).
  EXPECT_NEAR(s.position[0], -0.3, 1e-15);
  EXPECT_NEAR(s.position[1], -0.2, 1e-15);
  EXPECT_NEAR(s.position[2], 0.1, 1e-15);
  EXPECT_NEAR(s.focal_point[0] - s.position[0], 1.0, 1e-15);
  EXPECT_NEAR(s.focal_point[2] - s.position[2], 0.0, 1e-15);
  EXPECT_EQ(s.view_up, (std::array<double, 3>{0, -1, 0}));
}

TEST(Camera, OrbitDirections) {
  const std::array<double, 3> c{1, 2, 3};
  const CameraSetup front = orbitSetup(c, 1.0, 0, 0);
  const double d = 1.0 / std::sin(15 * M_PI / 180);
  EXPECT_NEAR(front.position[2], 3 - d, 1e-12);  // behind the centre on the ToF's side, looking +z
  EXPECT_NEAR(front.position[0], 1, 1e-12);
  const CameraSetup right = orbitSetup(c, 1.0, 90, 0);  // eye moved to +x
  EXPECT_NEAR(right.position[0], 1 + d, 1e-12);
  EXPECT_NEAR(right.position[2], 3, 1e-12);
  const CameraSetup top = orbitSetup(c, 1.0, 0, 90);  // eye moved up (−y), looking down
  EXPECT_NEAR(top.position[1], 2 - d, 1e-12);
  EXPECT_NEAR(top.view_up[2], 1, 1e-12);  // +z (away from the ToF) is up in the image
  EXPECT_EQ(top.focal_point, c);
}

TEST(Scene, FinitePointsAndBoundingSphere) {
  const Cloud c = smallCloud();
  const PointSet s = finitePoints(c, std::vector<Rgb>(6, Rgb{1, 2, 3}));
  ASSERT_EQ(s.size(), 5u);
  EXPECT_EQ(s.xyz[3 * 4 + 2], 6.0f);
  std::array<double, 3> centre;
  double r = 0;
  PointSet two;
  two.xyz = {0, 0, 0, 2, 0, 0};
  two.rgb.resize(2);
  boundingSphere({two}, centre, r);
  EXPECT_DOUBLE_EQ(centre[0], 1.0);
  EXPECT_DOUBLE_EQ(r, 1.0);
  EXPECT_THROW(boundingSphere({PointSet{}}, centre, r), std::runtime_error);
}

}  // namespace
}  // namespace tricam::view

namespace tricam::view {
namespace {

TEST(Scene, NearestPerPixelKeepsWhatTheDepthTestShows) {
  // ToF view at 176 × 144: point (u, v, z) back-projected lands on pixel (u, v).
  const CameraSetup cam = pinholeSetup(defaultTofModel(), Pose{}, 176, 144);
  PointSet s;
  auto add = [&](double u, double v, double z, std::uint8_t tag) {
    s.xyz.push_back(static_cast<float>((u - 88) / 250 * z));
    s.xyz.push_back(static_cast<float>((v - 72) / 250 * z));
    s.xyz.push_back(static_cast<float>(z));
    s.rgb.push_back({tag, 0, 0});
  };
  add(10, 20, 3.0, 1);   // pixel (10, 20), far
  add(10, 20, 1.0, 2);   // same pixel, nearest: kept
  add(10.3, 19.8, 2.0, 3);  // same pixel, middle
  add(11, 20, 5.0, 4);   // next pixel: kept
  add(300, 20, 1.0, 5);  // far outside the image: dropped
  add(176, 20, 1.0, 6);  // the first column right of the image: kept with margin 1
  for (float c : {0.f, 0.f, -1.f}) s.xyz.push_back(c);  // behind the camera: dropped
  s.rgb.push_back({7, 0, 0});
  const PointSet kept = nearestPerPixel(s, cam, 176, 144, 1);
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_EQ(kept.rgb[0].r, 2);
  EXPECT_EQ(kept.rgb[1].r, 4);
  EXPECT_EQ(kept.rgb[2].r, 6);
  EXPECT_EQ(nearestPerPixel(s, cam, 176, 144, 0).size(), 2u);
}

}  // namespace
}  // namespace tricam::view
