// tricam Python bindings — tricam.Rig: load/save the YAML rig file, or build a rig from dicts and NumPy arrays
// (so that a calibration from another SDK goes in without YAML), and read it back.
#include <cmath>

#include "bind.h"

namespace tricam::python {

namespace {

/// The numbers of `v` (any nested sequence or array), flattened in C order.
std::vector<double> numbers(py::handle v, const std::string& field) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
  } catch (const py::error_already_set&) {
  }
  if (!a) throwValueError(field + ": expected numbers, got " + py::repr(v).cast<std::string>());
  return std::vector<double>(a.data(), a.data() + a.size());
}

double number(py::handle v, const std::string& field) {
  const std::vector<double> n = numbers(v, field);
  if (n.size() != 1) throwValueError(field + ": expected one number");
  return n[0];
}

std::vector<double> exactly(py::handle v, std::size_t count, const std::string& field) {
  const std::vector<double> n = numbers(v, field);
  if (n.size() != count)
    throwValueError(field + ": expected " + std::to_string(count) + " numbers, got " + std::to_string(n.size()));
  return n;
}

int integer(py::handle v, const std::string& field) {
  const double d = number(v, field);
  if (d != std::floor(d) || std::fabs(d) > 1e9) throwValueError(field + ": expected an integer");
  return static_cast<int>(d);
}

/// Camera intrinsics from a dict: width, height, and fx fy cx cy or K (3x3); distortion optional (4 or 5
/// values, k1 k2 p1 p2 [k3]). Keys it uses are removed from `rest`.
CameraModel modelFromDict(const py::dict& d, const std::string& field, std::vector<std::string>& used) {
  CameraModel m;
  auto get = [&](const char* key) -> py::object {
    if (!d.contains(key)) return py::none();
    used.push_back(key);
    return d[key];
  };
  py::object w = get("width"), h = get("height");
  if (w.is_none() || h.is_none()) throwValueError(field + ": width and height are required");
  m.width = integer(w, field + ".width");
  m.height = integer(h, field + ".height");
  py::object K = get("K");
  if (!K.is_none()) {
    const std::vector<double> k = exactly(K, 9, field + ".K");
    if (k[1] != 0 || k[3] != 0 || k[6] != 0 || k[7] != 0 || k[8] != 1)
      throwValueError(field + ".K: expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]");
    m.fx = k[0];
    m.cx = k[2];
    m.fy = k[4];
    m.cy = k[5];
    for (const char* key : {"fx", "fy", "cx", "cy"})
      if (d.contains(key)) throwValueError(field + ": give either K or fx, fy, cx, cy");
  } else {
    const char* keys[4] = {"fx", "fy", "cx", "cy"};
    double* dst[4] = {&m.fx, &m.fy, &m.cx, &m.cy};
    for (int i = 0; i < 4; ++i) {
      py::object v = get(keys[i]);
      if (v.is_none()) throwValueError(field + ": " + keys[i] + " is required (or K)");
      *dst[i] = number(v, field + "." + keys[i]);
    }
  }
  py::object dist = get("distortion");
  if (!dist.is_none()) {
    const std::vector<double> k = numbers(dist, field + ".distortion");
    if (k.size() != 4 && k.size() != 5)
      throwValueError(field + ".distortion: expected 5 values k1 k2 p1 p2 k3 (or 4), got " + std::to_string(k.size()));
    for (std::size_t i = 0; i < k.size(); ++i) m.dist[i] = k[i];
  }
  return m;
}

