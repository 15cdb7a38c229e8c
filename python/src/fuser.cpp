// tricam Python bindings — tricam.Fuser: the fusion pipeline on NumPy arrays (xyz or a distance image, and the
// colour images as OpenCV gives them). The GIL is released while fusing; one lock per Fuser serialises callers.
#include <cmath>
#include <mutex>

#include "bind.h"

namespace tricam::python {

namespace {

struct PyFuser {
  std::unique_ptr<Fuser> fuser;
  std::mutex mutex;  ///< a Fuser is not thread-safe: threads sharing one take turns
};

std::string dtypeName(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }

std::string shapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

py::array asArray(py::handle v, const std::string& what) {
  if (!py::isinstance<py::array>(v))
    throwValueError(what + " must be a NumPy array, got " + py::str(py::type::of(v)).cast<std::string>());
  return py::reinterpret_borrow<py::array>(v);
}

/// A (H, W) uint16 C-contiguous cue image, or null for None.
const std::uint16_t* cue(py::handle v, const char* name, int w, int h, std::vector<py::array>& keep) {
  if (v.is_none()) return nullptr;
  py::array a = asArray(v, name);
  if (!a.dtype().is(py::dtype::of<std::uint16_t>()))
    throwValueError(std::string(name) + " must be uint16 (the SR4000's raw encoding), got " + dtypeName(a));
  if (a.ndim() != 2 || a.shape(0) != h || a.shape(1) != w)
    throwValueError(std::string(name) + " must be (" + std::to_string(h) + ", " + std::to_string(w) + "), got " +
                    shapeText(a));
  if (!(a.flags() & py::array::c_style))
    throwValueError(std::string(name) + " must be C-contiguous (numpy.ascontiguousarray)");
  keep.push_back(a);
  return static_cast<const std::uint16_t*>(a.data());
}

enum class Input { kXyz, kDistanceF32, kDistanceU16 };

/// Everything fuse() reads, checked with the GIL held.
struct Inputs {
  Input kind = Input::kXyz;
  const char* base = nullptr;
  py::ssize_t s0 = 0, s1 = 0, s2 = 0;  ///< byte strides
  float scale = 1.0f;
  std::vector<ImageView> images;
  TofCues cues;
  std::vector<py::array> keep;
};

Inputs parseInputs(const Fuser& f, py::handle points, py::handle images, py::handle amplitude, py::handle confidence,
                   py::handle depth_scale) {
  const Rig& rig = f.rig();
  const int w = rig.tof.width, h = rig.tof.height;
  Inputs in;
  py::array p = asArray(points, "points_or_depth");
  const std::string expect = "(" + std::to_string(h) + ", " + std::to_string(w) + ")";
  if (p.ndim() == 3) {
    if (!p.dtype().is(py::dtype::of<float>())) throwValueError("xyz must be float32, got " + dtypeName(p));
    if (p.shape(0) != h || p.shape(1) != w || p.shape(2) != 3)
      throwValueError("xyz must be (" + std::to_string(h) + ", " + std::to_string(w) + ", 3) for the ToF camera '" +
                      rig.tof_name + "', got " + shapeText(p));
    if (!depth_scale.is_none()) throwValueError("depth_scale applies to a distance image, not to xyz");
    in.kind = Input::kXyz;
    in.s2 = p.strides(2);
  } else if (p.ndim() == 2) {
    if (p.shape(0) != h || p.shape(1) != w)
      throwValueError("the distance image must be " + expect + " for the ToF camera '" + rig.tof_name + "', got " +
                      shapeText(p));
    if (p.dtype().is(py::dtype::of<float>())) {
      in.kind = Input::kDistanceF32;
    } else if (p.dtype().is(py::dtype::of<std::uint16_t>())) {
      if (depth_scale.is_none()) throwValueError("a uint16 distance image needs depth_scale (metres per unit)");
      in.kind = Input::kDistanceU16;
    } else {
      throwValueError("the distance image must be float32 (metres) or uint16 (with depth_scale), got " + dtypeName(p));
    }
    if (!depth_scale.is_none()) {
      const double s = depth_scale.cast<double>();
      if (!(std::isfinite(s) && s > 0)) throwValueError("depth_scale must be a positive number");
      in.scale = static_cast<float>(s);
    }
  } else {
    throwValueError("points_or_depth must be (H, W, 3) float32 xyz or an (H, W) distance image, got " + shapeText(p));
  }
  in.base = static_cast<const char*>(p.data());
  in.s0 = p.strides(0);
  in.s1 = p.strides(1);
  in.keep.push_back(p);

  if (py::isinstance<py::array>(images) || py::isinstance<py::str>(images) || !py::isinstance<py::sequence>(images))
    throwValueError("images must be a list with one image (or None) per colour camera");
  const py::sequence seq = py::reinterpret_borrow<py::sequence>(images);
  if (seq.size() != rig.cameras.size())
    throwValueError("got " + std::to_string(seq.size()) + " colour images, the rig has " +
                    std::to_string(rig.cameras.size()) + " cameras");
  for (std::size_t c = 0; c < seq.size(); ++c) {
    ImageView v;
    py::object o = seq[c];
    const std::string name = "image of camera '" + rig.cameras[c].name + "'";
    if (!o.is_none()) {
      py::array a = asArray(o, name);
      if (!a.dtype().is(py::dtype::of<std::uint8_t>())) throwValueError(name + " must be uint8, got " + dtypeName(a));
      const int ch = a.ndim() == 3 ? static_cast<int>(a.shape(2)) : 1;
      if (!(a.ndim() == 2 || (a.ndim() == 3 && (ch == 1 || ch == 3 || ch == 4))))
        throwValueError(name + " must be (h, w), (h, w, 3) BGR or (h, w, 4) BGRA, got " + shapeText(a));
      // Rows may be padded (a crop); the pixels of a row must be contiguous.
      if ((a.ndim() == 3 && a.strides(2) != 1) || a.strides(1) != ch || a.strides(0) < a.shape(1) * ch)
        throwValueError(name + " is not contiguous (numpy.ascontiguousarray)");
      v.data = static_cast<const std::uint8_t*>(a.data());
      v.height = static_cast<int>(a.shape(0));
      v.width = static_cast<int>(a.shape(1));
      v.channels = ch;
      v.step = static_cast<std::size_t>(a.strides(0));
      in.keep.push_back(a);
    }
    in.images.push_back(v);
  }
  in.cues.amplitude = cue(amplitude, "amplitude", w, h, in.keep);
  in.cues.confidence = cue(confidence, "confidence", w, h, in.keep);
  try {
    XyzView probe;
    probe.width = w;
    probe.height = h;
    f.checkInputs(probe, in.images);
  } catch (const ConfigError& e) {
    throwValueError(e.what());
  }
  return in;
}

/// Copies the ToF input into the frame's planar buffers (xyz) or converts a distance image through the rays.
void loadPoints(const Fuser& f, const Inputs& in, FrameData& d) {
  const int w = d.width, h = d.height;
  if (in.kind == Input::kXyz) {
    for (int r = 0; r < h; ++r) {
      const char* row = in.base + r * in.s0;
      float* x = d.x() + static_cast<std::size_t>(r) * w;
      float* y = d.y() + static_cast<std::size_t>(r) * w;
      float* z = d.z() + static_cast<std::size_t>(r) * w;
      if (in.s1 == 12 && in.s2 == 4) {  // interleaved rows, the common case
        const float* p = reinterpret_cast<const float*>(row);
        for (int c = 0; c < w; ++c) {
          x[c] = p[3 * c];
          y[c] = p[3 * c + 1];
          z[c] = p[3 * c + 2];
        }
      } else {
        for (int c = 0; c < w; ++c) {
          const char* q = row + c * in.s1;
          std::memcpy(&x[c], q, 4);
          std::memcpy(&y[c], q + in.s2, 4);
          std::memcpy(&z[c], q + 2 * in.s2, 4);
        }
      }
    }
    return;
  }
  AlignedVector<float> dist(d.size());
  for (int r = 0; r < h; ++r) {
    const char* row = in.base + r * in.s0;
    float* out = dist.data() + static_cast<std::size_t>(r) * w;
    if (in.kind == Input::kDistanceF32) {
      for (int c = 0; c < w; ++c) {
        float v;
        std::memcpy(&v, row + c * in.s1, 4);
        out[c] = v * in.scale;
      }
    } else {
      for (int c = 0; c < w; ++c) {
        std::uint16_t v;
        std::memcpy(&v, row + c * in.s1, 2);
        out[c] = static_cast<float>(v) * in.scale;  // 0 stays 0: no depth
      }
    }
  }
  f.distanceToXyz(dist.data(), d.x(), d.y(), d.z());
}

std::shared_ptr<FrameData> fuse(PyFuser& self, py::handle points, py::handle images, py::handle amplitude,
                                py::handle confidence, py::handle depth_scale, py::handle out) {
  Fuser& f = *self.fuser;
  const Rig& rig = f.rig();
  Inputs in = parseInputs(f, points, images, amplitude, confidence, depth_scale);
  std::shared_ptr<FrameData> d;
  if (!out.is_none()) {  // reuse a frame's buffers (its NumPy views then show the new result)
    d = out.cast<std::shared_ptr<FrameData>>();
    if (d->width != rig.tof.width || d->height != rig.tof.height || d->camera_names.size() != rig.cameras.size())
      throwValueError("out: the frame was fused for another rig");
  } else {
    d = std::make_shared<FrameData>();
    d->resize(rig.tof.width, rig.tof.height, rig.cameras.size());
    for (const ColorCamera& c : rig.cameras) d->camera_names.push_back(c.name);
  }
  {
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(self.mutex);
    loadPoints(f, in, *d);
    d->setCues(in.cues.amplitude, in.cues.confidence);
    f.fuse(planarXyz(d->x(), d->y(), d->z(), d->width, d->height), in.images, d->fused, in.cues);
  }
  return d;
}

const char* kFuserDoc = R"doc(The fusion pipeline for one rig (tricam::Fuser): projection into every colour camera, occlusion
detection per camera, and colouring each point from a camera that sees it.

Fuser(rig, method="visibility", alpha=0.0, policy="primary", compensate=True, mixed="uncolour",
      priority=None, cameras=None, band_rows=0, **options)
    method: occlusion detector: "visibility" (default), "improved", "paper", "zbuffer", "mesh", "none".
    alpha: run widening of the paper and improved detectors (paper: 0..1).
    policy: "primary" (first camera in priority order that sees the point) or "most-direct".
    compensate: False = a point hidden in its primary camera gets no colour.
    mixed: mixed (flying) pixels: "keep", "uncolour" or "drop".
    priority: camera names or indices in priority order (None = rig order).
    cameras: camera names or indices to use (None = all).
    band_rows: ToF rows fused at a time (0 = automatic; the result does not depend on it).
    options: any other OcclusionParams field by name (dilation, margin, min_parallax, quantize, connect,
        tolerance, outlier_guard, zbuffer_tolerance_px, zbuffer_tolerance, zbuffer_tolerance_abs,
        zbuffer_footprint, mesh_discontinuity_px, visibility_tolerance_px, visibility_discontinuity,
        visibility_slope, visibility_extent, visibility_guard) and the mixed-pixel detector's parameters
        mixed_filter (on/off), mixed_depth_abs, mixed_depth_rel, mixed_noise_sigmas, mixed_sigma_ref_m,
        mixed_amplitude_ref, mixed_background.
Bad values raise ValueError with the C++ library's message; unknown names raise TypeError.
Everything that depends on the calibration is computed once here. Threads may share a Fuser (calls take
turns) or use one each (they run in parallel: fuse() releases the GIL).)doc";

const char* kFuseDoc = R"doc(fuse(points_or_depth, images, amplitude=None, confidence=None, depth_scale=None, out=None) -> FusedFrame

points_or_depth: (H, W, 3) float32 xyz in the ToF frame (metres, NaN = no depth), or an (H, W) radial
    distance image: float32 metres, or uint16 with depth_scale (metres per unit; 0 = no depth), turned
    into xyz through the ToF camera's per-pixel rays (tricam::Fuser::distanceToXyz).
images: one image per colour camera, in rig order: (h, w, 3) uint8 BGR or (h, w, 4) BGRA as OpenCV gives
    them, or (h, w) grey; None marks a camera absent from this frame.
amplitude, confidence: (H, W) uint16 SR4000 cues in the raw encoding (used by the mixed-pixel detector;
    stored in the fused PCD).
out: a FusedFrame from an earlier call with this rig whose buffers are reused (its views change).
Raises ValueError for a wrong shape, dtype, layout or number of images.)doc";

}  // namespace

