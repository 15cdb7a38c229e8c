// tricam Python bindings — tricam.Grabber (iterate the fused frames of any device TricamGrabber opens) and
// tricam.Recording (random access to a recording's frame sets).
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>

#include <pcl/exceptions.h>

#include <tricam/grabber/grabber.h>

#include "bind.h"

namespace tricam::python {

namespace {

// ---------------------------------------------------------------------------------------------------------
// Frame sets (raw): views of the decoded TofImage and colour images.
// ---------------------------------------------------------------------------------------------------------
struct FrameSet {
  RawFrameSet::ConstPtr set;
};

py::array tofGrid(const TofImage& t, const std::uint16_t* data, py::handle base) {
  py::array a(py::dtype::of<std::uint16_t>(), {t.height, t.width},
              {static_cast<py::ssize_t>(t.width) * 2, py::ssize_t{2}}, data, base);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

py::object imageArray(const std::shared_ptr<const cv::Mat>& m, py::handle base) {
  if (!m || m->empty()) return py::none();
  const int ch = m->channels();
  std::vector<py::ssize_t> shape{m->rows, m->cols}, strides{static_cast<py::ssize_t>(m->step[0]), ch};
  if (ch > 1) {
    shape.push_back(ch);
    strides.push_back(1);
  }
  py::array a(py::dtype::of<std::uint8_t>(), shape, strides, m->data, base);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

const char* kFrameSetDoc = R"doc(One synchronised frame set as recorded or grabbed: the ToF frame and one image per colour camera.

xyz is an (H, W, 3) float32 copy; the other arrays are read-only views of the decoded data:
    distance, amplitude, confidence (H, W) uint16 in the SR4000's raw encoding;
    images: list of (h, w, 3) uint8 BGR arrays, None where a camera delivered no image.
fuser.fuse(fs.xyz, fs.images, amplitude=fs.amplitude, confidence=fs.confidence) fuses it as the grabber does.)doc";

void bindFrameSet(py::module_& m) {
  py::class_<FrameSet>(m, "FrameSet", kFrameSetDoc)
      .def_property_readonly("index", [](const FrameSet& f) { return f.set->index; }, "Frame-set index.")
      .def_property_readonly(
          "tof_timestamp", [](const FrameSet& f) { return f.set->tof_timestamp; }, "ToF timestamp (seconds).")
      .def_property_readonly(
          "image_timestamps", [](const FrameSet& f) { return f.set->image_timestamps; },
          "Per colour camera, the image's timestamp (NaN where there is no image).")
      .def_property_readonly(
          "range_m", [](const FrameSet& f) { return f.set->tof->range_m; }, "The ToF's unambiguous range (metres).")
      .def_property_readonly(
          "xyz",
          [](const FrameSet& f) {
            // The TofImage keeps x, y and z in separate buffers, which one NumPy array cannot view: a copy.
            const TofImage& t = *f.set->tof;
            py::array_t<float> a({t.height, t.width, 3});
            float* o = a.mutable_data();
            for (std::size_t i = 0; i < t.size(); ++i) {
              o[3 * i] = t.x[i];
              o[3 * i + 1] = t.y[i];
              o[3 * i + 2] = t.z[i];
            }
            return a;
          },
          "(H, W, 3) float32 ToF points (a copy, C-contiguous).")
      .def_property_readonly(
          "distance",
          [](py::object self) {
            const TofImage& t = *self.cast<const FrameSet&>().set->tof;
            return tofGrid(t, t.distance.data(), self);
          },
          "(H, W) uint16 raw radial distance (range_m * raw / 65535; 0 = invalid).")
      .def_property_readonly(
          "amplitude",
          [](py::object self) {
            const TofImage& t = *self.cast<const FrameSet&>().set->tof;
            return tofGrid(t, t.amplitude.data(), self);
          },
          "(H, W) uint16 raw amplitude (value << 2, bit 15 = saturated).")
      .def_property_readonly(
          "confidence",
          [](py::object self) {
            const TofImage& t = *self.cast<const FrameSet&>().set->tof;
            return tofGrid(t, t.confidence.data(), self);
          },
          "(H, W) uint16 confidence (0xFFFF = best).")
      .def_property_readonly(
          "images",
          [](py::object self) {
            py::list l;
            for (const auto& im : self.cast<const FrameSet&>().set->images) l.append(imageArray(im, self));
            return l;
          },
          "Colour images, one per camera (read-only (h, w, 3) uint8 BGR, or None).")
      .def("__repr__", [](const FrameSet& f) {
        return "tricam.FrameSet(index " + std::to_string(f.set->index) + ", " + std::to_string(f.set->tof->width) +
               "x" + std::to_string(f.set->tof->height) + ", " + std::to_string(f.set->images.size()) + " images)";
      });
}

// ---------------------------------------------------------------------------------------------------------
// Recording
// ---------------------------------------------------------------------------------------------------------
struct PyRecording {
  std::unique_ptr<RecordingReader> reader;
};

const char* kRecordingDoc = R"doc(Recording(path, preload=False)

Random access to a recording's frame sets (a directory written by tricam-grab --record; format in
<tricam/devices/recording.h>). len(rec) frame sets; rec[k] decodes frame set k (negative k counts from the
end) into a FrameSet; rec.rig is its calibration. FileNotFoundError if the directory or its rig.yaml is
missing, tricam.Error if it is malformed.)doc";

void bindRecording(py::module_& m) {
  py::class_<PyRecording>(m, "Recording", kRecordingDoc)
      .def(py::init([](const std::string& path, bool preload) {
             requirePath(path, "recording");
             requirePath(path + "/rig.yaml", "recording's rig.yaml");
             requirePath(path + "/index.csv", "recording's index.csv");
             auto r = std::make_unique<PyRecording>();
             py::gil_scoped_release release;
             r->reader = std::make_unique<RecordingReader>(path, preload);
             return r;
           }),
           py::arg("path"), py::arg("preload") = false)
      .def("__len__", [](const PyRecording& r) { return r.reader->frames(); })
      .def(
          "__getitem__",
          [](const PyRecording& r, std::ptrdiff_t k) {
            const auto n = static_cast<std::ptrdiff_t>(r.reader->frames());
            if (k < 0) k += n;
            if (k < 0 || k >= n) throw py::index_error("frame set index out of range (the recording has " +
                                                       std::to_string(n) + ")");
            FrameSet f;
            py::gil_scoped_release release;
            f.set = r.reader->read(static_cast<std::size_t>(k));
            return f;
          },
          py::arg("k"))
      .def_property_readonly("rig", [](const PyRecording& r) { return r.reader->rig(); }, "The recording's rig.")
      .def_property_readonly(
          "path", [](const PyRecording& r) { return r.reader->directory(); }, "The recording's directory.")
      .def_property_readonly(
          "damage", [](const PyRecording& r) { return r.reader->damage(); },
          "Empty, or what was found after the last complete frame set (a recording cut off mid-write).")
      .def(
          "timestamp", [](const PyRecording& r, std::size_t k) { return r.reader->timestamp(k); }, py::arg("k"),
          "timestamp(k) -> float\n\nToF timestamp of frame set k from the index (no decoding).")
      .def("__repr__", [](const PyRecording& r) {
        return "tricam.Recording('" + r.reader->directory() + "', " + std::to_string(r.reader->frames()) +
               " frame sets)";
      });
}

// ---------------------------------------------------------------------------------------------------------
// Grabber
// ---------------------------------------------------------------------------------------------------------
/** The grabber's fused cloud and raw set of one frame, paired on its fusion thread (the PointFused signal
 * fires first, then the raw one, for every frame set), queued for the Python thread. */
struct Delivered {
  pcl::PointCloud<PointFused>::ConstPtr cloud;
  RawFrameSet::ConstPtr raw;
};

class PyGrabber {
 public:
  PyGrabber(const std::string& device, py::object frames, double sync_tolerance, std::size_t queue, py::dict fusion)
      : device_(device) {
    if (!frames.is_none()) {
      limit_ = frames.cast<long long>();
      if (limit_ < 0) throwValueError("frames must be >= 0 or None");
    }
    if (queue < 1) throwValueError("queue must be at least 1");
    capacity_ = queue;
    checkDevicePath(device);
    GrabberOptions o;
    o.sync_tolerance = sync_tolerance;
    o.queue = queue;
    fusion_kwargs_ = fusion;
    {
      py::gil_scoped_release release;
      grabber_ = std::make_unique<TricamGrabber>(device, o);
    }
    FusionOptions f = o.fusion;
    applyFusionOptions(f, grabber_->rig(), fusion, "Grabber");
    grabber_->setFusionOptions(f);
    mixed_policy_ = f.mixed_policy;
    std::function<TricamGrabber::sig_cb_fused_validity_cloud> on_fused =
        [this](const pcl::PointCloud<PointFused>::ConstPtr& c) { pending_ = c; };
    std::function<TricamGrabber::sig_cb_frame_set> on_raw = [this](const RawFrameSet::ConstPtr& s) {
      std::unique_lock<std::mutex> lock(mutex_);
      // Back-pressure: the fusion thread waits while the Python side has not taken the frames yet.
      space_cv_.wait(lock, [&] { return closing_ || queue_.size() < capacity_; });
      if (closing_) return;
      queue_.push_back({pending_, s});
      pending_.reset();
      frame_cv_.notify_one();
    };
    std::function<TricamGrabber::sig_cb_error> on_error = [this](const std::string& msg) {
      std::lock_guard<std::mutex> lock(mutex_);
      errors_.push_back(msg);
    };
    grabber_->registerCallback(on_fused);
    grabber_->registerCallback(on_raw);
    grabber_->registerCallback(on_error);
  }

