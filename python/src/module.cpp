// tricam Python bindings — the module: exceptions, version, data files, images and the scan-line kernels.
#include <cerrno>
#include <cmath>
#include <stdexcept>
#include <sys/stat.h>

#include <opencv2/imgcodecs.hpp>

#include <tricam/core/occlusion.h>
#include <tricam/devices/device.h>

#include "bind.h"

namespace tricam::python {

namespace {
PyObject* g_error = nullptr;
}

PyObject* errorType() { return g_error; }

void throwValueError(const std::string& message) { throw py::value_error(message); }

void throwFileNotFound(const std::string& message, const std::string& path) {
  py::object e = py::reinterpret_borrow<py::object>(PyExc_FileNotFoundError)(ENOENT, message, path);
  PyErr_SetObject(PyExc_FileNotFoundError, e.ptr());
  throw py::error_already_set();
}

void requirePath(const std::string& path, const std::string& what) {
  struct stat st;
  if (path.empty() || ::stat(path.c_str(), &st) != 0) throwFileNotFound(what + " not found", path);
}

namespace {

const char* kDetectDoc = R"doc(detect_occlusion(projected_u, depth, method="visibility", reverse=False, footprint=1.0, status=None, **params)

Runs one of tricam's scan-line occlusion kernels on NumPy arrays.

projected_u: float32 array, 1-D (one scan line) or 2-D (rows, each a scan line): the key that must increase
    along the scan for points the camera sees in order (the projected colour-image coordinate; NaN where a
    point has no projection).
depth: float32 array of the same shape: the depth of each point (NaN or <= 0 where there is none).
method: "visibility" (default), "improved", "paper" or "none" (the z-buffer detectors need the whole image).
reverse: scan from the last element to the first with the key negated (a camera right of the ToF camera).
footprint: one ToF pixel's extent in key units (colour focal length / ToF focal length).
status: optional uint8 array of starting states; by default 0 where depth is invalid, 1 where the key is
    NaN, else 2.
params: any OcclusionParams field (alpha, dilation, margin, visibility_tolerance_px, ...).

Returns a uint8 array of the input's shape: 0 no depth, 1 outside, 2 visible, 3 occluded.)doc";

py::array_t<std::uint8_t> detectOcclusion(py::array projected_u, py::array depth, const std::string& method, bool reverse,
                                          float footprint, py::object status, py::kwargs params) {
  OcclusionParams p;
  p.method = parseOcclusionMethod(method);
  if (p.method == OcclusionMethod::kZBuffer || p.method == OcclusionMethod::kMesh)
    throwValueError("detect_occlusion: method '" + method +
                    "' needs the colour image's geometry; use none, paper, improved or visibility");
  applyOcclusionOptions(p, params, "detect_occlusion");
  auto need = [](const py::array& a, const char* name) {
    if (!a.dtype().is(py::dtype::of<float>()))
      throwValueError(std::string("detect_occlusion: ") + name + " must be float32, got " +
                      py::str(a.dtype()).cast<std::string>());
    if (a.ndim() != 1 && a.ndim() != 2)
      throwValueError(std::string("detect_occlusion: ") + name + " must be 1-D or 2-D");
    if (!(a.flags() & py::array::c_style))
      throwValueError(std::string("detect_occlusion: ") + name + " must be C-contiguous (numpy.ascontiguousarray)");
  };
  need(projected_u, "projected_u");
  need(depth, "depth");
  std::vector<py::ssize_t> shape(projected_u.shape(), projected_u.shape() + projected_u.ndim());
  if (depth.ndim() != projected_u.ndim() || !std::equal(shape.begin(), shape.end(), depth.shape()))
    throwValueError("detect_occlusion: projected_u and depth must have the same shape");
  const int width = static_cast<int>(shape.back());
  const int height = projected_u.ndim() == 2 ? static_cast<int>(shape[0]) : 1;
  const std::size_t n = static_cast<std::size_t>(width) * height;
  const float* u = static_cast<const float*>(projected_u.data());
  const float* d = static_cast<const float*>(depth.data());
  py::array_t<std::uint8_t> out(shape);
  std::uint8_t* st = out.mutable_data();
  if (!status.is_none()) {
    py::array s = py::array::ensure(status);
    if (!s || !s.dtype().is(py::dtype::of<std::uint8_t>()) || s.ndim() != projected_u.ndim() ||
        !std::equal(shape.begin(), shape.end(), s.shape()))
      throwValueError("detect_occlusion: status must be a uint8 array of the same shape as projected_u");
    py::array sc = py::array::ensure(s, py::array::c_style);
    std::memcpy(st, sc.data(), n);
    for (std::size_t i = 0; i < n; ++i)
      if (st[i] > kOccluded) throwValueError("detect_occlusion: status values must be 0..3");
  } else {
    for (std::size_t i = 0; i < n; ++i)
      st[i] = !(std::isfinite(d[i]) && d[i] > 0) ? kNoDepth : !std::isfinite(u[i]) ? kOutside : kVisible;
  }
  {
    py::gil_scoped_release release;
    ScanPlan plan;
    plan.along_rows = true;
    plan.reverse = reverse;
    if (p.method != OcclusionMethod::kNone) detectOcclusionScan(u, u, d, st, width, height, plan, p, footprint);
  }
  return out;
}

const char* kWriteImageDoc = R"doc(write_image(path, image)

Writes a uint8 image with OpenCV (the format follows the extension: .png, .jpg, ...). `image` is (h, w)
grey, (h, w, 3) BGR or (h, w, 4) BGRA, OpenCV's channel order. Raises tricam.Error if it cannot be written.)doc";

void writeImage(const std::string& path, py::array image) {
  if (!image.dtype().is(py::dtype::of<std::uint8_t>())) throwValueError("write_image: the image must be uint8");
  if (image.ndim() != 2 && !(image.ndim() == 3 && (image.shape(2) == 1 || image.shape(2) == 3 || image.shape(2) == 4)))
    throwValueError("write_image: the image must be (h, w), (h, w, 3) or (h, w, 4)");
  py::array c = py::array::ensure(image, py::array::c_style);
  const int ch = image.ndim() == 3 ? static_cast<int>(image.shape(2)) : 1;
  const cv::Mat m(static_cast<int>(image.shape(0)), static_cast<int>(image.shape(1)), CV_8UC(ch),
                  const_cast<void*>(c.data()));
  bool ok = false;
  {
    py::gil_scoped_release release;
    try {
      ok = cv::imwrite(path, m);
    } catch (const cv::Exception& e) {
      throw std::runtime_error("write_image: " + path + ": " + e.what());
    }
  }
  if (!ok) throw std::runtime_error("write_image: " + path + ": cannot be written");
}

py::array readImage(const std::string& path) {
  requirePath(path, "image");
  cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (m.empty()) throw std::runtime_error("read_image: " + path + ": not an image OpenCV can read");
  if (!m.isContinuous()) m = m.clone();
  const int ch = m.channels();
  std::vector<py::ssize_t> shape{m.rows, m.cols};
  if (ch > 1) shape.push_back(ch);
  py::dtype dt = m.depth() == CV_16U ? py::dtype::of<std::uint16_t>() : py::dtype::of<std::uint8_t>();
  if (m.depth() != CV_16U && m.depth() != CV_8U) throw std::runtime_error("read_image: " + path + ": not 8 or 16 bits");
  py::array out(dt, shape);
  std::memcpy(out.mutable_data(), m.data, m.total() * m.elemSize());
  return out;
}

}  // namespace

}  // namespace tricam::python

