// tricam — virtual rig: scene files (OpenCV FileStorage YAML or JSON), materials and motion.
#include <tricam/sim/scene.h>

#include <cmath>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include <tricam/core/file_storage.h>
#include "texture.h"

namespace tricam {
namespace sim {

// ---------------------------------------------------------------------------------------------------------
// Materials
// ---------------------------------------------------------------------------------------------------------
namespace {

Eigen::Vector3f sampleTexture(const cv::Mat& t, float u, float v) {
  tex::View view;
  view.data = t.ptr<std::uint8_t>(0);
  view.step = t.step[0];
  view.cols = t.cols;
  view.rows = t.rows;
  return tex::sample(view, u, v);
}

}  // namespace

void Material::sample(const Eigen::Vector2f& uv, int face, Eigen::Vector3f& rgb, float& nir_out) const {
  for (const Patch& p : patches) {
    if ((p.face < 0 || p.face == face) && uv.x() >= p.uv_min.x() && uv.x() <= p.uv_max.x() &&
        uv.y() >= p.uv_min.y() && uv.y() <= p.uv_max.y()) {
      if (p.texture.empty()) {
        rgb = p.color;
      } else {
        const Eigen::Vector2f span = p.uv_max - p.uv_min;
        rgb = sampleTexture(p.texture, (uv.x() - p.uv_min.x()) / span.x(), (uv.y() - p.uv_min.y()) / span.y());
      }
      nir_out = p.nir >= 0 ? p.nir : nir;
      return;
    }
  }
  if (checker_cols > 0 && checker_rows > 0) {
    const float b = checker_border;
    const float su = (uv.x() - b) / (1.f - 2 * b), sv = (uv.y() - b) / (1.f - 2 * b);
    if (su >= 0 && su < 1 && sv >= 0 && sv < 1) {
      const int i = static_cast<int>(su * checker_cols), j = static_cast<int>(sv * checker_rows);
      if (((i + j) & 1) == 0) {
        rgb = checker_dark;
        nir_out = checker_nir_dark;
        return;
      }
    }
    rgb = color;
    nir_out = nir;
    return;
  }
  if (!texture.empty()) {
    rgb = sampleTexture(texture, uv.x() * uv_scale.x(), uv.y() * uv_scale.y());
  } else {
    rgb = color;
  }
  nir_out = nir;
}

Eigen::Isometry3f Motion::at(int frame, const Eigen::Isometry3f& base) const {
  switch (type) {
    case Type::kNone:
      return base;
    case Type::kTurntable: {
      const float deg = start_deg + deg_per_frame * static_cast<float>(frame);
      Eigen::Isometry3f spin = Eigen::Isometry3f::Identity();
      spin.translate(center);
      spin.rotate(Eigen::AngleAxisf(deg * static_cast<float>(M_PI) / 180.f, axis));
      spin.translate(-center);
      return spin * base;
    }
    case Type::kKeyframes: {
      if (key_frames.empty()) return base;
      if (frame <= key_frames.front()) return key_poses.front();
      if (frame >= key_frames.back()) return key_poses.back();
      std::size_t k = 1;
      while (key_frames[k] < frame) ++k;
      const float s = static_cast<float>(frame - key_frames[k - 1]) / static_cast<float>(key_frames[k] - key_frames[k - 1]);
      const Eigen::Quaternionf qa(key_poses[k - 1].rotation()), qb(key_poses[k].rotation());
      Eigen::Isometry3f out = Eigen::Isometry3f::Identity();
      out.linear() = qa.slerp(s, qb).toRotationMatrix();
      out.translation() = (1 - s) * key_poses[k - 1].translation() + s * key_poses[k].translation();
      return out;
    }
  }
  return base;
}

// ---------------------------------------------------------------------------------------------------------
// Loading
// ---------------------------------------------------------------------------------------------------------
namespace {

std::string directoryOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

std::string resolve(const std::string& base_dir, const std::string& p) {
  if (p.empty() || p[0] == '/') return p;
  return base_dir + "/" + p;
}

/// A FileNode with the path that names it in messages, and strict checks.
class Reader {
 public:
  Reader(const std::string& file, cv::FileNode node, std::string where)
      : file_(file), node_(node), where_(std::move(where)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw SceneError(file_ + ": " + field(key) + ": " + what);
  }
  std::string field(const std::string& key) const {
    if (key.empty()) return where_;
    return where_.empty() ? key : where_ + "." + key;
  }
  bool has(const std::string& key) const {
    const cv::FileNode n = detail::child(node_, key);
    return !n.empty() && !n.isNone();
  }
  cv::FileNode raw(const std::string& key) const { return detail::child(node_, key); }