  ~PyGrabber() { close(); }

  void start() {
    if (started_) return;
    started_ = true;
    py::gil_scoped_release release;
    grabber_->start();
  }

  /// Stops the grabber and drops what is queued; idempotent.
  void close() {
    if (!grabber_) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closing_ = true;
      queue_.clear();
    }
    space_cv_.notify_all();
    frame_cv_.notify_all();
    if (PyGILState_Check()) {
      py::gil_scoped_release release;
      grabber_->stop();
    } else {
      grabber_->stop();
    }
    closed_ = true;
  }

  std::shared_ptr<FrameData> next() {
    if (closed_ || (limit_ >= 0 && delivered_ >= limit_)) {
      close();
      throw py::stop_iteration();
    }
    start();
    Delivered item;
    bool got = false;
    for (;;) {
      {
        py::gil_scoped_release release;
        std::unique_lock<std::mutex> lock(mutex_);
        frame_cv_.wait_for(lock, std::chrono::milliseconds(50),
                           [&] { return !queue_.empty() || closing_ || !grabber_->isRunning(); });
        if (!queue_.empty()) {
          item = std::move(queue_.front());
          queue_.pop_front();
          got = true;
        } else if (closing_ || !grabber_->isRunning()) {
          break;
        }
      }
      if (got) break;
      if (PyErr_CheckSignals() != 0) {  // Ctrl-C while waiting: stop cleanly, then raise KeyboardInterrupt
        close();
        throw py::error_already_set();
      }
    }
    if (!got) {
      close();
      throw py::stop_iteration();
    }
    space_cv_.notify_one();
    ++delivered_;
    return toFrame(item);
  }

