// Calibration library on synthetic data with known ground truth (SR4000-like ToF + a 1024×768 colour camera).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <filesystem>
#include <string>

#include <opencv2/calib3d.hpp>

#include <tricam/calibrate/calibration.h>

#include "synthetic_board.h"

namespace tricam {
namespace {

using calib::CameraViews;
using calib::Corners;

double rotationErrorDeg(const Pose& a, const Pose& b) {
  const Pose d = a.compose(b.inverse());
  const auto r = d.rvec();
  return std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]) * 180.0 / M_PI;
}

double translationError(const Pose& a, const Pose& b) {
  return std::hypot(a.t[0] - b.t[0], a.t[1] - b.t[1], a.t[2] - b.t[2]);
}

/// Views of both cameras: projected corners plus Gaussian noise (σ px), nullopt where the board leaves the image.
struct SyntheticRig {
  CameraViews tof, colour;
  std::vector<Pose> board_to_tof;

  explicit SyntheticRig(int n, double sigma_tof = 0.05, double sigma_colour = 0.1, unsigned seed = 7) {
    const calib::Board b = test::board();
    cv::RNG rng(seed);
    tof.name = "tof";
    colour.name = "left";
    board_to_tof = test::boardPoses(n, b);
    for (int k = 0; k < n; ++k) {
      auto add = [&](CameraViews& v, const CameraModel& m, const Pose& p, double sigma, const char* prefix) {
        auto c = test::project(m, p, b);
        if (c) test::addNoise(*c, rng, sigma);
        v.labels.push_back(std::string(prefix) + std::to_string(k) + ".png");
        v.sizes.emplace_back(m.width, m.height);
        v.corners.push_back(c);
      };
      add(tof, test::tofModel(), board_to_tof[k], sigma_tof, "tof");
      add(colour, test::colourModel(), test::tofToColour().compose(board_to_tof[k]), sigma_colour, "left");
    }
  }
};

void expectIntrinsicsNear(const CameraModel& got, const CameraModel& truth) {
  EXPECT_NEAR(got.fx, truth.fx, 0.005 * truth.fx);
  EXPECT_NEAR(got.fy, truth.fy, 0.005 * truth.fy);
  EXPECT_NEAR(got.cx, truth.cx, 1.0);
  EXPECT_NEAR(got.cy, truth.cy, 1.0);
}

TEST(Calibration, SyntheticViewsAreAllUsable) {
  // Guards the fixture: every pose must show the whole board to both cameras, or the tests below measure less.
  const SyntheticRig rig(16);
  for (std::size_t k = 0; k < rig.tof.size(); ++k) {
    EXPECT_TRUE(rig.tof.corners[k].has_value()) << "view " << k;
    EXPECT_TRUE(rig.colour.corners[k].has_value()) << "view " << k;
  }
}

TEST(Calibration, RecoversToFIntrinsicsWithStrongDistortion) {
  const SyntheticRig rig(16);
  const calib::CameraCalibration cal = calib::calibrateIntrinsics(rig.tof, test::board());
  expectIntrinsicsNear(cal.model, test::tofModel());
  // What matters is the whole map, not single coefficients (k2 trades off against k3 and the principal point):
  // a true ray must land within a pixel of its true pixel everywhere in the image, corners included (the
  // acceptance allows 1 px of principal-point error on its own).
  EXPECT_NEAR(cal.model.dist[0], -0.85, 0.05);
  double worst = 0;
  const CameraModel truth = test::tofModel();
  for (int v = 0; v < truth.height; v += 8)
    for (int u = 0; u < truth.width; u += 8) {
      double x, y, uu, vv;
      ASSERT_TRUE(truth.pixelToNormalized(u, v, x, y));
      cal.model.normalizedToPixel(x, y, uu, vv);
      worst = std::max(worst, std::hypot(uu - u, vv - v));
    }
  EXPECT_LT(worst, 1.0) << "px, worst over the image";
  EXPECT_FALSE(cal.k3_free) << "k3 = 0 fits as well here; freeing it would only add the trade-off";
  EXPECT_LT(cal.rms, 0.1);  // σ = 0.05 px noise
  EXPECT_EQ(cal.views.size(), 16u);
  EXPECT_TRUE(cal.dropped.empty());
  // Board poses in the ToF frame within 5 mm: at 1 m a principal point 0.5 px off moves the board sideways by
  // 0.5 / 250 m = 2 mm, so the ToF alone cannot do much better (the rig pose below is held to 2 mm).
  for (std::size_t k = 0; k < cal.views.size(); ++k)
    EXPECT_LT(translationError(cal.board_poses[k], rig.board_to_tof[cal.views[k]]), 0.005) << "view " << k;
}