  /// Every key must be one of `allowed`.
  void allowOnly(std::initializer_list<const char*> allowed) const {
    if (!node_.isMap()) throw SceneError(file_ + ": " + where_ + ": expected a map");
    std::set<std::string> ok(allowed.begin(), allowed.end());
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const std::string k = (*it).name();
      if (!ok.count(k)) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        fail(k, "unknown key (expected one of " + list + ")");
      }
    }
  }

  double number(const std::string& key, double def) const {
    if (!has(key)) return def;
    return numberOf(detail::child(node_, key), key);
  }
  double numberRequired(const std::string& key) const {
    if (!has(key)) fail(key, "missing (a number is required)");
    return numberOf(detail::child(node_, key), key);
  }
  int integer(const std::string& key, int def, int min_value) const {
    if (!has(key)) return def;
    const cv::FileNode n = detail::child(node_, key);
    if (!n.isInt()) fail(key, "expected an integer");
    const int v = static_cast<int>(n);
    if (v < min_value) fail(key, "expected an integer >= " + std::to_string(min_value) + ", got " + std::to_string(v));
    return v;
  }
  std::string string(const std::string& key, const std::string& def) const {
    if (!has(key)) return def;
    const cv::FileNode n = detail::child(node_, key);
    if (!n.isString()) fail(key, "expected a string");
    return static_cast<std::string>(n);
  }
  std::vector<double> vector(const std::string& key, std::size_t min_n, std::size_t max_n) const {
    const cv::FileNode n = detail::child(node_, key);
    std::vector<double> out;
    if (n.isSeq()) {
      for (auto it = n.begin(); it != n.end(); ++it) out.push_back(numberOf(*it, key));
    } else if (n.isReal() || n.isInt()) {
      out.push_back(numberOf(n, key));
    } else {
      fail(key, "expected a list of numbers");
    }
    if (out.size() < min_n || out.size() > max_n) {
      fail(key, "expected " + (min_n == max_n ? std::to_string(min_n) : std::to_string(min_n) + " to " +
                                                                          std::to_string(max_n)) +
                    " numbers, got " + std::to_string(out.size()));
    }
    return out;
  }
  Eigen::Vector3f vec3(const std::string& key, const Eigen::Vector3f& def) const {
    if (!has(key)) return def;
    const auto v = vector(key, 3, 3);
    return Eigen::Vector3f(float(v[0]), float(v[1]), float(v[2]));
  }
  Eigen::Vector2f vec2(const std::string& key, const Eigen::Vector2f& def) const {
    if (!has(key)) return def;
    const auto v = vector(key, 2, 2);
    return Eigen::Vector2f(float(v[0]), float(v[1]));
  }
  Reader child(const std::string& key) const { return Reader(file_, detail::child(node_, key), field(key)); }
  std::vector<Reader> list(const std::string& key) const {
    const cv::FileNode n = detail::child(node_, key);
    if (!n.isSeq()) fail(key, "expected a list");
    std::vector<Reader> out;
    int i = 0;
    for (auto it = n.begin(); it != n.end(); ++it, ++i) out.emplace_back(file_, *it, field(key) + "[" + std::to_string(i) + "]");
    return out;
  }
  const std::string& where() const { return where_; }
  void rename(const std::string& where) { where_ = where; }