/// Pose from R (3x3 or 9 values) or rvec (3), and t (3), or T (4x4, [R t; 0 0 0 1]).
Pose poseFromDict(const py::dict& d, const std::string& field, std::vector<std::string>& used) {
  Pose p;
  const bool hasR = d.contains("R"), hasRvec = d.contains("rvec"), hasT = d.contains("T"), hast = d.contains("t");
  if (hasT) {
    if (hasR || hasRvec || hast) throwValueError(field + ": give either T (4x4) or R/rvec and t");
    used.push_back("T");
    const std::vector<double> T = exactly(d["T"], 16, field + ".T");
    if (T[12] != 0 || T[13] != 0 || T[14] != 0 || T[15] != 1) throwValueError(field + ".T: the last row must be 0 0 0 1");
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) p.R[r * 3 + c] = T[r * 4 + c];
      p.t[r] = T[r * 4 + 3];
    }
    return p;
  }
  if (!hasR && !hasRvec) throwValueError(field + ": the pose needs R (3x3) or rvec (3 values), and t");
  if (!hast) throwValueError(field + ": t (3 values, metres, ToF -> camera) is required");
  used.push_back("t");
  const std::vector<double> t = exactly(d["t"], 3, field + ".t");
  std::array<double, 3> tv{t[0], t[1], t[2]};
  if (hasRvec) {
    used.push_back("rvec");
    const std::vector<double> r = exactly(d["rvec"], 3, field + ".rvec");
    p = Pose::fromRvecTvec({r[0], r[1], r[2]}, tv);
  }
  if (hasR) {
    used.push_back("R");
    const std::vector<double> R = exactly(d["R"], 9, field + ".R");
    if (hasRvec) {  // both (as Rig.cameras gives them back): they must agree
      for (int i = 0; i < 9; ++i)
        if (std::fabs(R[i] - p.R[i]) > 1e-9) throwValueError(field + ": R and rvec describe different rotations");
    }
    for (int i = 0; i < 9; ++i) p.R[i] = R[i];
    p.t = tv;
  }
  return p;
}

void rejectUnknown(const py::dict& d, const std::vector<std::string>& used, const std::string& field) {
  for (auto item : d) {
    const std::string key = py::str(item.first);
    if (std::find(used.begin(), used.end(), key) == used.end())
      throwValueError(field + ": unknown key '" + key + "'");
  }
}

py::array_t<double> vec(const double* v, std::size_t n) {
  py::array_t<double> a(static_cast<py::ssize_t>(n));
  std::copy(v, v + n, a.mutable_data());
  return a;
}

py::dict modelDict(const std::string& name, const CameraModel& m) {
  py::dict d;
  d["name"] = name;
  d["width"] = m.width;
  d["height"] = m.height;
  d["fx"] = m.fx;
  d["fy"] = m.fy;
  d["cx"] = m.cx;
  d["cy"] = m.cy;
  d["distortion"] = vec(m.dist.data(), 5);
  return d;
}

py::dict cameraDict(const ColorCamera& c) {
  py::dict d = modelDict(c.name, c.model);
  d["R"] = vec(c.pose.R.data(), 9).reshape({3, 3});
  const std::array<double, 3> r = c.pose.rvec();
  d["rvec"] = vec(r.data(), 3);
  d["t"] = vec(c.pose.t.data(), 3);
  return d;
}

Rig rigFromDicts(const py::dict& tof, const py::list& cameras) {
  Rig rig;
  {
    std::vector<std::string> used;
    if (tof.contains("name")) {
      used.push_back("name");
      rig.tof_name = tof["name"].cast<std::string>();
    }
    rig.tof = modelFromDict(tof, "tof", used);
    rejectUnknown(tof, used, "tof");
  }
  for (std::size_t k = 0; k < cameras.size(); ++k) {
    const std::string field = "cameras[" + std::to_string(k) + "]";
    if (!py::isinstance<py::dict>(cameras[k])) throwValueError(field + ": expected a dict");
    const py::dict d = cameras[k].cast<py::dict>();
    std::vector<std::string> used;
    ColorCamera c;
    c.name = "camera" + std::to_string(k);
    if (d.contains("name")) {
      used.push_back("name");
      c.name = d["name"].cast<std::string>();
    }
    c.model = modelFromDict(d, field, used);
    c.pose = poseFromDict(d, field, used);
    rejectUnknown(d, used, field);
    rig.cameras.push_back(c);
  }
  try {
    rig.validate("rig");
  } catch (const ConfigError& e) {
    throwValueError(e.what());
  }
  return rig;
}

