// End-to-end tests of tricam-view: clouds written here, the tool run as a subprocess with DISPLAY unset (it
// starts its own Xvfb), pixels of the PNG checked.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <regex>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <tricam/core/rig.h>
#include <tricam/view/categories.h>
#include <tricam/view/image2d.h>

#include "test_clouds.h"

namespace tricam::view {
namespace {

namespace fs = std::filesystem;
using namespace tricam::view::test;

struct RunResult {
  int status = -1;
  std::string output;  // stdout and stderr
};

class ViewTool : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(TRICAM_TEST_TMP) / info->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  /// Runs the tool with `args`, DISPLAY unset unless `env` sets it.
  static RunResult run(const std::string& args, const std::string& env = "-u DISPLAY") {
    const std::string cmd = "env " + env + " " + TRICAM_VIEW_EXE + " " + args + " 2>&1";
    RunResult r;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    std::size_t k;
    while ((k = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, k);
    const int s = pclose(p);
    r.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
    return r;
  }
  static cv::Mat read(const std::string& file) { return cv::imread(file, cv::IMREAD_COLOR); }

  fs::path dir_;
};

const Rgb kBlack{0, 0, 0};

Rgb bandColour(int u, int v) {
  if (!validPixel(u, v)) return kBlack;
  const Masks m = masksOfBand(bandOf(u));
  return categoryColour(classify(m.visible, m.occluded, m.source, 2));
}

// The ToF view at the ToF's own resolution puts every point on its own pixel: the rendering must equal the
// expected category image exactly — each category colour where its points project, background elsewhere.
TEST_F(ViewTool, ValidityTofViewAtNativeSizeIsExact) {
  pcl::io::savePCDFileBinary(path("bands.pcd"), bandCloud());
  const RunResult r = run(path("bands.pcd") + " --out " + path("out.png") +
                    " --mode validity --view tof --size 176x144 --point-size 1 --legend off");
  ASSERT_EQ(r.status, 0) << r.output;
  const cv::Mat img = read(path("out.png"));
  ASSERT_EQ(img.cols, 176);
  ASSERT_EQ(img.rows, 144);
  int wrong = 0;
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u)
      if (pixelAt(img, u, v) != bandColour(u, v) && ++wrong < 5)
        ADD_FAILURE() << "pixel (" << u << ", " << v << ")";
  EXPECT_EQ(wrong, 0);
  // And the same as the 2-D grid product.
  const RunResult g = run(path("bands.pcd") + " --out " + path("grid.png") + " --mode validity --view grid");
  ASSERT_EQ(g.status, 0) << g.output;
  const cv::Mat grid = read(path("grid.png"));
  ASSERT_EQ(grid.size(), img.size());
  EXPECT_EQ(cv::norm(grid, img, cv::NORM_INF), 0.0);
}

// Default size (4×: 704 × 576) with the legend and 2-px points: point (u, v) is the 2 × 2 block at (4u + 1,
// 4v + 1); the gaps between points are background; the legend strip shows every category's swatch.
TEST_F(ViewTool, ValidityLegendAndUpscaledProjection) {
  pcl::io::savePCDFileBinary(path("bands.pcd"), bandCloud());
  const RunResult r = run(path("bands.pcd") + " --out " + path("out.png") + " --mode validity --point-size 2");
  ASSERT_EQ(r.status, 0) << r.output;
  const cv::Mat img = read(path("out.png"));
  ASSERT_EQ(img.cols, 704);
  ASSERT_GT(img.rows, 576);
  for (int band = 0; band < 6; ++band) {
    const int u = 8 + 24 * band + 12, v = 72;
    const Rgb want = bandColour(u, v);
    EXPECT_EQ(pixelAt(img, 4 * u + 1, 4 * v + 1), want) << "band " << band;
    EXPECT_EQ(pixelAt(img, 4 * u + 2, 4 * v + 2), want) << "band " << band;
    EXPECT_EQ(pixelAt(img, 4 * u + 3, 4 * v + 3), kBlack) << "between points, band " << band;
    int in_legend = 0;
    for (int y = 576; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) in_legend += pixelAt(img, x, y) == want;
    EXPECT_GE(in_legend, 14 * 14) << "legend swatch of band " << band;
  }
  EXPECT_EQ(pixelAt(img, 10, 10), kBlack);    // invalid border
  EXPECT_EQ(pixelAt(img, 700, 300), kBlack);  // right of the last band
}

// Without --point-size the points are as large as a ToF pixel's footprint in the view (4 px at 4x), so the
// surface is closed: the pixels between neighbouring points take the band's colour, not the background.
TEST_F(ViewTool, DefaultPointSizeClosesTheSurface) {
  pcl::io::savePCDFileBinary(path("bands.pcd"), bandCloud());
  const RunResult r = run(path("bands.pcd") + " --out " + path("closed.png") + " --mode validity --legend off");
  ASSERT_EQ(r.status, 0) << r.output;
  const cv::Mat img = read(path("closed.png"));
  ASSERT_EQ(img.cols, 704);
  for (int band = 0; band < 6; ++band) {
    const int u = 8 + 24 * band + 12, v = 72;
    for (int d = 0; d < 4; ++d)
      EXPECT_EQ(pixelAt(img, 4 * u + d, 4 * v + d), bandColour(u, v)) << "band " << band << ", offset " << d;
  }
}

// Fig. 9 layout: three clouds side by side under titles; each panel shows its own cloud.
TEST_F(ViewTool, SideBySideWithTitles) {
  const Masks kinds[3] = {seenByAll(), occludedLeft(), compensated()};
  std::string files;
  for (int k = 0; k < 3; ++k) {
    pcl::PointCloud<PointFused> c = bandCloud();
    for (auto& p : c.points)
      if (std::isfinite(p.z)) p.visible = kinds[k].visible, p.occluded = kinds[k].occluded, p.source = kinds[k].source;
    const std::string f = path("c" + std::to_string(k) + ".pcd");
    pcl::io::savePCDFileBinary(f, c);
    files += f + " ";
  }
  const RunResult r = run(files + "--out " + path("out.png") +
                    " --mode validity --size 176x144 --point-size 1 --titles 'not detected,detected,compensated'");
  ASSERT_EQ(r.status, 0) << r.output;
  const cv::Mat img = read(path("out.png"));
  ASSERT_EQ(img.cols, 3 * 176);
  ASSERT_GT(img.rows, kTitleHeight + 144);
  for (int k = 0; k < 3; ++k) {
    const Rgb want = categoryColour(classify(kinds[k].visible, kinds[k].occluded, kinds[k].source, 2));
    EXPECT_EQ(pixelAt(img, 176 * k + 21, kTitleHeight + 72), want) << "panel " << k;
    EXPECT_EQ(pixelAt(img, 176 * k + 140, kTitleHeight + 100), want) << "panel " << k;
    EXPECT_EQ(pixelAt(img, 176 * k + 2, kTitleHeight + 72), kBlack) << "panel " << k;
    int ink = 0;  // title text
    for (int y = 0; y < kTitleHeight; ++y)
      for (int x = 176 * k; x < 176 * (k + 1); ++x) ink += pixelAt(img, x, y) != kBlack;
    EXPECT_GT(ink, 20) << "title of panel " << k;
  }
}

/// Number of pixels of the panel (x < w, y < h) that are not background.
int nonBackground(const cv::Mat& img, int w, int h, Rgb bg) {
  int n = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) n += pixelAt(img, x, y) != bg;
  return n;
}