  py::list errors() {
    std::lock_guard<std::mutex> lock(mutex_);
    py::list l;
    for (const std::string& e : errors_) l.append(e);
    return l;
  }

  py::dict stats() const {
    const GrabberStats s = grabber_->stats();
    py::dict d;
    d["streams"] = s.streams;
    d["frames_in"] = s.frames_in;
    d["dropped"] = s.dropped;
    d["sets"] = s.sets;
    d["fused"] = s.fused;
    d["queue_dropped"] = s.queue_dropped;
    d["errors"] = s.errors;
    d["fps"] = s.fps;
    d["latency_median_ms"] = s.latency_median_ms;
    d["latency_max_ms"] = s.latency_max_ms;
    return d;
  }

  const Rig& rig() const { return grabber_->rig(); }
  std::string name() const { return grabber_->getName(); }
  bool running() const { return grabber_->isRunning(); }
  long long delivered() const { return delivered_; }
  bool trigger() { return grabber_->trigger(); }

 private:
  /// A device string naming a file or directory (a recording, a scene, a rig file) that does not exist
  /// raises FileNotFoundError here rather than a generic error from the grabber.
  static void checkDevicePath(const std::string& device) {
    const std::string spec = device.substr(0, device.find('?'));
    std::string path = spec, what = "device (recording directory or rig file)";
    if (spec.rfind("playback:", 0) == 0) {
      path = spec.substr(9);
      what = "recording";
    } else if (spec.rfind("virtual:", 0) == 0) {
      path = spec.substr(8);
      what = "scene file";
    } else if (spec == "virtual") {
      path.clear();
    }
    if (!path.empty()) requirePath(path, what);
  }