TEST(Calibration, RecoversRigPoseWithinTwoMillimetresAndAFifthDegree) {
  const SyntheticRig rig(16);
  const calib::RigCalibration cal = calib::calibrateRig({rig.tof, rig.colour}, 0, test::board());
  ASSERT_EQ(cal.pairs.size(), 1u);
  expectIntrinsicsNear(cal.cameras[0].model, test::tofModel());
  expectIntrinsicsNear(cal.cameras[1].model, test::colourModel());
  const Pose& got = cal.pairs[0].pose;
  EXPECT_LT(translationError(got, test::tofToColour()), 0.002);
  EXPECT_LT(rotationErrorDeg(got, test::tofToColour()), 0.2);
  EXPECT_LT(cal.pairs[0].rms, 0.15);
  EXPECT_LT(cal.pairs[0].epipolar_error, 0.3);
  // The rig: the reference as the ToF entry, the other camera posed in its frame.
  EXPECT_EQ(cal.rig.tof_name, "tof");
  EXPECT_EQ(cal.rig.tof.width, 176);
  ASSERT_EQ(cal.rig.cameras.size(), 1u);
  EXPECT_EQ(cal.rig.cameras[0].name, "left");
  EXPECT_LT(translationError(cal.rig.cameras[0].pose, test::tofToColour()), 0.002);
}

TEST(Calibration, JointRefinementKeepsTheTruthAndDoesNotWorsenTheFit) {
  const SyntheticRig rig(16);
  calib::RigCalibration cal = calib::calibrateRig({rig.tof, rig.colour}, 0, test::board());
  const double fixed_rms = cal.pairs[0].rms;
  calib::refineJointly(cal, {rig.tof, rig.colour}, test::board());
  EXPECT_TRUE(cal.joint);
  expectIntrinsicsNear(cal.cameras[0].model, test::tofModel());
  expectIntrinsicsNear(cal.cameras[1].model, test::colourModel());
  EXPECT_LT(translationError(cal.pairs[0].pose, test::tofToColour()), 0.002);
  EXPECT_LT(rotationErrorDeg(cal.pairs[0].pose, test::tofToColour()), 0.2);
  EXPECT_LE(cal.pairs[0].rms, fixed_rms + 1e-6);
  EXPECT_GT(cal.joint_rms, 0.0);
  EXPECT_LT(translationError(cal.rig.cameras[0].pose, cal.pairs[0].pose), 1e-12);
}

TEST(Calibration, JointRefinementMatchesStereoCalibrateForTwoCameras) {
  // For two cameras that see the same views the bundle adjustment solves cv::stereoCalibrate's problem
  // without CALIB_FIX_INTRINSIC: both must land on the same minimum.
  const SyntheticRig rig(12, 0.2, 0.3, 11);
  calib::RigCalibration cal = calib::calibrateRig({rig.tof, rig.colour}, 0, test::board());
  const calib::CameraCalibration tof0 = cal.cameras[0], col0 = cal.cameras[1];
  calib::refineJointly(cal, {rig.tof, rig.colour}, test::board());

  std::vector<std::vector<cv::Point3f>> obj(rig.tof.size(), test::board().objectPoints());
  std::vector<Corners> a, b;
  for (std::size_t k = 0; k < rig.tof.size(); ++k) {
    a.push_back(*rig.tof.corners[k]);
    b.push_back(*rig.colour.corners[k]);
  }
  cv::Mat K1(calib::cameraMatrix(tof0.model)), D1 = calib::distortion(tof0.model);
  cv::Mat K2(calib::cameraMatrix(col0.model)), D2 = calib::distortion(col0.model), R, T, E, F;
  int flags = cv::CALIB_USE_INTRINSIC_GUESS;
  ASSERT_EQ(tof0.k3_free, col0.k3_free) << "the comparison needs one k3 setting for both cameras";
  if (!tof0.k3_free) flags |= cv::CALIB_FIX_K3;
  const double rms = cv::stereoCalibrate(obj, a, b, K1, D1, K2, D2, cv::Size(176, 144), R, T, E, F, flags,
                                         cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-14));
  EXPECT_NEAR(cal.pairs[0].rms, rms, 0.01 * rms);
  EXPECT_NEAR(cal.cameras[0].model.fx, K1.at<double>(0, 0), 0.05);
  EXPECT_NEAR(cal.cameras[1].model.fx, K2.at<double>(0, 0), 0.2);
  EXPECT_LT(translationError(cal.pairs[0].pose, calib::poseFromCv(R, T)), 1e-4);
}

