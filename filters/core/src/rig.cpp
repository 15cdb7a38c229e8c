#include <tricam/core/rig.h>

#include <cmath>
#include <sstream>

#include <opencv2/core.hpp>

#include <tricam/core/file_storage.h>

namespace tricam {

namespace {

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

[[noreturn]] void fail(const std::string& field, const std::string& what) { throw ConfigError(field + ": " + what); }

}  // namespace

void validateCameraModel(const CameraModel& m, const std::string& field) {
  if (m.width <= 0) fail(field + ".width", "expected a positive image width, got " + std::to_string(m.width));
  if (m.height <= 0) fail(field + ".height", "expected a positive image height, got " + std::to_string(m.height));
  // No ToF or colour camera of this kind comes near 16384 pixels a side; a larger size is a damaged file, and
  // taking it would have the grabber allocate gigabytes per frame.
  if (m.width > kMaxImageSide)
    fail(field + ".width", "expected at most " + std::to_string(kMaxImageSide) + " pixels, got " + std::to_string(m.width));
  if (m.height > kMaxImageSide)
    fail(field + ".height", "expected at most " + std::to_string(kMaxImageSide) + " pixels, got " +
                                std::to_string(m.height));
  const std::pair<const char*, double> vals[] = {{"fx", m.fx}, {"fy", m.fy}, {"cx", m.cx}, {"cy", m.cy}};
  for (const auto& [name, v] : vals)
    if (!std::isfinite(v)) fail(field + "." + name, "expected a finite number, got " + fmt(v));
  if (!(m.fx > 0)) fail(field + ".fx", "expected a positive focal length, got " + fmt(m.fx));
  if (!(m.fy > 0)) fail(field + ".fy", "expected a positive focal length, got " + fmt(m.fy));
  for (int i = 0; i < 5; ++i)
    if (!std::isfinite(m.dist[i]))
      fail(field + ".distortion[" + std::to_string(i) + "]", "expected a finite number, got " + fmt(m.dist[i]));
}

void validatePose(const Pose& p, const std::string& field) {
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(p.R[i])) fail(field + ".R[" + std::to_string(i) + "]", "expected a finite number");
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(p.t[i])) fail(field + ".t[" + std::to_string(i) + "]", "expected a finite number");
  double err = 0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double d = 0;
      for (int k = 0; k < 3; ++k) d += p.R[k * 3 + r] * p.R[k * 3 + c];
      err = std::max(err, std::abs(d - (r == c ? 1.0 : 0.0)));
    }
  if (err > 1e-6) fail(field + ".R", "expected an orthonormal rotation matrix (max |RᵀR − I| = " + fmt(err) + ")");
  const double det = p.R[0] * (p.R[4] * p.R[8] - p.R[5] * p.R[7]) - p.R[1] * (p.R[3] * p.R[8] - p.R[5] * p.R[6]) +
                     p.R[2] * (p.R[3] * p.R[7] - p.R[4] * p.R[6]);
  if (det < 0) fail(field + ".R", "expected a rotation (det +1), got a reflection (det " + fmt(det) + ")");
}

void Rig::validate(const std::string& source) const {
  validateCameraModel(tof, source + ": tof");
  if (cameras.empty()) fail(source + ": cameras", "expected at least one colour camera");
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const std::string f = source + ": cameras[" + std::to_string(i) + "]";
    if (cameras[i].name.empty()) fail(f + ".name", "expected a non-empty camera name");
    for (std::size_t j = 0; j < i; ++j)
      if (cameras[j].name == cameras[i].name) fail(f + ".name", "duplicate camera name '" + cameras[i].name + "'");
    validateCameraModel(cameras[i].model, f);
    validatePose(cameras[i].pose, f);
  }
}

int Rig::findCamera(const std::string& name) const {
  for (std::size_t i = 0; i < cameras.size(); ++i)
    if (cameras[i].name == name) return static_cast<int>(i);
  return -1;
}