 private:
  double numberOf(const cv::FileNode& n, const std::string& key) const {
    if (!(n.isReal() || n.isInt())) fail(key, "expected a number");
    const double v = static_cast<double>(n);
    if (!std::isfinite(v)) fail(key, "not a finite number");
    return v;
  }
  std::string file_;
  cv::FileNode node_;
  std::string where_;
};

/// Rotation about x, then y, then z (world axes), degrees.
Eigen::Matrix3f rotationDeg(const Eigen::Vector3f& deg) {
  const float k = static_cast<float>(M_PI) / 180.f;
  return (Eigen::AngleAxisf(deg.z() * k, Eigen::Vector3f::UnitZ()) *
          Eigen::AngleAxisf(deg.y() * k, Eigen::Vector3f::UnitY()) *
          Eigen::AngleAxisf(deg.x() * k, Eigen::Vector3f::UnitX()))
      .toRotationMatrix();
}

Eigen::Isometry3f readPose(const Reader& r) {
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  pose.linear() = rotationDeg(r.vec3("rotation_deg", Eigen::Vector3f::Zero()));
  pose.translation() = r.vec3("position", Eigen::Vector3f::Zero());
  return pose;
}

cv::Mat readTexture(const Reader& r, const std::string& key, const std::string& dir, std::string& path_out) {
  path_out = resolve(dir, r.string(key, ""));
  cv::Mat img = cv::imread(path_out, cv::IMREAD_COLOR);
  if (img.empty()) r.fail(key, "cannot read the texture image '" + path_out + "'");
  return img;
}

Material readMaterial(const Reader& r, const std::string& dir) {
  r.allowOnly({"color", "texture", "uv_scale", "nir", "checker", "checker_border", "checker_dark",
               "checker_nir_dark", "patches"});
  Material m;
  m.color = r.vec3("color", m.color);
  for (int c = 0; c < 3; ++c)
    if (m.color[c] < 0 || m.color[c] > 1) r.fail("color", "expected values in [0, 1]");
  if (r.has("texture")) m.texture = readTexture(r, "texture", dir, m.texture_path);
  m.uv_scale = r.vec2("uv_scale", m.uv_scale);
  m.nir = static_cast<float>(r.number("nir", m.nir));
  if (m.nir < 0 || m.nir > 1) r.fail("nir", "expected a reflectivity in [0, 1]");
  if (r.has("checker")) {
    const auto v = r.vector("checker", 2, 2);
    if (v[0] < 1 || v[1] < 1) r.fail("checker", "expected [columns, rows] of squares, each >= 1");
    m.checker_cols = static_cast<int>(v[0]);
    m.checker_rows = static_cast<int>(v[1]);
  }
  m.checker_border = static_cast<float>(r.number("checker_border", 0));
  if (m.checker_border < 0 || m.checker_border >= 0.5f) r.fail("checker_border", "expected a value in [0, 0.5)");
  m.checker_dark = r.vec3("checker_dark", m.checker_dark);
  m.checker_nir_dark = static_cast<float>(r.number("checker_nir_dark", m.checker_nir_dark));
  if (r.has("patches")) {
    for (const Reader& pr : r.list("patches")) {
      pr.allowOnly({"uv_min", "uv_max", "face", "color", "texture", "nir"});
      Patch p;
      p.uv_min = pr.vec2("uv_min", p.uv_min);
      p.uv_max = pr.vec2("uv_max", p.uv_max);
      if (!(p.uv_max.x() > p.uv_min.x() && p.uv_max.y() > p.uv_min.y())) pr.fail("uv_max", "must exceed uv_min");
      p.face = pr.integer("face", -1, -1);
      p.color = pr.vec3("color", p.color);
      if (pr.has("texture")) p.texture = readTexture(pr, "texture", dir, p.texture_path);
      p.nir = static_cast<float>(pr.number("nir", -1));
      m.patches.push_back(std::move(p));
    }
  }
  return m;
}

Motion readMotion(const Reader& r) {
  r.allowOnly({"turntable", "keyframes"});
  Motion m;
  if (r.has("turntable") && r.has("keyframes")) r.fail("", "give either turntable or keyframes, not both");
  if (r.has("turntable")) {
    const Reader t = r.child("turntable");
    t.allowOnly({"axis", "center", "deg_per_frame", "start_deg"});
    m.type = Motion::Type::kTurntable;
    m.axis = t.vec3("axis", m.axis);
    if (m.axis.norm() < 1e-6f) t.fail("axis", "must be a non-zero vector");
    m.axis.normalize();
    m.center = t.vec3("center", m.center);
    m.deg_per_frame = static_cast<float>(t.number("deg_per_frame", 0));
    m.start_deg = static_cast<float>(t.number("start_deg", 0));
  } else if (r.has("keyframes")) {
    m.type = Motion::Type::kKeyframes;
    for (const Reader& k : r.list("keyframes")) {
      k.allowOnly({"frame", "position", "rotation_deg"});
      const int f = k.integer("frame", -1, 0);
      if (f < 0) k.fail("frame", "missing (an integer frame index is required)");
      if (!m.key_frames.empty() && f <= m.key_frames.back()) k.fail("frame", "keyframes must be in increasing frame order");
      m.key_frames.push_back(f);
      m.key_poses.push_back(readPose(k));
    }
    if (m.key_frames.empty()) r.fail("keyframes", "expected at least one keyframe");
  }
  return m;
}

SceneObject readObject(Reader r, const std::string& dir, int index) {
  SceneObject o;
  o.name = r.string("name", "object" + std::to_string(index));
  r.rename(r.where() + " ('" + o.name + "')");
  r.allowOnly({"name", "type", "size", "radius", "height", "mesh", "scale", "position", "rotation_deg", "material",
               "motion"});
  const std::string type = r.string("type", "");
  Shape& s = o.shape;
  if (type == "plane") {
    s.type = ShapeType::kPlane;
    const auto v = r.vector("size", 2, 2);
    s.size = Eigen::Vector3f(float(v[0]), float(v[1]), 0.f);
  } else if (type == "box") {
    s.type = ShapeType::kBox;
    const auto v = r.vector("size", 3, 3);
    s.size = Eigen::Vector3f(float(v[0]), float(v[1]), float(v[2]));
  } else if (type == "sphere") {
    s.type = ShapeType::kSphere;
    const float rad = static_cast<float>(r.numberRequired("radius"));
    s.size = Eigen::Vector3f(rad, rad, rad);
  } else if (type == "cylinder") {
    s.type = ShapeType::kCylinder;
    const float rad = static_cast<float>(r.numberRequired("radius"));
    s.size = Eigen::Vector3f(rad, rad, static_cast<float>(r.numberRequired("height")));
  } else if (type == "mesh") {
    s.type = ShapeType::kMesh;
    o.mesh_path = resolve(dir, r.string("mesh", ""));
    if (o.mesh_path.empty()) r.fail("mesh", "missing (a PLY or OBJ file is required)");
    TriangleMesh mesh;
    try {
      mesh = loadMesh(o.mesh_path);
    } catch (const std::exception& e) {
      r.fail("mesh", e.what());
    }
    const float scale = static_cast<float>(r.number("scale", 1.0));
    if (!(scale > 0)) r.fail("scale", "expected a positive number");
    for (auto& v : mesh.vertices) v *= scale;
    bool any_area = false;
    for (const auto& f : mesh.faces) {
      const Eigen::Vector3f& a = mesh.vertices[f[0]];
      any_area |= (mesh.vertices[f[1]] - a).cross(mesh.vertices[f[2]] - a).norm() > 1e-12f;
      if (any_area) break;
    }
    if (!any_area) r.fail("mesh", "'" + o.mesh_path + "': every face is degenerate (zero area)");
    s.mesh = std::make_shared<const TriangleMesh>(std::move(mesh));
  } else {
    r.fail("type", "expected one of plane, box, sphere, cylinder, mesh; got '" + type + "'");
  }
  for (int c = 0; c < 3; ++c) {
    if (s.type == ShapeType::kPlane && c == 2) break;
    if (s.type != ShapeType::kMesh && !(s.size[c] > 0))
      r.fail(s.type == ShapeType::kSphere || s.type == ShapeType::kCylinder ? "radius" : "size",
             "expected positive dimensions");
  }
  s.pose = readPose(r);
  if (r.has("material")) o.material = readMaterial(r.child("material"), dir);
  if (r.has("motion")) o.motion = readMotion(r.child("motion"));
  return o;
}

}  // namespace

