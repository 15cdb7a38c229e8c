// The virtual rig: scene files (and their errors), motion, determinism, ground-truth visibility against an
// independent depth-buffer render, CCD projection against the camera model, and the paper_fig7 acceptance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string>

#include <tricam/core/mapping.h>
#include <tricam/eval/scene_eval.h>
#include <tricam/sim/virtual_rig.h>

namespace {

using namespace tricam;
using namespace tricam::sim;

const std::string kData = TRICAM_DATA_DIR;
const std::string kTmp = TRICAM_TEST_TMP;

std::string writeScene(const std::string& name, const std::string& body) {
  const std::string path = kTmp + "/" + name + ".yaml";
  std::ofstream(path) << "%YAML:1.0\n---\nrig: " << kData << "/rigs/tricam.yaml\n" << body;
  return path;
}

std::string loadError(const std::string& path) {
  try {
    Scene::load(path);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

TEST(SceneFile, ShippedScenesLoad) {
  const Scene fig7 = Scene::load(kData + "/scenes/paper_fig7.yaml");
  EXPECT_EQ(fig7.rig.cameras.size(), 2u);
  EXPECT_GE(fig7.frames, 1);
  const Scene table = Scene::load(kData + "/scenes/table_top.yaml");
  EXPECT_EQ(table.objects.size(), 20u);
  bool has_mesh = false;
  for (const auto& o : table.objects) has_mesh |= o.shape.type == ShapeType::kMesh;
  EXPECT_TRUE(has_mesh);
  const Scene board = Scene::load(kData + "/scenes/checkerboard.yaml");
  EXPECT_GE(board.frames, 15);
  ASSERT_EQ(board.objects.back().motion.type, Motion::Type::kKeyframes);
  EXPECT_GE(board.objects.back().motion.key_frames.size(), 15u);
}

TEST(SceneFile, UnknownKeyNamesFileObjectAndField) {
  const std::string path = writeScene("unknown_key",
                                      "objects:\n   -\n      name: crate\n      type: box\n      size: [ 1, 1, 1 ]\n"
                                      "      colour: [ 1, 0, 0 ]\n");
  const std::string e = loadError(path);
  EXPECT_NE(e.find(path), std::string::npos) << e;
  EXPECT_NE(e.find("crate"), std::string::npos) << e;
  EXPECT_NE(e.find("colour"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(SceneFile, MissingTextureNamesTheImage) {
  const std::string path = writeScene("missing_texture",
                                      "objects:\n   -\n      name: poster\n      type: plane\n      size: [ 1, 1 ]\n"
                                      "      material:\n         texture: no_such_image.jpg\n");
  const std::string e = loadError(path);
  EXPECT_NE(e.find("poster"), std::string::npos) << e;
  EXPECT_NE(e.find("material.texture"), std::string::npos) << e;
  EXPECT_NE(e.find("no_such_image.jpg"), std::string::npos) << e;
}

TEST(SceneFile, NonFiniteNumberNamesTheField) {
  const std::string path = writeScene("nan", "objects:\n   -\n      name: ball\n      type: sphere\n      radius: .nan\n");
  const std::string e = loadError(path);
  EXPECT_NE(e.find("ball"), std::string::npos) << e;
  EXPECT_NE(e.find("radius"), std::string::npos) << e;
  EXPECT_NE(e.find("finite"), std::string::npos) << e;
}

TEST(SceneFile, DegenerateMeshNamesTheMeshFile) {
  const std::string ply = kTmp + "/flat.ply";
  std::ofstream(ply) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                        "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 1 1\n2 2 2\n3 0 1 2\n";
  const std::string path = writeScene("degenerate", "objects:\n   -\n      name: shard\n      type: mesh\n      mesh: " + ply + "\n");
  std::string e = loadError(path);
  if (e.empty()) {
    // The file parses; the geometry check happens when the rig builds it.
    try {
      VirtualRig rig(Scene::load(path));
    } catch (const std::exception& ex) {
      e = ex.what();
    }
  }
  EXPECT_NE(e.find("shard"), std::string::npos) << e;
  EXPECT_NE(e.find("flat.ply"), std::string::npos) << e;
}

TEST(SceneFile, BadTypeAndMissingRigAreReported) {
  EXPECT_NE(loadError(writeScene("bad_type", "objects:\n   -\n      name: blob\n      type: torus\n")).find("expected one of plane"),
            std::string::npos);
  const std::string path = kTmp + "/no_rig.yaml";
  std::ofstream(path) << "%YAML:1.0\n---\nrig: /nonexistent/rig.yaml\nobjects:\n   -\n      type: sphere\n      radius: 1\n";
  const std::string e = loadError(path);
  EXPECT_NE(e.find("rig"), std::string::npos) << e;
  EXPECT_NE(e.find("/nonexistent/rig.yaml"), std::string::npos) << e;
}

TEST(SceneFile, PlainYamlLoadsAndSyntaxErrorsNameTheLine) {
  const std::string plain = kTmp + "/plain_scene.yaml";
  std::ofstream(plain) << "rig: " << kData << "/rigs/tricam.yaml\nobjects:\n   -\n      name: ball\n"
                       << "      type: sphere\n      radius: 0.2\n";
  const Scene s = Scene::load(plain);
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_EQ(s.objects[0].name, "ball");
  const std::string broken = kTmp + "/broken_scene.yaml";
  std::ofstream(broken) << "rig: " << kData << "/rigs/tricam.yaml\nobjects:\n   -\n      name: [ ball\n";
  const std::string e = loadError(broken);
  EXPECT_NE(e.find(broken), std::string::npos) << e;
  EXPECT_NE(e.find("line 4"), std::string::npos) << e;
}

TEST(SceneMotion, TurntableAndKeyframes) {
  Motion m;
  m.type = Motion::Type::kTurntable;
  m.axis = Eigen::Vector3f::UnitY();
  m.center = Eigen::Vector3f(0, 0, 2);
  m.deg_per_frame = 90;
  Eigen::Isometry3f base = Eigen::Isometry3f::Identity();
  base.translation() = Eigen::Vector3f(0.5f, 0, 2);
  const Eigen::Vector3f p = m.at(1, base).translation();  // 90° about +y through (0, 0, 2): x → −z
  EXPECT_NEAR(p.x(), 0, 1e-5);
  EXPECT_NEAR(p.z(), 1.5, 1e-5);
  Motion k;
  k.type = Motion::Type::kKeyframes;
  k.key_frames = {0, 10};
  Eigen::Isometry3f a = Eigen::Isometry3f::Identity(), b = Eigen::Isometry3f::Identity();
  b.translation() = Eigen::Vector3f(1, 0, 0);
  k.key_poses = {a, b};
  EXPECT_NEAR(k.at(5, base).translation().x(), 0.5f, 1e-6);
  EXPECT_NEAR(k.at(20, base).translation().x(), 1.0f, 1e-6);
}

bool sameFrame(const FrameSet& a, const FrameSet& b) {
  auto eq = [](const auto& x, const auto& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0;
  };
  if (!eq(a.tof.x, b.tof.x) || !eq(a.tof.y, b.tof.y) || !eq(a.tof.z, b.tof.z) || !eq(a.tof.distance, b.tof.distance) ||
      !eq(a.tof.amplitude, b.tof.amplitude) || !eq(a.tof.confidence, b.tof.confidence))
    return false;
  for (std::size_t c = 0; c < a.images.size(); ++c)
    if (cv::norm(a.images[c], b.images[c], cv::NORM_INF) != 0) return false;
  return true;
}

TEST(VirtualRigDeterminism, SameSeedGivesByteIdenticalFramesWhateverTheThreads) {
  const Scene scene = Scene::load(kData + "/scenes/paper_fig7.yaml");
  VirtualRig one(scene, 1), two(scene, 2);
  FrameSet a, b, c;
  one.render(3, a);
  two.render(1, c);  // a different frame first: state must not leak between frames
  two.render(3, b);
  EXPECT_TRUE(sameFrame(a, b));
  Scene other = scene;
  other.seed = scene.seed + 1;
  VirtualRig three(other, 1);
  three.render(3, c);
  EXPECT_FALSE(sameFrame(a, c)) << "a different seed must give different noise";
}

/// Ground truth against an independent method: a depth buffer of the colour camera rendered pixel by
/// pixel, looked up where the true point projects.
TEST(VirtualRigTruth, VisibilityAgreesWithADepthBufferRender) {
  const Scene scene = Scene::load(kData + "/scenes/paper_fig7.yaml");
  VirtualRig rig(scene, 2);
  FrameSet fs;
  GroundTruth gt;
  rig.render(0, fs, &gt);
  for (int c = 0; c < 2; ++c) {
    const ColorCamera& cam = scene.rig.cameras[c];
    const Eigen::Isometry3f T = rig.cameraPose(c, 0);
    cv::Mat depth(cam.model.height, cam.model.width, CV_32F, cv::Scalar(INFINITY));
    ColorSensor ccd(cam.model, scene.ccd);
    for (int v = 0; v < depth.rows; ++v) {
      for (int u = 0; u < depth.cols; ++u) {
        Eigen::Vector3f d;
        if (!ccd.rayThrough(static_cast<float>(u), static_cast<float>(v), d)) continue;
        Ray ray;
        ray.origin = T.translation();
        ray.dir = T.linear() * d;
        Hit hit;
        if (rig.geometry().intersect(ray, hit)) depth.at<float>(v, u) = hit.t * d.z();  // z in the camera frame
      }
    }
    const Projector proj(cam.model, cam.pose);
    std::size_t scored = 0, agree = 0, occluded = 0;
    for (std::size_t i = 0; i < gt.status[c].size(); ++i) {
      const std::uint8_t s = gt.status[c][i];
      if ((s != kVisible && s != kOccluded) || gt.tof.mixed[i]) continue;
      float u, v, zc;
      proj.projectPoint(gt.tof.x[i], gt.tof.y[i], gt.tof.z[i], u, v, zc);
      const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
      // Occluded by the depth buffer when all four neighbouring samples are clearly nearer.
      bool all_nearer = true;
      for (int dv = 0; dv <= 1; ++dv)
        for (int du = 0; du <= 1; ++du) {
          const int uu = std::min(u0 + du, cam.model.width - 1), vv = std::min(v0 + dv, cam.model.height - 1);
          all_nearer &= depth.at<float>(vv, uu) < zc - 0.01f;
        }
      ++scored;
      occluded += s == kOccluded;
      agree += all_nearer == (s == kOccluded);
    }
    ASSERT_GT(occluded, 100u) << "camera " << c << ": the scene must have occlusions to test";
    EXPECT_GT(static_cast<double>(agree) / scored, 0.995) << "camera " << c << ": " << scored - agree << " of "
                                                          << scored << " disagree";
  }
}

TEST(VirtualRigCcd, ASphereAppearsWhereTheCameraModelProjectsIt) {
  const std::string path = writeScene("sphere", "ccd:\n   noise_sigma: 0\nlight:\n   ambient: 1\n   diffuse: 0\n"
                                                "objects:\n   -\n      name: ball\n      type: sphere\n      radius: 0.02\n"
                                                "      position: [ 0.12, -0.06, 1.5 ]\n      material:\n         color: [ 1, 1, 1 ]\n");
  const Scene scene = Scene::load(path);
  VirtualRig rig(scene, 2);
  FrameSet fs;
  rig.render(0, fs);
  for (int c = 0; c < 2; ++c) {
    const cv::Mat& img = fs.images[c];
    double su = 0, sv = 0, sw = 0;
    for (int v = 0; v < img.rows; ++v)
      for (int u = 0; u < img.cols; ++u) {
        const double w = img.at<cv::Vec3b>(v, u)[1];
        su += w * u;
        sv += w * v;
        sw += w;
      }
    ASSERT_GT(sw, 0);
    const Projector proj(scene.rig.cameras[c].model, scene.rig.cameras[c].pose);
    float u, v, zc;
    proj.projectPoint(0.12f, -0.06f, 1.5f, u, v, zc);
    EXPECT_NEAR(su / sw, u, 0.3) << "camera " << c;
    EXPECT_NEAR(sv / sw, v, 0.3) << "camera " << c;
  }
}

/// The CCD renderer's fast path (tile candidate lists, row passes, SIMD output) against the definition: each
/// pixel is the shading of the nearest surface its ray meets (SceneGeometry::intersect), gamma-encoded.
TEST(VirtualRigCcd, PixelsAreTheShadingOfTheNearestSurface) {
  Scene scene = Scene::load(kData + "/scenes/table_top.yaml");
  scene.ccd.noise_sigma = 0;
  VirtualRig rig(scene, 2);
  FrameSet fs;
  rig.render(2, fs);
  for (int c = 0; c < 2; ++c) {
    const CameraModel& m = scene.rig.cameras[c].model;
    const ColorSensor ccd(m, scene.ccd);
    const Eigen::Isometry3f T = rig.cameraPose(c, 2);
    std::size_t checked = 0, off = 0, hits = 0;
    for (int v = 0; v < m.height; v += 7) {
      for (int u = (v * 13) % 11; u < m.width; u += 11) {
        Eigen::Vector3f d;
        if (!ccd.rayThrough(static_cast<float>(u), static_cast<float>(v), d)) continue;
        Ray ray;
        ray.origin = T.translation();
        ray.dir = T.linear() * d;
        Hit hit;
        Eigen::Vector3f lin = Eigen::Vector3f::Zero();
        if (rig.geometry().intersect(ray, hit)) {
          lin = ColorSensor::shade(hit, scene.objects[hit.object].material, scene.light, ray.dir) * scene.ccd.gain;
          ++hits;
        }
        const cv::Vec3b px = fs.images[c].at<cv::Vec3b>(v, u);
        for (int ch = 0; ch < 3; ++ch) {
          const double expected = 255.0 * std::pow(std::clamp(static_cast<double>(lin[ch]), 0.0, 1.0), 1.0 / scene.ccd.gamma);
          // The renderer encodes through a 4096-step table: near black one step spans several output levels.
          const double tol = 2.0 + 255.0 * (std::pow(std::clamp(lin[ch] + 1.0 / 4096, 0.0, 1.0), 1.0 / scene.ccd.gamma) -
                                            std::pow(std::clamp(static_cast<double>(lin[ch]), 0.0, 1.0), 1.0 / scene.ccd.gamma));
          off += std::abs(px[2 - ch] - expected) > tol;
        }
        ++checked;
      }
    }
    EXPECT_GT(hits, checked * 9 / 10) << "camera " << c;
    EXPECT_LE(off, checked * 3 / 1000) << "camera " << c << ": " << off << " of " << 3 * checked << " channels differ";
  }
}

TEST(VirtualRigAcceptance, PaperFig7DefaultDetectorAndGhostColour) {
  const Scene scene = Scene::load(kData + "/scenes/paper_fig7.yaml");
  VirtualRig rig(scene, 2);
  const auto frames = renderFrames(rig, 4);
  const SceneEvalResult def = evaluateScene(rig, frames, FusionOptions());
  ASSERT_EQ(def.occlusion.size(), 2u);
  for (int c = 0; c < 2; ++c) {
    EXPECT_GT(def.occlusion[c].tp + def.occlusion[c].fn, 500u) << "camera " << c << " must have occluded points";
    EXPECT_GE(def.occlusion[c].f1(), 0.95) << def.camera_names[c];
  }
  EXPECT_LE(def.ghostFraction(), 0.005);
  EXPECT_GE(def.coverageFraction(), 0.99);
  FusionOptions paper;
  paper.occlusion.method = OcclusionMethod::kPaper;
  paper.occlusion.alpha = 0.5f;
  const SceneEvalResult p05 = evaluateScene(rig, frames, paper);
  EXPECT_LT(p05.f1Min(), def.f1Min());
  FusionOptions none;
  none.occlusion.method = OcclusionMethod::kNone;
  const SceneEvalResult nres = evaluateScene(rig, frames, none);
  EXPECT_GT(nres.ghostFraction(), 5 * def.ghostFraction()) << "without detection, occluded points take ghost colours";
}

}  // namespace