namespace {

bool has(const cv::FileNode& n, const char* key) {
  const cv::FileNode v = detail::child(n, key);
  return !v.empty() && !v.isNone();
}

double readReal(const cv::FileNode& n, const char* key, const std::string& field, bool required = true,
                double def = 0.0) {
  const cv::FileNode v = detail::child(n, key);
  if (v.empty() || v.isNone()) {
    if (required) fail(field + "." + key, "missing (expected a number)");
    return def;
  }
  if (!v.isReal() && !v.isInt()) fail(field + "." + key, "expected a number");
  return static_cast<double>(v);
}

int readInt(const cv::FileNode& n, const char* key, const std::string& field) {
  const cv::FileNode v = detail::child(n, key);
  if (v.empty() || v.isNone()) fail(field + "." + key, "missing (expected an integer)");
  if (!v.isInt()) fail(field + "." + key, "expected an integer");
  return static_cast<int>(v);
}

template <std::size_t N>
std::array<double, N> readVec(const cv::FileNode& n, const char* key, const std::string& field) {
  const cv::FileNode v = detail::child(n, key);
  std::array<double, N> out{};
  if (v.isMap() && !detail::child(v, "data").empty()) return readVec<N>(v, "data", field + "." + key);  // !!opencv-matrix
  if (!v.isSeq() || v.size() != N)
    fail(field + "." + key, "expected a list of " + std::to_string(N) + " numbers");
  for (std::size_t i = 0; i < N; ++i) {
    const cv::FileNode e = v[static_cast<int>(i)];
    if (!e.isReal() && !e.isInt()) fail(field + "." + key + "[" + std::to_string(i) + "]", "expected a number");
    out[i] = static_cast<double>(e);
  }
  return out;
}

CameraModel readModel(const cv::FileNode& n, const std::string& field) {
  if (!n.isMap()) fail(field, "expected a mapping with width, height, fx, fy, cx, cy");
  CameraModel m;
  m.width = readInt(n, "width", field);
  m.height = readInt(n, "height", field);
  m.fx = readReal(n, "fx", field);
  m.fy = readReal(n, "fy", field);
  m.cx = readReal(n, "cx", field);
  m.cy = readReal(n, "cy", field);
  if (has(n, "distortion")) {
    const cv::FileNode d = detail::child(n, "distortion");
    if (d.isSeq() && d.size() >= 4 && d.size() <= 5) {
      for (std::size_t i = 0; i < d.size(); ++i) {
        const cv::FileNode e = d[static_cast<int>(i)];
        if (!e.isReal() && !e.isInt())
          fail(field + ".distortion[" + std::to_string(i) + "]", "expected a number");
        m.dist[i] = static_cast<double>(e);
      }
    } else {
      fail(field + ".distortion", "expected a list of 4 or 5 numbers (k1 k2 p1 p2 [k3])");
    }
  }
  validateCameraModel(m, field);
  return m;
}

// Reads R (or rvec) and t with the given key prefix ("" or "board_"); returns false if neither is present.
bool readPose(const cv::FileNode& n, const std::string& prefix, const std::string& field, Pose& p) {
  const std::string rk = prefix + "R", vk = prefix + "rvec", tk = prefix + "t";
  const bool hr = has(n, rk.c_str()), hv = has(n, vk.c_str()), ht = has(n, tk.c_str());
  if (!hr && !hv && !ht) return false;
  if (hr && hv) fail(field + "." + rk, "give either " + rk + " or " + vk + ", not both");
  if (!hr && !hv) fail(field + "." + rk, "missing (expected " + rk + " as 9 numbers or " + vk + " as 3)");
  if (!ht) fail(field + "." + tk, "missing (expected a list of 3 numbers, metres)");
  const auto t = readVec<3>(n, tk.c_str(), field);
  if (hr) {
    p.R = readVec<9>(n, rk.c_str(), field);
    p.t = t;
  } else {
    p = Pose::fromRvecTvec(readVec<3>(n, vk.c_str(), field), t);
  }
  validatePose(p, field + (prefix.empty() ? "" : " (" + prefix + "extrinsics)"));
  return true;
}

void writeModel(cv::FileStorage& fs, const std::string& name, const CameraModel& m) {
  fs << "name" << name << "width" << m.width << "height" << m.height << "fx" << m.fx << "fy" << m.fy << "cx" << m.cx
     << "cy" << m.cy;
  fs << "distortion" << "[:";
  for (double d : m.dist) fs << d;
  fs << "]";
}

}  // namespace

Rig Rig::load(const std::string& path) {
  cv::FileStorage fs;
  if (const std::string err = detail::openForReading(path, "rig", fs); !err.empty())
    throw ConfigError(path + ": " + err);
  Rig rig;
  try {
    const cv::FileNode tof = detail::child(fs.root(), "tof");
    if (tof.empty() || tof.isNone()) fail(path + ": tof", "missing (expected the ToF camera's intrinsics)");
    rig.tof = readModel(tof, path + ": tof");
    if (has(tof, "name")) rig.tof_name = static_cast<std::string>(detail::child(tof, "name"));
    Pose tof_board;
    const bool tof_has_board = readPose(tof, "board_", path + ": tof", tof_board);

    const cv::FileNode cams = detail::child(fs.root(), "cameras");
    if (!cams.isSeq() || cams.size() == 0) fail(path + ": cameras", "expected a list of one or more colour cameras");
    for (std::size_t i = 0; i < cams.size(); ++i) {
      const std::string f = path + ": cameras[" + std::to_string(i) + "]";
      const cv::FileNode c = cams[static_cast<int>(i)];
      ColorCamera cam;
      cam.model = readModel(c, f);
      if (!has(c, "name") || !detail::child(c, "name").isString()) fail(f + ".name", "missing (expected the camera's name)");
      cam.name = static_cast<std::string>(detail::child(c, "name"));
      Pose board;
      const bool direct = readPose(c, "", f, cam.pose);
      const bool via_board = readPose(c, "board_", f, board);
      if (direct && via_board) fail(f, "give the pose either as R/t or as board_R/board_t, not both");
      if (via_board) {
        if (!tof_has_board) fail(path + ": tof.board_t", "missing: cameras[" + std::to_string(i) +
                                                              "] gives board extrinsics, so the ToF must too");
        cam.pose = Pose::fromBoardExtrinsics(tof_board, board);
      } else if (!direct) {
        fail(f + ".R", "missing (expected R/rvec and t, or board_R/board_t)");
      }
      rig.cameras.push_back(cam);
    }
  } catch (const cv::Exception& e) {
    throw ConfigError(path + ": malformed rig file: " + detail::errorText(e));
  }
  rig.validate(path);
  return rig;
}

void Rig::save(const std::string& path) const {
  validate(path);
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::WRITE)) throw ConfigError(path + ": cannot write the rig file");
  } catch (const cv::Exception& e) {
    throw ConfigError(path + ": cannot write the rig file: " + detail::errorText(e));
  }
  fs << "tof" << "{";
  writeModel(fs, tof_name, tof);
  fs << "}";
  fs << "cameras" << "[";
  for (const auto& c : cameras) {
    fs << "{";
    writeModel(fs, c.name, c.model);
    fs << "R" << "[:";
    for (double r : c.pose.R) fs << r;
    fs << "]" << "t" << "[:";
    for (double t : c.pose.t) fs << t;
    fs << "]" << "}";
  }
  fs << "]";
  fs.release();
}

}  // namespace tricam
