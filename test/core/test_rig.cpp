// Rig YAML: save/load round trip, board extrinsics (paper eq. 2), validation messages.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <tricam/core/rig.h>

namespace {

using tricam::ConfigError;
using tricam::Pose;
using tricam::Rig;

std::string tempPath(const std::string& name) { return testing::TempDir() + "tricam_test_" + name; }

std::string writeFile(const std::string& name, const std::string& text) {
  const std::string path = tempPath(name);
  std::ofstream(path) << text;
  return path;
}

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s(buf);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".";  // keep it a real in YAML
  return s;
}

template <std::size_t N>
std::string list(const std::array<double, N>& a) {
  std::string s = "[ ";
  for (std::size_t i = 0; i < N; ++i) s += (i ? ", " : "") + num(a[i]);
  return s + " ]";
}

// A valid rig file; the hooks replace parts of it to make it invalid.
struct RigText {
  std::string tof_fx = "    fx: 250.\n";
  std::string tof_width = "    width: 176\n";
  std::string cam0_fx = "      fx: 1100.\n";
  std::string cam0_R = "      R: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n";
  std::string cam0_t = "      t: [ 0.06, 0., 0. ]\n";
  std::string cam1_name = "right";
  bool no_cameras = false;

  std::string str() const {
    std::string s = "%YAML:1.0\n---\ntof:\n    name: sr4000\n" + tof_width +
                    "    height: 144\n" + tof_fx +
                    "    fy: 250.\n    cx: 87.5\n    cy: 71.5\n    distortion: [ -0.85, 0.6, 0., 0., 0. ]\n";
    if (no_cameras) return s + "cameras: []\n";
    s += "cameras:\n";
    s += "    - name: left\n      width: 1024\n      height: 768\n" + cam0_fx +
         "      fy: 1100.\n      cx: 511.5\n      cy: 383.5\n" + cam0_R + cam0_t;
    s += "    - name: " + cam1_name +
         "\n      width: 1024\n      height: 768\n      fx: 1100.\n      fy: 1100.\n      cx: 511.5\n"
         "      cy: 383.5\n      rvec: [ 0., 0.01, 0. ]\n      t: [ -0.06, 0., 0. ]\n";
    return s;
  }
};

// Loads `text` from a file and expects a ConfigError whose message names the file and each of `needles`.
void expectLoadError(const std::string& name, const std::string& text, const std::vector<std::string>& needles) {
  const std::string path = writeFile(name, text);
  try {
    Rig::load(path);
    ADD_FAILURE() << name << ": expected a ConfigError";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << "message does not name the file: " << msg;
    for (const auto& n : needles) EXPECT_NE(msg.find(n), std::string::npos) << "missing '" << n << "' in: " << msg;
  }
  std::remove(path.c_str());
}

TEST(RigYaml, ValidTemplateLoads) {
  const std::string path = writeFile("valid.yaml", RigText().str());
  const Rig rig = Rig::load(path);
  EXPECT_EQ(rig.tof_name, "sr4000");
  EXPECT_EQ(rig.tof.width, 176);
  EXPECT_EQ(rig.tof.dist[0], -0.85);
  ASSERT_EQ(rig.cameras.size(), 2u);
  EXPECT_EQ(rig.cameras[0].name, "left");
  EXPECT_EQ(rig.cameras[0].pose.t[0], 0.06);
  EXPECT_EQ(rig.cameras[1].name, "right");
  const Pose expected = Pose::fromRvecTvec({0, 0.01, 0}, {-0.06, 0, 0});
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(rig.cameras[1].pose.R[i], expected.R[i], 1e-15);
  EXPECT_EQ(rig.findCamera("right"), 1);
  EXPECT_EQ(rig.findCamera("nope"), -1);
  std::remove(path.c_str());
}