const char* kRigDoc = R"doc(A rig: one ToF camera and N >= 1 colour cameras posed in the ToF frame (x_c = R x_tof + t, metres).

Rig(tof, cameras)
    tof: dict with width, height, fx, fy, cx, cy (or K, a 3x3 matrix), optional distortion (k1 k2 p1 p2 k3,
        OpenCV's order) and name.
    cameras: list of dicts, each like tof plus the pose ToF -> camera: R (3x3 or 9 values, row-major) or
        rvec (Rodrigues, radians), and t (3 values, metres); or T (4x4). Unknown keys raise ValueError, and so
        does an invalid calibration (non-orthonormal R, non-positive focal length, ...).
Rig.load(path) reads the YAML rig file (the format tricam-calibrate writes, see docs/pipeline.md);
rig.save(path) writes it.

Example (a RealSense-style calibration, no YAML):
    rig = tricam.Rig(tof=dict(width=176, height=144, fx=250.6, fy=250.6, cx=88, cy=72),
                     cameras=[dict(name="rgb", width=640, height=480, K=K, distortion=d, R=R, t=t)]))doc";

}  // namespace

void bindRig(py::module_& m) {
  py::class_<Rig>(m, "Rig", kRigDoc)
      .def(py::init(&rigFromDicts), py::arg("tof"), py::arg("cameras"),
           "Rig(tof: dict, cameras: list[dict]) -> Rig\n\nBuilds and validates a rig from dicts (see the class "
           "documentation for the keys).")
      .def_static(
          "load",
          [](const std::string& path) {
            requirePath(path, "rig file");
            return Rig::load(path);
          },
          py::arg("path"),
          "load(path) -> Rig\n\nReads a rig YAML file. FileNotFoundError if it does not exist; tricam.Error "
          "naming the file and the field if it is malformed.")
      .def(
          "save", [](const Rig& r, const std::string& path) { r.save(path); }, py::arg("path"),
          "save(path)\n\nWrites the rig as YAML (the format Rig.load and the C++ tools read).")
      .def_property_readonly(
          "tof", [](const Rig& r) { return modelDict(r.tof_name, r.tof); },
          "The ToF camera: dict with name, width, height, fx, fy, cx, cy, distortion (5 values).")
      .def_property_readonly(
          "cameras",
          [](const Rig& r) {
            py::list l;
            for (const ColorCamera& c : r.cameras) l.append(cameraDict(c));
            return l;
          },
          "The colour cameras: list of dicts with the ToF's keys plus R (3x3), rvec and t (ToF -> camera). "
          "Rig(tof=rig.tof, cameras=rig.cameras) rebuilds the rig.")
      .def_property_readonly(
          "camera_names",
          [](const Rig& r) {
            std::vector<std::string> n;
            for (const ColorCamera& c : r.cameras) n.push_back(c.name);
            return n;
          },
          "Names of the colour cameras, in rig order.")
      .def(
          "find_camera", [](const Rig& r, const std::string& name) { return r.findCamera(name); }, py::arg("name"),
          "find_camera(name) -> int\n\nIndex of the colour camera with this name, or -1.")
      .def("__len__", [](const Rig& r) { return r.cameras.size(); }, "Number of colour cameras.")
      .def("__repr__", [](const Rig& r) {
        std::string s = "tricam.Rig(tof=" + r.tof_name + " " + std::to_string(r.tof.width) + "x" +
                        std::to_string(r.tof.height) + ", cameras=[";
        for (std::size_t c = 0; c < r.cameras.size(); ++c)
          s += (c ? ", " : "") + r.cameras[c].name + " " + std::to_string(r.cameras[c].model.width) + "x" +
               std::to_string(r.cameras[c].model.height);
        return s + "])";
      });
}

}  // namespace tricam::python