TEST(Calibration, ViewMissingInOneCameraStillServesTheOther) {
  SyntheticRig rig(16);
  rig.colour.corners[3].reset();
  const calib::RigCalibration cal = calib::calibrateRig({rig.tof, rig.colour}, 0, test::board());
  EXPECT_EQ(cal.cameras[0].views.size(), 16u);
  EXPECT_NE(cal.cameras[0].boardPose(3), nullptr);
  EXPECT_EQ(cal.cameras[1].views.size(), 15u);
  ASSERT_EQ(cal.cameras[1].dropped.size(), 1u);
  EXPECT_EQ(cal.cameras[1].dropped[0].view, 3u);
  EXPECT_EQ(cal.cameras[1].dropped[0].reason, "board not found");
  ASSERT_EQ(cal.pairs[0].skipped.size(), 1u);
  EXPECT_EQ(cal.pairs[0].skipped[0].view, 3u);
  EXPECT_EQ(cal.pairs[0].skipped[0].reason, "left: board not found");
  EXPECT_EQ(cal.pairs[0].views.size(), 15u);
}

TEST(Calibration, OutlierViewIsDroppedWithItsReason) {
  SyntheticRig rig(16);
  cv::RNG rng(3);
  test::addNoise(*rig.tof.corners[5], rng, 1.5);  // one badly detected view
  const calib::CameraCalibration cal = calib::calibrateIntrinsics(rig.tof, test::board());
  ASSERT_EQ(cal.dropped.size(), 1u);
  EXPECT_EQ(cal.dropped[0].view, 5u);
  EXPECT_NE(cal.dropped[0].reason.find("outlier: RMS"), std::string::npos) << cal.dropped[0].reason;
  EXPECT_EQ(cal.boardPose(5), nullptr);
  expectIntrinsicsNear(cal.model, test::tofModel());
}

TEST(Calibration, NoBoardAnywhereNamesTheFiles) {
  SyntheticRig rig(4);
  for (auto& c : rig.tof.corners) c.reset();
  try {
    calib::calibrateIntrinsics(rig.tof, test::board());
    FAIL() << "expected CalibrationError";
  } catch (const calib::CalibrationError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("camera 'tof'"), std::string::npos) << m;
    EXPECT_NE(m.find("not found in any"), std::string::npos) << m;
    EXPECT_NE(m.find("tof0.png"), std::string::npos) << m;
    EXPECT_NE(m.find("tof3.png"), std::string::npos) << m;
  }
}

TEST(Calibration, FewerThanThreeViewsNamesTheFiles) {
  SyntheticRig rig(5);
  for (int k = 2; k < 5; ++k) rig.tof.corners[k].reset();
  try {
    calib::calibrateIntrinsics(rig.tof, test::board());
    FAIL() << "expected CalibrationError";
  } catch (const calib::CalibrationError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("only 2 usable view(s), need 3"), std::string::npos) << m;
    EXPECT_NE(m.find("tof1.png"), std::string::npos) << m;
    EXPECT_NE(m.find("tof4.png"), std::string::npos) << m;
  }
}