TEST(RigYaml, SaveLoadRoundTrip) {
  Rig rig;
  rig.tof_name = "tof-front";
  rig.tof.width = 176;
  rig.tof.height = 144;
  rig.tof.fx = 250.123456789012;
  rig.tof.fy = 249.87654321;
  rig.tof.cx = 87.54321;
  rig.tof.cy = 71.3141592653589;
  rig.tof.dist = {-0.85, 0.6, 1.5e-3, -2.25e-4, 0.0123456789};
  for (int c = 0; c < 3; ++c) {
    tricam::ColorCamera cam;
    cam.name = "cam" + std::to_string(c);
    cam.model.width = 1024 + 16 * c;
    cam.model.height = 768 - 8 * c;
    cam.model.fx = 1100.0 + c / 3.0;
    cam.model.fy = 1101.0 - c / 7.0;
    cam.model.cx = 511.5 + c * 0.1;
    cam.model.cy = 383.5 - c * 0.01;
    cam.model.dist = {-0.2 + 0.01 * c, 0.07, 1e-4, -3e-4, -0.01 / (c + 1)};
    cam.pose = Pose::fromRvecTvec({0.01 * c, -0.02, 0.003 + c}, {0.06 * (c - 1), 0.001 * c, -0.002});
    rig.cameras.push_back(cam);
  }
  // Every format FileStorage writes (chosen by the extension) reads back through Rig::load.
  for (const char* name : {"roundtrip.yaml", "roundtrip.json", "roundtrip.xml", "roundtrip.yaml.gz"}) {
    SCOPED_TRACE(name);
    const std::string path = tempPath(name);
    rig.save(path);
    const Rig back = Rig::load(path);
    EXPECT_EQ(back.tof_name, rig.tof_name);
    auto expectModel = [](const tricam::CameraModel& a, const tricam::CameraModel& b) {
      EXPECT_EQ(a.width, b.width);
      EXPECT_EQ(a.height, b.height);
      EXPECT_NEAR(a.fx, b.fx, 1e-12);
      EXPECT_NEAR(a.fy, b.fy, 1e-12);
      EXPECT_NEAR(a.cx, b.cx, 1e-12);
      EXPECT_NEAR(a.cy, b.cy, 1e-12);
      for (int i = 0; i < 5; ++i) EXPECT_NEAR(a.dist[i], b.dist[i], 1e-12) << "dist[" << i << "]";
    };
    expectModel(back.tof, rig.tof);
    ASSERT_EQ(back.cameras.size(), rig.cameras.size());
    for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
      EXPECT_EQ(back.cameras[c].name, rig.cameras[c].name);
      expectModel(back.cameras[c].model, rig.cameras[c].model);
      for (int i = 0; i < 9; ++i) EXPECT_NEAR(back.cameras[c].pose.R[i], rig.cameras[c].pose.R[i], 1e-12);
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(back.cameras[c].pose.t[i], rig.cameras[c].pose.t[i], 1e-12);
    }
    std::remove(path.c_str());
  }
}

TEST(RigYaml, BoardExtrinsicsDerivePoseWithPaperEq2) {
  const Pose tof_board = Pose::fromRvecTvec({0.1, -0.3, 0.05}, {-0.1, 0.05, 1.3});
  const Pose left_board = Pose::fromRvecTvec({0.12, -0.28, 0.04}, {-0.04, 0.051, 1.31});
  const Pose right_board = Pose::fromRvecTvec({0.09, -0.33, 0.06}, {-0.16, 0.049, 1.29});
  std::ostringstream y;
  y << "%YAML:1.0\n---\ntof:\n    width: 176\n    height: 144\n    fx: 250.\n    fy: 250.\n    cx: 87.5\n"
    << "    cy: 71.5\n    board_R: " << list(tof_board.R) << "\n    board_t: " << list(tof_board.t) << "\n"
    << "cameras:\n"
    << "    - name: left\n      width: 1024\n      height: 768\n      fx: 1100.\n      fy: 1100.\n"
    << "      cx: 511.5\n      cy: 383.5\n      board_R: " << list(left_board.R) << "\n      board_t: "
    << list(left_board.t) << "\n"
    << "    - name: right\n      width: 1024\n      height: 768\n      fx: 1100.\n      fy: 1100.\n"
    << "      cx: 511.5\n      cy: 383.5\n      board_rvec: " << list(right_board.rvec())
    << "\n      board_t: " << list(right_board.t) << "\n";
  const std::string path = writeFile("board.yaml", y.str());
  const Rig rig = Rig::load(path);
  ASSERT_EQ(rig.cameras.size(), 2u);
  const Pose* boards[2] = {&left_board, &right_board};
  for (int c = 0; c < 2; ++c) {
    const Pose& b2 = *boards[c];
    // R = R2 R1ᵀ, t = t2 − R2 R1ᵀ t1, written out.
    std::array<double, 9> R{};
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j) R[r * 3 + k] += b2.R[r * 3 + j] * tof_board.R[k * 3 + j];
    std::array<double, 3> t{};
    for (int r = 0; r < 3; ++r) {
      t[r] = b2.t[r];
      for (int k = 0; k < 3; ++k) t[r] -= R[r * 3 + k] * tof_board.t[k];
    }
    const Pose& got = rig.cameras[c].pose;
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(got.R[i], R[i], 1e-12) << rig.cameras[c].name;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(got.t[i], t[i], 1e-12) << rig.cameras[c].name;
  }
  std::remove(path.c_str());
}

TEST(RigYaml, MissingFx) {
  RigText t;
  t.tof_fx = "";
  expectLoadError("missing_fx.yaml", t.str(), {"tof.fx", "missing"});
}

TEST(RigYaml, NegativeFx) {
  RigText t;
  t.cam0_fx = "      fx: -1100.\n";
  expectLoadError("negative_fx.yaml", t.str(), {"cameras[0].fx", "positive"});
}