  /// The frame as a FrameData: xyz from the raw ToF frame (the fused cloud's xyz is NaN for dropped mixed
  /// points), the fused fields from the PointFused cloud, which holds them exactly (small integers in floats).
  std::shared_ptr<FrameData> toFrame(const Delivered& item) const {
    const TofImage& t = *item.raw->tof;
    auto d = std::make_shared<FrameData>();
    d->resize(t.width, t.height, rig().cameras.size());
    for (const ColorCamera& c : rig().cameras) d->camera_names.push_back(c.name);
    d->index = static_cast<std::int64_t>(item.raw->index);
    d->timestamp = item.raw->tof_timestamp;
    const std::size_t n = d->size();
    std::copy(t.x.begin(), t.x.end(), d->x());
    std::copy(t.y.begin(), t.y.end(), d->y());
    std::copy(t.z.begin(), t.z.end(), d->z());
    d->setCues(t.amplitude.size() == n ? t.amplitude.data() : nullptr,
               t.confidence.size() == n ? t.confidence.data() : nullptr);
    d->fused.mixed_policy = mixed_policy_;
    const auto& pts = item.cloud->points;
    for (std::size_t i = 0; i < n && i < pts.size(); ++i) {
      d->fused.rgba[i] = pts[i].rgba;
      d->fused.visible[i] = static_cast<std::uint8_t>(pts[i].visible);
      d->fused.occluded[i] = static_cast<std::uint8_t>(pts[i].occluded);
      d->fused.source[i] = static_cast<std::uint8_t>(pts[i].source);
      d->fused.mixed[i] = static_cast<std::uint8_t>(pts[i].mixed);
    }
    return d;
  }

  std::string device_;
  std::unique_ptr<TricamGrabber> grabber_;
  py::dict fusion_kwargs_;
  MixedPolicy mixed_policy_ = MixedPolicy::kUncolour;
  long long limit_ = -1, delivered_ = 0;
  std::size_t capacity_ = 4;
  bool started_ = false, closed_ = false;
  pcl::PointCloud<PointFused>::ConstPtr pending_;  ///< fusion thread only
  std::mutex mutex_;
  std::condition_variable frame_cv_, space_cv_;
  std::deque<Delivered> queue_;
  std::vector<std::string> errors_;
  bool closing_ = false;
};

const char* kGrabberDoc = R"doc(Grabber(device="", frames=None, sync_tolerance=0.010, queue=4, **fusion_options)

Iterates the fused frames (FusedFrame) of any device tricam::TricamGrabber opens:
    ""  or "virtual"           the virtual rig's demo scene, in real time
    "virtual:SCENE.yaml?realtime=0&frames=N"   another scene, as fast as possible
    "playback:DIR[?realtime&repeat&preload]" or a recording directory
    a rig YAML file with a devices node     the SR4000 and OpenCV colour cameras
frames: stop after this many frames (None = until the device ends). fusion_options: the keyword options
of Fuser (method, alpha, policy, compensate, mixed, cameras, ...).

    for frame in tricam.Grabber("playback:rec", frames=10):
        ...
    with tricam.Grabber("virtual:?realtime=0") as g:
        frame = next(iter(g))

The grabber starts at the first next() and stops when the iteration ends, on break (when the object is
released), on close(), on leaving a with block and on KeyboardInterrupt. A device that cannot be opened
raises tricam.Error (FileNotFoundError for a missing recording or scene file).)doc";

}  // namespace

void bindGrabber(py::module_& m) {
  bindFrameSet(m);
  bindRecording(m);
  py::class_<PyGrabber>(m, "Grabber", kGrabberDoc)
      .def(py::init([](const std::string& device, py::object frames, double sync_tolerance, std::size_t queue,
                       py::kwargs kwargs) {
             try {
               return std::make_unique<PyGrabber>(device, frames, sync_tolerance, queue, kwargs);
             } catch (const ConfigError& e) {
               throwValueError(e.what());
             }
           }),
           py::arg("device") = "", py::kw_only(), py::arg("frames") = py::none(), py::arg("sync_tolerance") = 0.010,
           py::arg("queue") = 4)
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__", &PyGrabber::next, "The next fused frame (StopIteration at the end).")
      .def("__enter__", [](py::object self) { return self; })
      .def(
          "__exit__", [](PyGrabber& g, py::args) { g.close(); return false; }, "Stops the grabber.")
      .def("close", &PyGrabber::close, "close()\n\nStops the grabber (idempotent); iteration then ends.")
      .def("trigger", &PyGrabber::trigger,
           "trigger() -> bool\n\nTrigger mode (playback with ?trigger): requests the next frame set.")
      .def_property_readonly("rig", &PyGrabber::rig, "The rig calibration the device carries (or the rig file's).")
      .def_property_readonly("name", &PyGrabber::name, "The grabber's name, with the device.")
      .def_property_readonly("running", &PyGrabber::running, "True while the grabber delivers frames.")
      .def_property_readonly("frames_delivered", &PyGrabber::delivered, "Frames returned so far.")
      .def_property_readonly("errors", &PyGrabber::errors, "Error messages the grabber reported (per frame set).")
      .def_property_readonly("stats", &PyGrabber::stats,
                             "Counters: streams, frames_in, dropped, sets, fused, queue_dropped, errors, fps, "
                             "latency_median_ms, latency_max_ms.");
}

}  // namespace tricam::python