static Scene readScene(const std::string& path) {
  cv::FileStorage fs;
  if (const std::string err = detail::openForReading(path, "scene", fs); !err.empty())
    throw SceneError(path + ": " + err);
  const std::string dir = directoryOf(path);
  Reader root(path, fs.root(), "");
  root.allowOnly({"name", "rig", "rig_motion", "frames", "fps", "seed", "light", "tof", "ccd", "objects"});

  Scene s;
  s.source = path;
  s.name = root.string("name", "scene");
  s.rig_path = resolve(dir, root.string("rig", ""));
  if (s.rig_path.empty()) root.fail("rig", "missing (a rig calibration file is required)");
  try {
    s.rig = Rig::load(s.rig_path);
  } catch (const std::exception& e) {
    root.fail("rig", e.what());
  }
  if (root.has("rig_motion")) s.rig_motion = readMotion(root.child("rig_motion"));
  s.frames = root.integer("frames", 1, 1);
  s.fps = root.number("fps", 30.0);
  if (!(s.fps > 0)) root.fail("fps", "expected a positive number");
  if (root.has("seed")) {
    const double seed = root.number("seed", 1);
    if (seed < 0 || seed != std::floor(seed)) root.fail("seed", "expected a non-negative integer");
    s.seed = static_cast<std::uint64_t>(seed);
  }
  if (root.has("light")) {
    const Reader l = root.child("light");
    l.allowOnly({"direction", "ambient", "diffuse"});
    s.light.direction = l.vec3("direction", s.light.direction);
    if (s.light.direction.norm() < 1e-6f) l.fail("direction", "must be a non-zero vector");
    s.light.ambient = static_cast<float>(l.number("ambient", s.light.ambient));
    s.light.diffuse = static_cast<float>(l.number("diffuse", s.light.diffuse));
  }
  s.light.direction.normalize();
  if (root.has("tof")) {
    const Reader t = root.child("tof");
    t.allowOnly({"supersample", "modulation_mhz", "integration_ms", "amplitude_scale", "vignetting_power",
                 "saturation", "amplitude_threshold", "noise", "sigma_ref_m", "amplitude_ref", "background",
                 "fpn_sigma_m", "outlier_fraction", "multipath_gain", "mixed_depth_m", "denoise"});
    TofParams& p = s.tof;
    p.supersample = t.integer("supersample", p.supersample, 1);
    p.modulation_mhz = t.number("modulation_mhz", p.modulation_mhz);
    if (!(p.modulation_mhz > 0)) t.fail("modulation_mhz", "expected a positive frequency");
    p.integration_ms = t.number("integration_ms", p.integration_ms);
    if (p.integration_ms < 0.3 || p.integration_ms > 25.8) t.fail("integration_ms", "expected 0.3 to 25.8 ms (SR4000)");
    p.amplitude_scale = t.number("amplitude_scale", p.amplitude_scale);
    p.vignetting_power = t.number("vignetting_power", p.vignetting_power);
    p.saturation = t.number("saturation", p.saturation);
    p.amplitude_threshold = t.number("amplitude_threshold", p.amplitude_threshold);
    p.noise = t.integer("noise", p.noise ? 1 : 0, 0) != 0;
    p.denoise = t.integer("denoise", p.denoise ? 1 : 0, 0) != 0;
    p.sigma_ref_m = t.number("sigma_ref_m", p.sigma_ref_m);
    p.amplitude_ref = t.number("amplitude_ref", p.amplitude_ref);
    p.background = t.number("background", p.background);
    p.fpn_sigma_m = t.number("fpn_sigma_m", p.fpn_sigma_m);
    p.outlier_fraction = t.number("outlier_fraction", p.outlier_fraction);
    if (p.outlier_fraction < 0 || p.outlier_fraction > 1) t.fail("outlier_fraction", "expected a fraction in [0, 1]");
    p.multipath_gain = t.number("multipath_gain", p.multipath_gain);
    p.mixed_depth_m = t.number("mixed_depth_m", p.mixed_depth_m);
    if (!(p.amplitude_scale > 0) || !(p.saturation > 0) || !(p.amplitude_ref > 0) || p.sigma_ref_m < 0 ||
        p.background < 0 || p.fpn_sigma_m < 0 || p.multipath_gain < 0 || !(p.mixed_depth_m > 0))
      t.fail("", "amplitude_scale, saturation, amplitude_ref and mixed_depth_m must be positive; sigma_ref_m, "
                 "background, fpn_sigma_m and multipath_gain non-negative");
  }
  if (root.has("ccd")) {
    const Reader c = root.child("ccd");
    c.allowOnly({"supersample", "noise_sigma", "gain", "gamma"});
    s.ccd.supersample = c.integer("supersample", s.ccd.supersample, 1);
    s.ccd.noise_sigma = c.number("noise_sigma", s.ccd.noise_sigma);
    s.ccd.gain = c.number("gain", s.ccd.gain);
    s.ccd.gamma = c.number("gamma", s.ccd.gamma);
    if (s.ccd.noise_sigma < 0 || !(s.ccd.gain > 0) || !(s.ccd.gamma > 0))
      c.fail("", "noise_sigma must be >= 0, gain and gamma > 0");
  }
  if (!root.has("objects")) root.fail("objects", "missing (a list of objects is required)");
  int i = 0;
  for (const Reader& o : root.list("objects")) s.objects.push_back(readObject(o, dir, i++));
  if (s.objects.empty()) root.fail("objects", "expected at least one object");
  std::set<std::string> names;
  for (const auto& o : s.objects)
    if (!names.insert(o.name).second) root.fail("objects", "duplicate object name '" + o.name + "'");
  return s;
}

Scene Scene::load(const std::string& path) {
  try {
    return readScene(path);
  } catch (const cv::Exception& e) {
    throw SceneError(path + ": malformed scene file: " + detail::errorText(e));
  }
}

}  // namespace sim
}  // namespace tricam
