// tricam Python bindings — declarations shared by the binding sources.
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <tricam/core/fusion.h>
#include <tricam/core/rig.h>
#include <tricam/core/tof_image.h>

namespace tricam::python {

namespace py = pybind11;

/// tricam.Error, the Python exception for C++ errors that are neither bad arguments nor missing files.
PyObject* errorType();

/// Raises ValueError with `message`.
[[noreturn]] void throwValueError(const std::string& message);
/// Raises FileNotFoundError(ENOENT, message, path).
[[noreturn]] void throwFileNotFound(const std::string& message, const std::string& path);
/// Raises FileNotFoundError unless `path` exists; `what` says what the path should be ("recording", …).
void requirePath(const std::string& path, const std::string& what);

// ---- options (options.cpp): keyword options with the names of FusionOptions / OcclusionParams fields.
/// Sets the OcclusionParams field `key` (method, alpha, dilation, margin, …); false if there is no such field.
bool setOcclusionOption(OcclusionParams& p, const std::string& key, py::handle value);
/// Sets a fusion option (policy, compensate, mixed, priority, cameras, band_rows, mixed_*, or an occlusion
/// field); false if there is no such option. `rig` resolves camera names.
bool setFusionOption(FusionOptions& o, const Rig& rig, const std::string& key, py::handle value);
/// Applies every entry of `kwargs` with setFusionOption; an unknown name raises TypeError; then validates.
void applyFusionOptions(FusionOptions& o, const Rig& rig, const py::dict& kwargs, const char* function);
/// Applies every entry with setOcclusionOption (TypeError for unknown names), then validates.
void applyOcclusionOptions(OcclusionParams& p, const py::dict& kwargs, const char* function);
/// The options as a dict with the keyword names.
py::dict fusionOptionsDict(const FusionOptions& o, const Rig& rig);
py::dict occlusionOptionsDict(const OcclusionParams& p);

// ---- frames (frame.cpp)
/** \brief The data behind a tricam.FusedFrame: the ToF points (planar), the fused result, the ToF cues as
 * the fused PCD stores them, and where the frame came from. NumPy views keep it alive. */
struct FrameData {
  int width = 0, height = 0;
  std::vector<std::string> camera_names;
  AlignedVector<float> points;  ///< the x, y and z planes, one after the other (one buffer: one NumPy view)
  float* x() { return points.data(); }
  float* y() { return points.data() + size(); }
  float* z() { return points.data() + 2 * size(); }
  const float* x() const { return points.data(); }
  const float* y() const { return points.data() + size(); }
  const float* z() const { return points.data() + 2 * size(); }
  FusedFrame fused;
  bool has_amplitude = false, has_confidence = false;
  AlignedVector<float> amplitude, confidence;  ///< as tricam::PointFused holds them (decoded amplitude)
  std::int64_t index = -1;
  double timestamp = std::numeric_limits<double>::quiet_NaN();
  std::size_t size() const { return static_cast<std::size_t>(width) * height; }
  void resize(int w, int h, std::size_t cameras);
  /// Decodes the SR4000 cues the way the grabber does for its PointFused clouds.
  void setCues(const std::uint16_t* amplitude_raw, const std::uint16_t* confidence_raw);
};

/// A NumPy view of n float planes of h × w, `plane_stride_bytes` apart in one buffer, as an (h, w, n) array (no
/// copy); `base` keeps the buffer alive.
py::array planarView(const float* first, std::ptrdiff_t plane_stride_bytes, int h, int w, int n, py::handle base,
                     bool writeable = true);

void bindRig(py::module_& m);
void bindFuser(py::module_& m);
void bindFrame(py::module_& m);
void bindGrabber(py::module_& m);
void bindEval(py::module_& m);

}  // namespace tricam::python