TEST(Calibration, MismatchedImageSizesNameBothFiles) {
  SyntheticRig rig(4);
  rig.tof.sizes[2] = cv::Size(160, 120);
  try {
    calib::calibrateIntrinsics(rig.tof, test::board());
    FAIL() << "expected CalibrationError";
  } catch (const calib::CalibrationError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("tof0.png is 176x144"), std::string::npos) << m;
    EXPECT_NE(m.find("tof2.png is 160x120"), std::string::npos) << m;
  }
}

TEST(Calibration, DifferentViewCountsAcrossCamerasAreAnError) {
  SyntheticRig rig(6);
  rig.colour.labels.pop_back();
  rig.colour.sizes.pop_back();
  rig.colour.corners.pop_back();
  EXPECT_THROW(calib::calibrateRig({rig.tof, rig.colour}, 0, test::board()), calib::CalibrationError);
}

TEST(Calibration, AmbiguousBoardIsRejected) {
  EXPECT_THROW((calib::Board{cv::Size(6, 6), 0.03}.validate()), calib::CalibrationError);  // quarter turn
  EXPECT_THROW((calib::Board{cv::Size(9, 6), 0.0}.validate()), calib::CalibrationError);
  EXPECT_NO_THROW((calib::Board{cv::Size(9, 6), 0.03}.validate()));
  // Half-turn symmetric (cols + rows even): accepted, the numbering is resolved across cameras.
  EXPECT_NO_THROW((calib::Board{cv::Size(8, 6), 0.03}.validate()));
  EXPECT_TRUE((calib::Board{cv::Size(8, 6), 0.03}.halfTurnSymmetric()));
  EXPECT_FALSE((calib::Board{cv::Size(9, 6), 0.03}.halfTurnSymmetric()));
}

TEST(Calibration, HalfTurnMapsCornerKToCornerNMinus1MinusK) {
  const calib::Board b{cv::Size(8, 6), 0.05};
  const auto obj = b.objectPoints();
  const Pose h = b.halfTurn();
  for (std::size_t k = 0; k < obj.size(); ++k) {
    const double in[3] = {obj[k].x, obj[k].y, obj[k].z};
    double out[3];
    h.apply(in, out);
    const auto& want = obj[obj.size() - 1 - k];
    EXPECT_NEAR(out[0], want.x, 1e-6);  // objectPoints are float
    EXPECT_NEAR(out[1], want.y, 1e-6);
    EXPECT_NEAR(out[2], 0.0, 1e-12);
  }
}

/// An 8×6 board (half-turn symmetric) seen by the ToF and two colour cameras, with each camera's corner order
/// reversed in some views as a detector may return it; the ToF misses views 0–2 (the colour cameras must
/// then agree with each other).
TEST(Calibration, SymmetricBoardNumberingIsAlignedAcrossCameras) {
  const calib::Board b{cv::Size(8, 6), 0.045};
  const Pose to_right = Pose::fromRvecTvec({-0.01, 0.015, -0.004}, {-0.065, -0.001, 0.003});
  cv::RNG rng(11);
  std::vector<CameraViews> cams(3);
  const char* names[3] = {"tof", "left", "right"};
  const std::vector<Pose> poses = test::boardPoses(18, b);
  std::vector<std::vector<std::size_t>> reversed(3);
  for (int c = 0; c < 3; ++c) cams[c].name = names[c];
  for (std::size_t k = 0; k < poses.size(); ++k)
    for (int c = 0; c < 3; ++c) {
      const CameraModel m = c == 0 ? test::tofModel() : test::colourModel();
      const Pose p = c == 0 ? poses[k] : (c == 1 ? test::tofToColour() : to_right).compose(poses[k]);
      auto corners = test::project(m, p, b);
      if (corners) test::addNoise(*corners, rng, c == 0 ? 0.05 : 0.1);
      if (c == 0 && k < 3) corners.reset();
      if (corners && (k * 7 + static_cast<std::size_t>(c) * 3) % 5 < 2) {  // a mix of orders per camera and view
        std::reverse(corners->begin(), corners->end());
        reversed[c].push_back(k);
      }
      cams[c].labels.push_back(std::string(names[c]) + std::to_string(k) + ".png");
      cams[c].sizes.emplace_back(m.width, m.height);
      cams[c].corners.push_back(corners);
    }
  calib::RigOptions opts;
  opts.joint = true;
  const calib::RigCalibration cal = calib::calibrateRig(cams, 0, b, opts);
  ASSERT_EQ(cal.pairs.size(), 2u);
  EXPECT_TRUE(cal.cameras[0].half_turned.empty());  // the reference keeps its order
  // Every view of a colour camera ends up numbered like the ToF's view (or, views 0–2, like the left camera's).
  auto isReversed = [&](int c, std::size_t k) {
    return std::find(reversed[c].begin(), reversed[c].end(), k) != reversed[c].end();
  };
  for (int c = 1; c < 3; ++c)
    for (std::size_t k : cal.cameras[c].views) {
      const bool turned = std::find(cal.cameras[c].half_turned.begin(), cal.cameras[c].half_turned.end(), k) !=
                          cal.cameras[c].half_turned.end();
      // Views 0–2: the left camera (no ToF view to follow) keeps its order and the right one follows it.
      const bool want = k < 3 ? (c == 1 ? false : isReversed(2, k) != isReversed(1, k))
                              : isReversed(c, k) != isReversed(0, k);
      EXPECT_EQ(turned, want) << names[c] << " view " << k;
    }
  EXPECT_LT(translationError(cal.pairs[0].pose, test::tofToColour()), 0.002);
  EXPECT_LT(rotationErrorDeg(cal.pairs[0].pose, test::tofToColour()), 0.2);
  EXPECT_LT(translationError(cal.pairs[1].pose, to_right), 0.002);
  EXPECT_LT(rotationErrorDeg(cal.pairs[1].pose, to_right), 0.2);
  // The joint refinement shares one board pose per view: every camera's corners must fit it.
  for (double r : cal.camera_joint_rms) EXPECT_LT(r, 0.25);
}