TEST(RigYaml, NonOrthonormalR) {
  RigText t;
  t.cam0_R = "      R: [ 1., 0., 0., 0., 1., 0., 0., 0.1, 1. ]\n";
  expectLoadError("non_orthonormal.yaml", t.str(), {"cameras[0].R", "orthonormal"});
}

TEST(RigYaml, ReflectionR) {
  RigText t;
  t.cam0_R = "      R: [ 1., 0., 0., 0., 1., 0., 0., 0., -1. ]\n";
  expectLoadError("reflection.yaml", t.str(), {"cameras[0].R", "det"});
}

TEST(RigYaml, NonFiniteValue) {
  RigText t;
  t.cam0_fx = "      fx: .nan\n";
  expectLoadError("nan_fx.yaml", t.str(), {"cameras[0].fx", "finite"});
  RigText u;
  u.cam0_t = "      t: [ 0.06, .inf, 0. ]\n";
  expectLoadError("inf_t.yaml", u.str(), {"cameras[0].t[1]", "finite"});
}

TEST(RigYaml, ZeroWidth) {
  RigText t;
  t.tof_width = "    width: 0\n";
  expectLoadError("zero_width.yaml", t.str(), {"tof.width", "positive"});
}

TEST(RigYaml, MalformedYamlNamesTheFile) {
  expectLoadError("garbage.yaml", "this is {{ not ]] yaml: : at all\n\t- [\n", {});
  expectLoadError("garbage2.yaml", "%YAML:1.0\n---\ntof: {width: 176, height: [1, 2\ncameras: ][\n", {});
}

// YAML written without OpenCV's "%YAML:1.0" first line (by hand, or by another tool) loads like the same file
// with it; "---" alone and a YAML 1.2 directive do too.
TEST(RigYaml, PlainYamlWithoutOpenCvDirectiveLoads) {
  const std::string text = RigText().str();
  const std::string body = text.substr(text.find("---\n") + 4);
  const Rig reference = Rig::load(writeFile("with_directive.yaml", text));
  for (const std::string& variant : {body, "---\n" + body, "%YAML 1.2\n---\n" + body, "\xEF\xBB\xBF" + body}) {
    const std::string path = writeFile("plain.yaml", variant);
    const Rig rig = Rig::load(path);
    EXPECT_EQ(rig.tof_name, reference.tof_name);
    EXPECT_EQ(rig.tof.fx, reference.tof.fx);
    ASSERT_EQ(rig.cameras.size(), reference.cameras.size());
    for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
      EXPECT_EQ(rig.cameras[c].name, reference.cameras[c].name);
      for (int i = 0; i < 9; ++i) EXPECT_EQ(rig.cameras[c].pose.R[i], reference.cameras[c].pose.R[i]);
      for (int i = 0; i < 3; ++i) EXPECT_EQ(rig.cameras[c].pose.t[i], reference.cameras[c].pose.t[i]);
    }
    std::remove(path.c_str());
  }
}

// A syntax error names the file and the line in the file as written (also when the directive is supplied),
// not OpenCV's source position.
TEST(RigYaml, SyntaxErrorNamesTheLine) {
  expectLoadError("syntax_directive.yaml", "%YAML:1.0\n---\ntof:\n    width: 176\n    height: [ 1, 2\n",
                  {"line 5", "missing ,"});
  expectLoadError("syntax_plain.yaml", "tof:\n    width: 176\n    height: [ 1, 2\n", {"line 3", "missing ,"});
  expectLoadError("syntax_tab.yaml", "tof:\n\twidth: 176\n", {"line 2", "tabs"});
  const std::string path = writeFile("syntax_internals.yaml", "tof:\n    height: [ 1, 2\n");
  try {
    Rig::load(path);
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).find("persistence"), std::string::npos) << "OpenCV internals in: " << e.what();
  }
  std::remove(path.c_str());
}

TEST(RigYaml, EmptyFile) { expectLoadError("empty.yaml", " \n\n", {"empty"}); }

TEST(RigYaml, NonexistentFile) {
  const std::string path = tempPath("does_not_exist.yaml");
  std::remove(path.c_str());
  try {
    Rig::load(path);
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(RigYaml, EmptyCameraList) {
  RigText t;
  t.no_cameras = true;
  expectLoadError("no_cameras.yaml", t.str(), {"cameras"});
}

TEST(RigYaml, DuplicateCameraNames) {
  RigText t;
  t.cam1_name = "left";
  expectLoadError("duplicate.yaml", t.str(), {"cameras[1].name", "duplicate", "left"});
}

TEST(RigValidate, MessagesNameSourceAndField) {
  Rig rig = Rig::load(writeFile("valid2.yaml", RigText().str()));
  rig.cameras[1].model.fy = -1;
  try {
    rig.validate("myrig");
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("myrig: cameras[1].fy"), std::string::npos) << e.what();
  }
  // save() validates too and writes nothing usable.
  EXPECT_THROW(rig.save(tempPath("invalid_save.yaml")), ConfigError);
}

}  // namespace