// PointXYZRGBA input; the ToF view projects a point at a known pixel, with and without a rig.
TEST_F(ViewTool, TofViewProjectsAtKnownPixel) {
  pcl::PointCloud<pcl::PointXYZRGBA> c;
  c.push_back(pointAtPixel(40, 30, 1.5, 255, 0, 0));
  c.push_back(pointAtPixel(120, 100, 3.0, 0, 255, 0));
  pcl::io::savePCDFileASCII(path("two.pcd"), c);
  const RunResult r = run(path("two.pcd") + " --out " + path("out.png") +
                    " --size 176x144 --point-size 1 --legend off --background 10,20,30");
  ASSERT_EQ(r.status, 0) << r.output;
  const cv::Mat img = read(path("out.png"));
  EXPECT_EQ(pixelAt(img, 40, 30), (Rgb{255, 0, 0}));
  EXPECT_EQ(pixelAt(img, 120, 100), (Rgb{0, 255, 0}));
  EXPECT_EQ(nonBackground(img, 176, 144, {10, 20, 30}), 2);

  // A rig whose ToF has f = 200, c = (60, 50): the red point (x/z = −48/250, y/z = −42/250) moves to
  // u = 60 + 200 · (−0.192) = 21.6, v = 50 + 200 · (−0.168) = 16.4 → pixel (22, 16).
  Rig rig;
  rig.tof.width = 176;
  rig.tof.height = 144;
  rig.tof.fx = rig.tof.fy = 200;
  rig.tof.cx = 60;
  rig.tof.cy = 50;
  ColorCamera cam;
  cam.name = "left";
  cam.model = rig.tof;
  rig.cameras = {cam};
  rig.save(path("rig.yaml"));
  const RunResult rr = run(path("two.pcd") + " --out " + path("rig.png") + " --rig " + path("rig.yaml") +
                     " --size 176x144 --point-size 1 --legend off");
  ASSERT_EQ(rr.status, 0) << rr.output;
  const cv::Mat ri = read(path("rig.png"));
  EXPECT_EQ(pixelAt(ri, 22, 16), (Rgb{255, 0, 0}));
  EXPECT_EQ(nonBackground(ri, 176, 144, kBlack), 2);
}