TEST(Calibration, EpipolarErrorOfAVerticalShiftIsTwiceTheShift) {
  // Pinhole cameras side by side (t along x, R = I): epipolar lines are image rows. Moving every corner of
  // the second image 0.5 px down puts it 0.5 px off its line, and its partner 0.5 px off the line in the
  // first image: 1.0 px per corner in OpenCV stereo_calib's (two-way) measure.
  CameraModel m;
  m.width = 640;
  m.height = 480;
  m.fx = m.fy = 500;
  m.cx = 320;
  m.cy = 240;
  const Pose a_to_b = Pose::fromRvecTvec({0, 0, 0}, {-0.1, 0, 0});
  const calib::Board b = test::board();
  std::vector<Corners> pa, pb;
  for (const Pose& p : test::boardPoses(3, b)) {
    Pose far = p;
    far.t[2] += 0.5;
    pa.push_back(*test::project(m, far, b));
    pb.push_back(*test::project(m, a_to_b.compose(far), b));
  }
  EXPECT_NEAR(calib::epipolarError(m, m, a_to_b, pa, pb), 0.0, 1e-3);
  for (auto& c : pb)
    for (auto& p : c) p.y += 0.5f;
  EXPECT_NEAR(calib::epipolarError(m, m, a_to_b, pa, pb), 1.0, 1e-3);
}

TEST(Calibration, UpsampledCornerDetectionOnARenderedToFImage) {
  const calib::Board b = test::board();
  const CameraModel m = test::tofModel();
  const Pose poses[] = {test::boardPose(0.2, -0.25, 0.05, 0.01, 0.0, 0.95, b),
                        test::boardPose(-0.3, 0.1, -0.1, -0.03, 0.02, 1.05, b),
                        // a half turn: the detector must still number the corners from the dark square
                        test::boardPose(0.1, 0.2, M_PI + 0.08, 0.0, -0.01, 1.0, b)};
  for (const Pose& p : poses) {
    const cv::Mat img = test::renderBoard(m, p, b);
    const auto truth = test::project(m, p, b);
    ASSERT_TRUE(truth.has_value());
    const auto found = calib::detectCorners(img, b);
    ASSERT_TRUE(found.has_value()) << "board not detected in the rendered 176x144 image";
    ASSERT_EQ(found->size(), truth->size());
    double sum = 0, worst = 0;
    for (std::size_t i = 0; i < found->size(); ++i) {
      const double e = cv::norm((*found)[i] - (*truth)[i]);
      sum += e;
      worst = std::max(worst, e);
    }
    EXPECT_LT(sum / found->size(), 0.1) << "mean corner error, px";
    EXPECT_LT(worst, 0.3) << "worst corner error, px";
  }
  // Without upsampling the same image must still give corners in original pixels (no scaling mistake).
  calib::DetectionOptions no_up;
  no_up.upsample_below = 0;
  const cv::Mat img = test::renderBoard(m, poses[0], b);
  const auto direct = calib::detectCorners(img, b, no_up);
  const auto up = calib::detectCorners(img, b);
  if (direct) {
    EXPECT_LT(cv::norm((*direct)[0] - (*up)[0]), 0.5);
  }
}

