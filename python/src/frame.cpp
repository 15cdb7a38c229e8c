// tricam Python bindings — tricam.FusedFrame: one fused frame, its arrays as NumPy views of the C++ buffers,
// and the binary PCDs tricam-grab writes (the same toPointCloud + pcl::io::savePCDFileBinary path).
#include <sys/stat.h>

#include <pcl/io/pcd_io.h>

#include <tricam/cloud/cloud.h>

#include "bind.h"

namespace tricam::python {

void FrameData::resize(int w, int h, std::size_t) {
  width = w;
  height = h;
  const std::size_t n = size();
  points.resize(3 * n);
  fused.rgba.assign(n, 0);
  fused.visible.assign(n, 0);
  fused.occluded.assign(n, 0);
  fused.source.assign(n, 0);
  fused.mixed.assign(n, 0);
}

void FrameData::setCues(const std::uint16_t* amplitude_raw, const std::uint16_t* confidence_raw) {
  const std::size_t n = size();
  has_amplitude = amplitude_raw != nullptr;
  has_confidence = confidence_raw != nullptr;
  // As TricamGrabber fills PointFused: amplitude without its saturation bit and two reserved LSBs.
  if (has_amplitude) {
    amplitude.resize(n);
    for (std::size_t i = 0; i < n; ++i) amplitude[i] = static_cast<float>((amplitude_raw[i] & 0x7FFF) >> 2);
  }
  if (has_confidence) {
    confidence.resize(n);
    for (std::size_t i = 0; i < n; ++i) confidence[i] = static_cast<float>(confidence_raw[i]);
  }
}

py::array planarView(const float* first, std::ptrdiff_t plane_stride_bytes, int h, int w, int n, py::handle base,
                     bool writeable) {
  std::vector<py::ssize_t> shape{h, w}, strides{static_cast<py::ssize_t>(w) * 4, 4};
  if (n > 1) {
    shape.push_back(n);
    strides.push_back(plane_stride_bytes);
  }
  py::array a(py::dtype::of<float>(), shape, strides, first, base);
  if (!writeable) a.attr("setflags")(py::arg("write") = false);
  return a;
}

namespace {

template <class T>
py::array gridView(const FrameData& d, const T* data, py::handle base) {
  return py::array(py::dtype::of<T>(), {d.height, d.width},
                   {static_cast<py::ssize_t>(d.width) * static_cast<py::ssize_t>(sizeof(T)),
                    static_cast<py::ssize_t>(sizeof(T))},
                   data, base);
}

XyzView xyzOf(const FrameData& d) { return planarXyz(d.x(), d.y(), d.z(), d.width, d.height); }

void requireParentDir(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos || slash == 0) return;
  const std::string dir = path.substr(0, slash);
  struct stat st;
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) throwFileNotFound("directory not found", dir);
}

void toPcd(const FrameData& d, const std::string& path, const std::string& kind) {
  if (kind != "rgba" && kind != "fused") throwValueError("to_pcd: kind must be 'rgba' or 'fused', got '" + kind + "'");
  requireParentDir(path);
  int rc = 0;
  {
    py::gil_scoped_release release;
    if (kind == "rgba") {
      pcl::PointCloud<pcl::PointXYZRGBA> cloud;
      toPointCloud(xyzOf(d), d.fused, cloud);
      rc = pcl::io::savePCDFileBinary(path, cloud);
    } else {
      pcl::PointCloud<PointFused> cloud;
      toPointCloud(xyzOf(d), d.fused, d.has_amplitude ? d.amplitude.data() : nullptr,
                   d.has_confidence ? d.confidence.data() : nullptr, cloud);
      rc = pcl::io::savePCDFileBinary(path, cloud);
    }
  }
  if (rc != 0) throw std::runtime_error("to_pcd: " + path + ": cannot be written");
}

const char* kFrameDoc = R"doc(One fused frame (from Fuser.fuse or Grabber), width x height of the ToF camera.

The array properties are NumPy views of the frame's own buffers (no copy; they keep the frame alive):
    xyz        (H, W, 3) float32, metres in the ToF frame, NaN where there is no depth
    rgba       (H, W) uint32, 0xAARRGGBB (PCL's layout); alpha 255 = coloured, 0 = no colour
    rgb        (H, W, 3) uint8, R G B (a view into rgba)
    source     (H, W) uint8: 0 = no colour, c + 1 = coloured by colour camera c (the validity flag)
    visible    (H, W) uint8 bit mask: bit c set = camera c sees the point
    occluded   (H, W) uint8 bit mask: bit c set = the point projects into camera c but is hidden there
    mixed      (H, W) uint8: 1 = a mixed (flying) pixel
    amplitude, confidence  (H, W) float32 as the fused PCD stores them, or None when not given
to_pcd() writes the binary PCDs tricam-grab writes; to_open3d() gives an open3d.geometry.PointCloud.)doc";

}  // namespace