PYBIND11_MODULE(_core, m) {
  using namespace tricam::python;
  // Every docstring starts with its own Python signature; pybind11's C++-typed ones would repeat it less legibly.
  py::options options;
  options.disable_function_signatures();
  m.doc() = "tricam: ToF + colour camera fusion into occlusion-aware coloured point clouds (C++ core).";
  m.attr("__version__") = TRICAM_VERSION;

  g_error = PyErr_NewExceptionWithDoc("tricam.Error",
                                      "An error of the tricam C++ library (bad configuration, unreadable data, "
                                      "a device that cannot be opened); the message is the library's.",
                                      PyExc_RuntimeError, nullptr);
  m.attr("Error") = py::reinterpret_borrow<py::object>(g_error);
  // C++ exceptions: bad arguments become ValueError, everything else tricam.Error, with the C++ message.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const py::error_already_set&) {
      throw;
    } catch (const py::cast_error& e) {  // a Python value of the wrong type for a C++ parameter
      PyErr_SetString(PyExc_TypeError, e.what());
    } catch (const py::builtin_exception&) {
      throw;
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::bad_alloc&) {
      throw;
    } catch (const std::exception& e) {
      PyErr_SetString(g_error, e.what());
    }
  });

  m.def("data_file", &tricam::findDataFile, py::arg("relative"),
        "data_file(relative) -> str\n\nThe path of a data file shipped with tricam ('rigs/tricam.yaml', "
        "'scenes/paper_fig7.yaml', ...): $TRICAM_DATA_DIR, then the installed share/tricam, then the source tree.");
  m.def("detect_occlusion", &detectOcclusion, py::arg("projected_u"), py::arg("depth"), py::arg("method") = "visibility",
        py::arg("reverse") = false, py::arg("footprint") = 1.0f, py::arg("status") = py::none(), kDetectDoc);
  m.def("write_image", &writeImage, py::arg("path"), py::arg("image"), kWriteImageDoc);
  m.def("read_image", &readImage, py::arg("path"),
        "read_image(path) -> numpy.ndarray\n\nReads an image with OpenCV, unchanged: uint8 or uint16, (h, w) or "
        "(h, w, channels) in OpenCV's channel order (BGR). FileNotFoundError if the file does not exist.");

  bindRig(m);
  bindFrame(m);
  bindFuser(m);
  bindGrabber(m);
  bindEval(m);
}