// --view left/right: the camera's pose (rotated and translated) and intrinsics. Points are placed so that each
// projects onto a chosen pixel centre of its camera.
TEST_F(ViewTool, ColourCameraViewsUseTheRigPose) {
  Rig rig;
  rig.tof.width = 176;
  rig.tof.height = 144;
  rig.tof.fx = rig.tof.fy = 250;
  rig.tof.cx = 88;
  rig.tof.cy = 72;
  for (int k = 0; k < 2; ++k) {
    ColorCamera cam;
    cam.name = k == 0 ? "left" : "right";
    cam.model.width = 320;
    cam.model.height = 240;
    cam.model.fx = cam.model.fy = 300;
    cam.model.cx = 160;
    cam.model.cy = 120;
    cam.pose = Pose::fromRvecTvec({0.05, k == 0 ? 0.1 : -0.1, 0.02}, {k == 0 ? 0.06 : -0.06, 0.01, 0.0});
    rig.cameras.push_back(cam);
  }
  rig.save(path("rig.yaml"));
  // Pixel (250, 60) of the left camera at depth 2 and pixel (70, 200) of the right camera at depth 1.5.
  auto tofPoint = [&](int c, double u, double v, double z) {
    const CameraModel& m = rig.cameras[c].model;
    const double xc[3] = {(u - m.cx) / m.fx * z, (v - m.cy) / m.fy * z, z};
    double xt[3];
    rig.cameras[c].pose.inverse().apply(xc, xt);
    pcl::PointXYZRGBA p;
    p.x = static_cast<float>(xt[0]);
    p.y = static_cast<float>(xt[1]);
    p.z = static_cast<float>(xt[2]);
    p.rgba = 0xffffffffu;
    return p;
  };
  pcl::PointCloud<pcl::PointXYZRGBA> cl;
  cl.push_back(tofPoint(0, 250, 60, 2.0));
  cl.push_back(tofPoint(1, 70, 200, 1.5));
  pcl::io::savePCDFileBinary(path("pts.pcd"), cl);
  const Rgb white{255, 255, 255};
  for (const char* view : {"left", "right"}) {
    const std::string out = path(std::string(view) + ".png");
    const RunResult r = run(path("pts.pcd") + " --out " + out + " --rig " + path("rig.yaml") + " --view " + view +
                      " --size 320x240 --point-size 1 --legend off");
    ASSERT_EQ(r.status, 0) << r.output;
    const cv::Mat img = read(out);
    ASSERT_EQ(img.cols, 320);
    if (std::string(view) == "left")
      EXPECT_EQ(pixelAt(img, 250, 60), white);
    else
      EXPECT_EQ(pixelAt(img, 70, 200), white);
  }
}