TEST(Calibration, EndToEndFromRenderedToFImages) {
  // Rendered 176×144 amplitude-like images of 15 board poses: detection (upsampled) + Zhang recover the model.
  const calib::Board b = test::board();
  const CameraModel m = test::tofModel();
  CameraViews v;
  v.name = "tof";
  const auto poses = test::boardPoses(15, b);
  for (std::size_t k = 0; k < poses.size(); ++k) {
    v.labels.push_back("render" + std::to_string(k));
    v.sizes.emplace_back(m.width, m.height);
    v.corners.push_back(calib::detectCorners(test::renderBoard(m, poses[k], b), b));
  }
  const calib::CameraCalibration cal = calib::calibrateIntrinsics(v, b);
  EXPECT_GE(cal.views.size(), 13u);
  expectIntrinsicsNear(cal.model, m);
  EXPECT_LT(cal.rms, 0.15);
}

TEST(Calibration, ToFDistanceOffsetIsRecovered) {
  const calib::Board b = test::board();
  const CameraModel m = test::tofModel();
  const auto poses = test::boardPoses(4, b);
  const double offset = 0.015;
  std::vector<cv::Mat> dist;
  std::vector<const Pose*> ptr;
  cv::RNG rng(5);
  for (const Pose& p : poses) {
    // Radial distance to the board plane along each pixel's ray, everywhere (background included: the fit
    // must keep to the board itself), plus the offset and 5 mm noise.
    cv::Mat d(m.height, m.width, CV_32F);
    const cv::Vec3d n(p.R[2], p.R[5], p.R[8]), t(p.t.data());
    for (int r = 0; r < m.height; ++r)
      for (int c = 0; c < m.width; ++c) {
        double x, y;
        ASSERT_TRUE(m.pixelToNormalized(c, r, x, y));
        const cv::Vec3d ray = cv::normalize(cv::Vec3d(x, y, 1));
        d.at<float>(r, c) = static_cast<float>(n.dot(t) / n.dot(ray) + offset + rng.gaussian(0.005));
      }
    d.at<float>(0, 0) = 0.0f;  // invalid pixels are skipped
    dist.push_back(d);
    ptr.push_back(&p);
  }
  dist.push_back(cv::Mat());  // a view without a distance image
  ptr.push_back(nullptr);
  const calib::DistanceOffsetFit fit = calib::fitTofDistanceOffset(m, b, dist, ptr);
  EXPECT_NEAR(fit.offset, offset, 5e-4);
  EXPECT_NEAR(fit.residual_rms, 0.005, 1e-3);
  EXPECT_GT(fit.pixels, 1000u);
}

TEST(Calibration, RigFileRoundTrip) {
  const SyntheticRig rig(16);
  const calib::RigCalibration cal = calib::calibrateRig({rig.tof, rig.colour}, 0, test::board());
  const std::string path = (std::filesystem::temp_directory_path() / "tricam_calib_roundtrip.yaml").string();
  cal.rig.save(path);
  const Rig back = Rig::load(path);
  std::remove(path.c_str());
  EXPECT_EQ(back.tof_name, "tof");
  EXPECT_NEAR(back.tof.fx, cal.rig.tof.fx, 1e-9);
  ASSERT_EQ(back.cameras.size(), 1u);
  EXPECT_LT(translationError(back.cameras[0].pose, test::tofToColour()), 0.002);
}

}  // namespace
}  // namespace tricam