void bindFrame(py::module_& m) {
  py::class_<FrameData, std::shared_ptr<FrameData>>(m, "FusedFrame", kFrameDoc)
      .def_property_readonly("width", [](const FrameData& d) { return d.width; }, "ToF width (columns).")
      .def_property_readonly("height", [](const FrameData& d) { return d.height; }, "ToF height (rows).")
      .def_property_readonly(
          "shape", [](const FrameData& d) { return py::make_tuple(d.height, d.width); }, "(height, width).")
      .def_property_readonly(
          "index", [](const FrameData& d) { return d.index; },
          "Frame-set index (the grabber's sequence number, or the recording's), -1 if unknown.")
      .def_property_readonly(
          "timestamp", [](const FrameData& d) { return d.timestamp; },
          "ToF timestamp in seconds on the rig's clock (NaN if unknown).")
      .def_property_readonly(
          "camera_names", [](const FrameData& d) { return d.camera_names; }, "The rig's colour cameras, in order.")
      .def_property_readonly(
          "mixed_policy", [](const FrameData& d) { return std::string(toString(d.fused.mixed_policy)); },
          "What fusion did with mixed pixels: 'keep', 'uncolour' or 'drop' (drop: NaN xyz in the PCDs).")
      .def_property_readonly(
          "xyz",
          [](py::object self) {
            const FrameData& d = self.cast<const FrameData&>();
            return planarView(d.x(), static_cast<std::ptrdiff_t>(d.size()) * 4, d.height, d.width, 3, self);
          },
          "(H, W, 3) float32 points, a view of the frame's x, y and z planes.")
      .def_property_readonly(
          "rgba", [](py::object self) { const FrameData& d = self.cast<const FrameData&>();
            return gridView(d, d.fused.rgba.data(), self); },
          "(H, W) uint32 colour, 0xAARRGGBB; alpha 255 = coloured, 0 = none (rgb 0).")
      .def_property_readonly(
          "rgb",
          [](py::object self) {
            const FrameData& d = self.cast<const FrameData&>();
            // Little-endian 0xAARRGGBB is the bytes B G R A: R G B is the view from byte 2 backwards.
            const std::uint8_t* bytes = reinterpret_cast<const std::uint8_t*>(d.fused.rgba.data());
            return py::array(py::dtype::of<std::uint8_t>(), {d.height, d.width, 3},
                             {static_cast<py::ssize_t>(d.width) * 4, py::ssize_t{4}, py::ssize_t{-1}}, bytes + 2, self);
          },
          "(H, W, 3) uint8 colour in R G B order (a view into rgba); 0 where the point has no colour.")
      .def_property_readonly(
          "source", [](py::object self) { const FrameData& d = self.cast<const FrameData&>();
            return gridView(d, d.fused.source.data(), self); },
          "(H, W) uint8: 0 = no colour, c + 1 = coloured by camera c.")
      .def_property_readonly(
          "visible", [](py::object self) { const FrameData& d = self.cast<const FrameData&>();
            return gridView(d, d.fused.visible.data(), self); },
          "(H, W) uint8 bit mask of the cameras that see the point.")
      .def_property_readonly(
          "occluded", [](py::object self) { const FrameData& d = self.cast<const FrameData&>();
            return gridView(d, d.fused.occluded.data(), self); },
          "(H, W) uint8 bit mask of the cameras in whose image the point is hidden by a nearer surface.")
      .def_property_readonly(
          "mixed", [](py::object self) { const FrameData& d = self.cast<const FrameData&>();
            return gridView(d, d.fused.mixed.data(), self); },
          "(H, W) uint8: 1 = mixed (flying) pixel.")
      .def_property_readonly(
          "amplitude",
          [](py::object self) -> py::object {
            const FrameData& d = self.cast<const FrameData&>();
            if (!d.has_amplitude) return py::none();
            return gridView(d, d.amplitude.data(), self);
          },
          "(H, W) float32 decoded ToF amplitude (as the fused PCD stores it), or None.")
      .def_property_readonly(
          "confidence",
          [](py::object self) -> py::object {
            const FrameData& d = self.cast<const FrameData&>();
            if (!d.has_confidence) return py::none();
            return gridView(d, d.confidence.data(), self);
          },
          "(H, W) float32 ToF confidence, or None.")
      .def("to_pcd", &toPcd, py::arg("path"), py::arg("kind") = "rgba",
           R"doc(to_pcd(path, kind="rgba")

Writes the frame as a binary PCD, exactly as tricam-grab does: kind "rgba" gives pcl::PointXYZRGBA
(NNNNNN_rgba.pcd), "fused" gives tricam::PointFused with the validity fields (NNNNNN_fused.pcd). Under
mixed="drop" the mixed points get NaN xyz. FileNotFoundError if the directory does not exist.)doc")
      .def("__repr__", [](const FrameData& d) {
        std::size_t coloured = 0;
        for (std::uint8_t s : d.fused.source) coloured += s != 0;
        return "tricam.FusedFrame(" + std::to_string(d.width) + "x" + std::to_string(d.height) + ", index " +
               std::to_string(d.index) + ", " + std::to_string(coloured) + " coloured points)";
      });
}

}  // namespace tricam::python
