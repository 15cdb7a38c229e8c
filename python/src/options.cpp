// tricam Python bindings — keyword options named like the fields of FusionOptions, OcclusionParams and
// MixedPixelParams, so that Python code and the C++ documentation use one vocabulary.
#include <functional>
#include <map>

#include "bind.h"

namespace tricam::python {

namespace {

template <class T>
T as(py::handle v, const std::string& key) {
  try {
    return v.cast<T>();
  } catch (const py::cast_error&) {
    throw py::type_error("option '" + key + "': cannot use " + py::repr(v).cast<std::string>());
  }
}

float asFloat(py::handle v, const std::string& key) {
  if (PyBool_Check(v.ptr()) || !(PyFloat_Check(v.ptr()) || PyLong_Check(v.ptr()) || py::isinstance<py::array>(v) ||
                                 PyNumber_Check(v.ptr())))
    throw py::type_error("option '" + key + "': expected a number, got " + py::repr(v).cast<std::string>());
  return static_cast<float>(as<double>(v, key));
}

int asInt(py::handle v, const std::string& key) {
  if (PyBool_Check(v.ptr()) || !PyIndex_Check(v.ptr()))
    throw py::type_error("option '" + key + "': expected an integer, got " + py::repr(v).cast<std::string>());
  return as<int>(v, key);
}

bool asBool(py::handle v, const std::string& key) {
  if (!PyBool_Check(v.ptr()) && !PyLong_Check(v.ptr()))
    throw py::type_error("option '" + key + "': expected True or False, got " + py::repr(v).cast<std::string>());
  return as<bool>(v, key);
}

using FloatField = float OcclusionParams::*;
const std::map<std::string, FloatField>& occlusionFloats() {
  static const std::map<std::string, FloatField> m{
      {"alpha", &OcclusionParams::alpha},
      {"margin", &OcclusionParams::margin},
      {"min_parallax", &OcclusionParams::min_parallax},
      {"connect", &OcclusionParams::connect},
      {"tolerance", &OcclusionParams::tolerance},
      {"outlier_guard", &OcclusionParams::outlier_guard},
      {"zbuffer_tolerance_px", &OcclusionParams::zbuffer_tolerance_px},
      {"zbuffer_tolerance", &OcclusionParams::zbuffer_tolerance},
      {"zbuffer_tolerance_abs", &OcclusionParams::zbuffer_tolerance_abs},
      {"zbuffer_footprint", &OcclusionParams::zbuffer_footprint},
      {"mesh_discontinuity_px", &OcclusionParams::mesh_discontinuity_px},
      {"visibility_tolerance_px", &OcclusionParams::visibility_tolerance_px},
      {"visibility_discontinuity", &OcclusionParams::visibility_discontinuity},
      {"visibility_slope", &OcclusionParams::visibility_slope},
      {"visibility_extent", &OcclusionParams::visibility_extent},
  };
  return m;
}

using MixedField = float MixedPixelParams::*;
const std::map<std::string, MixedField>& mixedFloats() {
  static const std::map<std::string, MixedField> m{
      {"mixed_depth_abs", &MixedPixelParams::depth_abs},
      {"mixed_depth_rel", &MixedPixelParams::depth_rel},
      {"mixed_noise_sigmas", &MixedPixelParams::noise_sigmas},
      {"mixed_sigma_ref_m", &MixedPixelParams::sigma_ref_m},
      {"mixed_amplitude_ref", &MixedPixelParams::amplitude_ref},
      {"mixed_background", &MixedPixelParams::background},
  };
  return m;
}

/// A camera given by index or name.
int cameraIndex(const Rig& rig, py::handle v, const std::string& key) {
  if (py::isinstance<py::str>(v)) {
    const std::string name = v.cast<std::string>();
    const int c = rig.findCamera(name);
    if (c < 0) throwValueError("option '" + key + "': the rig has no camera '" + name + "'");
    return c;
  }
  return asInt(v, key);
}

}  // namespace

bool setOcclusionOption(OcclusionParams& p, const std::string& key, py::handle value) {
  if (key == "method") {
    p.method = parseOcclusionMethod(as<std::string>(value, key));
  } else if (key == "dilation") {
    p.dilation = asInt(value, key);
  } else if (key == "quantize") {
    p.quantize = asBool(value, key);
  } else if (key == "visibility_guard") {
    p.visibility_guard = asBool(value, key);
  } else {
    const auto it = occlusionFloats().find(key);
    if (it == occlusionFloats().end()) return false;
    p.*(it->second) = asFloat(value, key);
  }
  return true;
}

bool setFusionOption(FusionOptions& o, const Rig& rig, const std::string& key, py::handle value) {
  if (setOcclusionOption(o.occlusion, key, value)) return true;
  if (key == "policy") {
    o.policy = parseCompensationPolicy(as<std::string>(value, key));
  } else if (key == "compensate") {
    o.compensate = asBool(value, key);
  } else if (key == "mixed") {
    o.mixed_policy = parseMixedPolicy(as<std::string>(value, key));
  } else if (key == "mixed_filter") {
    o.mixed.enabled = asBool(value, key);
  } else if (key == "band_rows") {
    o.band_rows = asInt(value, key);
  } else if (key == "priority") {
    o.priority.clear();
    if (!value.is_none())
      for (py::handle c : py::iter(value)) o.priority.push_back(cameraIndex(rig, c, key));
  } else if (key == "cameras") {
    o.use_camera.clear();
    if (!value.is_none()) {
      o.use_camera.assign(rig.cameras.size(), false);
      for (py::handle c : py::iter(value)) {
        const int k = cameraIndex(rig, c, key);
        if (k < 0 || k >= static_cast<int>(rig.cameras.size()))
          throwValueError("option 'cameras': camera " + std::to_string(k) + " does not exist, the rig has " +
                          std::to_string(rig.cameras.size()));
        o.use_camera[k] = true;
      }
    }
  } else {
    const auto it = mixedFloats().find(key);
    if (it == mixedFloats().end()) return false;
    o.mixed.*(it->second) = asFloat(value, key);
  }
  return true;
}

void applyFusionOptions(FusionOptions& o, const Rig& rig, const py::dict& kwargs, const char* function) {
  for (auto item : kwargs) {
    const std::string key = py::str(item.first);
    if (!setFusionOption(o, rig, key, item.second))
      throw py::type_error(std::string(function) + "() got an unexpected keyword argument '" + key + "'");
  }
  validate(o.occlusion);
  validate(o.mixed);
  if (o.band_rows < 0) throwValueError("fusion options: band_rows must be >= 0");
}

void applyOcclusionOptions(OcclusionParams& p, const py::dict& kwargs, const char* function) {
  for (auto item : kwargs) {
    const std::string key = py::str(item.first);
    if (!setOcclusionOption(p, key, item.second))
      throw py::type_error(std::string(function) + "() got an unexpected keyword argument '" + key + "'");
  }
  validate(p);
}

py::dict occlusionOptionsDict(const OcclusionParams& p) {
  py::dict d;
  d["method"] = toString(p.method);
  for (const auto& [name, field] : occlusionFloats()) d[name.c_str()] = p.*field;
  d["dilation"] = p.dilation;
  d["quantize"] = p.quantize;
  d["visibility_guard"] = p.visibility_guard;
  return d;
}

py::dict fusionOptionsDict(const FusionOptions& o, const Rig& rig) {
  py::dict d = occlusionOptionsDict(o.occlusion);
  d["policy"] = toString(o.policy);
  d["compensate"] = o.compensate;
  d["mixed"] = toString(o.mixed_policy);
  d["mixed_filter"] = o.mixed.enabled;
  for (const auto& [name, field] : mixedFloats()) d[name.c_str()] = o.mixed.*field;
  d["band_rows"] = o.band_rows;
  py::list priority;
  for (int c : o.priority) priority.append(rig.cameras[c].name);
  d["priority"] = o.priority.empty() ? py::object(py::none()) : py::object(priority);
  py::list cams;
  for (std::size_t c = 0; c < o.use_camera.size(); ++c)
    if (o.use_camera[c]) cams.append(rig.cameras[c].name);
  d["cameras"] = o.use_camera.empty() ? py::object(py::none()) : py::object(cams);
  return d;
}

}  // namespace tricam::python