// Orbit views around the centroid: two points at centre ± 0.5 m along z.
TEST_F(ViewTool, OrbitAzimuthAndElevation) {
  pcl::PointCloud<pcl::PointXYZRGBA> c;
  pcl::PointXYZRGBA near_p, far_p;
  near_p.x = far_p.x = 0.2f;
  near_p.y = far_p.y = -0.1f;
  near_p.z = 2.5f;
  far_p.z = 3.5f;
  near_p.rgba = 0xff0000ffu;  // blue, the near one (smaller z)
  far_p.rgba = 0xffff0000u;   // red, the far one
  c.push_back(near_p);
  c.push_back(far_p);
  pcl::io::savePCDFileASCII(path("pair.pcd"), c);
  auto render = [&](const std::string& view) {
    const std::string out = path("o.png");
    const RunResult r = run(path("pair.pcd") + " --out " + out + " --view " + view +
                      " --size 201x201 --point-size 3 --legend off");
    EXPECT_EQ(r.status, 0) << r.output;
    return read(out);
  };
  const Rgb blue{0, 0, 255}, red{255, 0, 0};
  // Seen from the ToF's direction both are on the axis through the centre: the near blue one hides the red.
  cv::Mat img = render("orbit:0,0");
  EXPECT_EQ(pixelAt(img, 100, 100), blue);
  EXPECT_EQ(nonBackground(img, 201, 201, kBlack), 9);
  // From +x (azimuth 90°): +z is to the right — red right of the centre, blue left, at equal distances.
  img = render("orbit:90,0");
  int red_x = -1, blue_x = -1;
  for (int x = 0; x < 201; ++x) {
    if (pixelAt(img, x, 100) == red) red_x = x;
    if (pixelAt(img, x, 100) == blue) blue_x = x;
  }
  EXPECT_GT(red_x, 101);
  EXPECT_LT(blue_x, 99);
  EXPECT_NEAR(red_x - 100, 100 - blue_x, 2);
  // From above (elevation 90°): +z is up — red above the centre.
  img = render("orbit:0,90");
  int red_y = -1;
  for (int y = 0; y < 201; ++y)
    if (pixelAt(img, 100, y) == red) red_y = y;
  EXPECT_GE(red_y, 0);
  EXPECT_LT(red_y, 99);
}

// Depth colormap: nearest point blue, farthest red, colour bar in the legend.
TEST_F(ViewTool, DepthColormapAndBar) {
  pcl::io::savePCDFileBinary(path("bands.pcd"), bandCloud());
  const RunResult r = run(path("bands.pcd") + " --out " + path("out.png") + " --mode depth --size 176x144 --point-size 1");
  ASSERT_EQ(r.status, 0) << r.output;
  const cv::Mat img = read(path("out.png"));
  EXPECT_EQ(pixelAt(img, 9, 50), (Rgb{0, 0, 255}));     // u = 9: the nearest valid column
  EXPECT_EQ(pixelAt(img, 151, 50), (Rgb{255, 0, 0}));   // u = 151: the farthest
  int blue = 0, red = 0;
  for (int y = 144; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      blue += pixelAt(img, x, y) == Rgb{0, 0, 255};
      red += pixelAt(img, x, y) == Rgb{255, 0, 0};
    }
  EXPECT_GE(blue, 14);  // the bar's first and last columns
  EXPECT_GE(red, 14);
}

// The 2-D products need no X at all: PATH without Xvfb and no DISPLAY.
TEST_F(ViewTool, GridNeedsNoX) {
  pcl::io::savePCDFileBinary(path("bands.pcd"), bandCloud());
  const RunResult r = run(path("bands.pcd") + " --out " + path("rgb.png") + " --view grid --scale 2",
                    "-u DISPLAY PATH=/nonexistent");
  ASSERT_EQ(r.status, 0) << r.output;
  const cv::Mat img = read(path("rgb.png"));
  ASSERT_EQ(img.cols, 352);
  ASSERT_EQ(img.rows, 288);
  EXPECT_EQ(pixelAt(img, 2 * 20, 2 * 50), (Rgb{200, 30, 30}));       // band 0: coloured
  EXPECT_EQ(pixelAt(img, 2 * 68 + 1, 2 * 50 + 1), kNoColour);         // band 2: occluded, no colour
  EXPECT_EQ(pixelAt(img, 0, 0), kBlack);
  const RunResult o = run(path("bands.pcd") + " --out " + path("ov.png") + " --view grid --mode overlay",
                    "-u DISPLAY PATH=/nonexistent");
  ASSERT_EQ(o.status, 0) << o.output;
  const cv::Mat ov = read(path("ov.png"));
  EXPECT_EQ(pixelAt(ov, 20, 50), (Rgb{200, 30, 30}));
  EXPECT_EQ(pixelAt(ov, 68, 50), blend(kNoColour, categoryColour(Category::kOccludedFirst), 0.5));
  EXPECT_EQ(pixelAt(ov, 92, 50), blend({200, 30, 30}, categoryColour(Category::kOccludedOther), 0.5));
  EXPECT_EQ(pixelAt(ov, 116, 50), blend({200, 30, 30}, categoryColour(Category::kOccludedFirst), 0.5));
}