void bindFuser(py::module_& m) {
  py::class_<PyFuser>(m, "Fuser", kFuserDoc)
      .def(py::init([](const Rig& rig, py::object method, py::object alpha, py::object policy, py::object compensate,
                       py::object mixed, py::object priority, py::object cameras, py::object band_rows,
                       py::kwargs kwargs) {
             FusionOptions o;
             py::dict all;
             all["method"] = method;
             all["alpha"] = alpha;
             all["policy"] = policy;
             all["compensate"] = compensate;
             all["mixed"] = mixed;
             all["priority"] = priority;
             all["cameras"] = cameras;
             all["band_rows"] = band_rows;
             for (auto item : kwargs) all[item.first] = item.second;
             applyFusionOptions(o, rig, all, "Fuser");
             auto f = std::make_unique<PyFuser>();
             try {
               f->fuser = std::make_unique<Fuser>(rig, o);
             } catch (const ConfigError& e) {
               throwValueError(e.what());
             }
             return f;
           }),
           py::arg("rig"), py::kw_only(), py::arg("method") = "visibility", py::arg("alpha") = 0.0,
           py::arg("policy") = "primary", py::arg("compensate") = true, py::arg("mixed") = "uncolour",
           py::arg("priority") = py::none(), py::arg("cameras") = py::none(), py::arg("band_rows") = 0)
      .def("fuse", &fuse, py::arg("points_or_depth"), py::arg("images"), py::arg("amplitude") = py::none(),
           py::arg("confidence") = py::none(), py::arg("depth_scale") = py::none(), py::arg("out") = py::none(),
           kFuseDoc)
      .def(
          "distance_to_xyz",
          [](PyFuser& self, py::array distance) {
            const Fuser& f = *self.fuser;
            const int w = f.rig().tof.width, h = f.rig().tof.height;
            if (!distance.dtype().is(py::dtype::of<float>()) || distance.ndim() != 2 || distance.shape(0) != h ||
                distance.shape(1) != w)
              throwValueError("distance must be a (" + std::to_string(h) + ", " + std::to_string(w) +
                              ") float32 array (metres)");
            py::array c = py::array::ensure(distance, py::array::c_style);
            auto d = std::make_shared<FrameData>();
            d->resize(w, h, 0);
            f.distanceToXyz(static_cast<const float*>(c.data()), d->x(), d->y(), d->z());
            py::object owner = py::cast(d);
            return planarView(d->x(), static_cast<std::ptrdiff_t>(d->size()) * 4, h, w, 3, owner);
          },
          py::arg("distance"),
          "distance_to_xyz(distance) -> numpy.ndarray\n\n(H, W) float32 radial distance (metres) -> (H, W, 3) "
          "float32 xyz through the ToF camera's per-pixel unit rays; distance <= 0 or NaN gives NaN.")
      .def(
          "set_options",
          [](PyFuser& self, py::kwargs kwargs) {
            std::lock_guard<std::mutex> lock(self.mutex);
            FusionOptions o = self.fuser->options();
            applyFusionOptions(o, self.fuser->rig(), kwargs, "set_options");
            self.fuser->setOptions(o);
          },
          "set_options(**options)\n\nChanges some options (the names of the constructor); the others keep their "
          "values.")
      .def_property_readonly(
          "options", [](PyFuser& self) { return fusionOptionsDict(self.fuser->options(), self.fuser->rig()); },
          "The options as a dict with the constructor's keyword names.")
      .def_property_readonly(
          "rig", [](PyFuser& self) { return self.fuser->rig(); }, "A copy of the rig.")
      .def_property_readonly(
          "shape", [](PyFuser& self) { return py::make_tuple(self.fuser->rig().tof.height, self.fuser->rig().tof.width); },
          "(height, width) of the ToF camera.")
      .def("__repr__", [](PyFuser& self) {
        return "tricam.Fuser(" + std::to_string(self.fuser->rig().cameras.size()) + " cameras, method " +
               toString(self.fuser->options().occlusion.method) + ")";
      });
}

}  // namespace tricam::python