// Any numeric field, and PointXYZRGB's packed float `rgb` field.
TEST_F(ViewTool, AnyFieldAndRgbField) {
  pcl::PointCloud<pcl::PointXYZI> xi;
  pcl::PointXYZI a;
  a.x = 0;
  a.y = 0;
  a.z = 1;
  a.intensity = 5;
  xi.push_back(a);
  a.x = 0.2f;
  a.intensity = 10;
  xi.push_back(a);  // pixel (88 + 50, 72)
  pcl::io::savePCDFileASCII(path("xi.pcd"), xi);
  RunResult r = run(path("xi.pcd") + " --out " + path("i.png") + " --mode field:intensity --size 176x144 --point-size 1");
  ASSERT_EQ(r.status, 0) << r.output;
  cv::Mat img = read(path("i.png"));
  EXPECT_EQ(pixelAt(img, 88, 72), colormap(0.0));
  EXPECT_EQ(pixelAt(img, 138, 72), colormap(1.0));
  r = run(path("xi.pcd") + " --out " + path("bad.png") + " --mode rgb");  // rgb mode without colour
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("xi.pcd: no field 'rgb' or 'rgba'"), std::string::npos) << r.output;

  pcl::PointCloud<pcl::PointXYZRGB> xrgb;
  pcl::PointXYZRGB p;
  p.x = 0;
  p.y = 0;
  p.z = 1;
  p.r = 1;
  p.g = 100;
  p.b = 200;
  xrgb.push_back(p);
  pcl::io::savePCDFileASCII(path("xrgb.pcd"), xrgb);
  r = run(path("xrgb.pcd") + " --out " + path("rgb.png") + " --size 176x144 --point-size 1");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(pixelAt(read(path("rgb.png")), 88, 72), (Rgb{1, 100, 200}));
}

// The private Xvfb is gone when the tool has exited; a DISPLAY that cannot be opened falls back to Xvfb.
TEST_F(ViewTool, XvfbStartedAndStopped) {
  pcl::io::savePCDFileBinary(path("bands.pcd"), bandCloud());
  const RunResult r = run(path("bands.pcd") + " --out " + path("out.png") + " --verbose");
  ASSERT_EQ(r.status, 0) << r.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex("started Xvfb on :([0-9]+)"))) << r.output;
  EXPECT_FALSE(fs::exists("/tmp/.X11-unix/X" + m[1].str())) << "Xvfb :" << m[1] << " still running";
  EXPECT_FALSE(fs::exists("/tmp/.X" + m[1].str() + "-lock"));
  const RunResult b = run(path("bands.pcd") + " --out " + path("b.png"), "DISPLAY=:4711");
  ASSERT_EQ(b.status, 0) << b.output;
  EXPECT_NE(b.output.find("cannot open DISPLAY=:4711; starting a private Xvfb"), std::string::npos) << b.output;
}

// Bad input never leaves an image behind.
TEST_F(ViewTool, BadInputWritesNoImage) {
  writeText(path("garbage.pcd"), "not a pcd\n");
  pcl::io::savePCDFileBinary(path("bands.pcd"), bandCloud());
  // One good and one bad file: nothing is written.
  const RunResult r = run(path("bands.pcd") + " " + path("garbage.pcd") + " --out " + path("out.png"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("garbage.pcd: cannot read it as a PCD file"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(path("out.png")));
  const RunResult u = run(path("bands.pcd") + " --out " + path("out.png") + " --view right --rig /nonexistent/rig.yaml");
  EXPECT_NE(u.status, 0);
  EXPECT_FALSE(fs::exists(path("out.png")));
}

}  // namespace
}  // namespace tricam::view
