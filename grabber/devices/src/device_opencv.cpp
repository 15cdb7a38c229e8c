// tricam — a colour camera through OpenCV's VideoCapture, as a Device delivering one stream.
//
// Spec forms: "v4l2:/dev/videoN" (the V4L2 backend on that node), "camera:N" (index N, any backend), or anything
// else VideoCapture accepts — a video file (played in real time, as a camera would deliver it) or a GStreamer
// pipeline. The factory opens and configures the capture and checks its size against the rig's camera model;
// start() spawns the capture thread, stop() joins it, and the capture stays open until the device is destroyed.
#include <tricam/core/file_storage.h>
#include <tricam/devices/device.h>

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

namespace tricam {

namespace {

double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string size(int w, int h) { return std::to_string(w) + "×" + std::to_string(h); }

bool isRegularFile(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

/// Why a V4L2 node did not open: the usual causes, so that the message says what to do.
std::string v4l2Reason(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) return "no such device";
  if (!S_ISCHR(st.st_mode)) return "not a character device";
  if (access(path.c_str(), R_OK | W_OK) != 0) return "permission denied; is the user in the 'video' group?";
  return "the V4L2 backend could not open it; is it a capture device, and not in use by another program?";
}

class OpenCvCameraDevice final : public Device {
 public:
  OpenCvCameraDevice(const std::string& spec, int stream, const HardwareConfig& config, const CameraModel& model)
      : name_(spec), stream_(stream), model_(model) {
    openCapture(spec);
    if (!file_) configure(config);
    const int w = static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_WIDTH));
    const int h = static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_HEIGHT));
    if (w != model_.width || h != model_.height)
      throw DeviceError(name_ + ": delivers " + size(w, h) + " frames but the rig's camera model expects " +
                        size(model_.width, model_.height));
    const double fps = cap_.get(cv::CAP_PROP_FPS);
    fps_ = std::isfinite(fps) && fps > 0 && fps < 1000 ? static_cast<float>(fps) : 0.f;
  }

  ~OpenCvCameraDevice() override {
    stop();
    if (capture_.joinable()) capture_.detach();  // destroyed from its own callback: nobody else can join it
  }

  std::string name() const override { return name_; }
  std::vector<int> streams() const override { return {stream_}; }
  float framesPerSecond() const override { return fps_; }

  void start(const DeviceCallbacks& callbacks) override {
    std::lock_guard<std::mutex> lock(control_);
    if (running_) return;
    if (capture_.joinable()) capture_.join();  // left by a stop() from the capture thread
    callbacks_ = callbacks;
    if (file_ && ended_) {  // a finished file plays again from the start
      cap_.set(cv::CAP_PROP_POS_FRAMES, 0);
      file_frame_ = 0;
      last_media_ = -1;
    }
    ended_ = false;
    running_ = true;
    capture_ = startCaptureThread(name(), stream_, callbacks_, [this] { captureLoop(); });
  }

  void stop() noexcept override {
    {
      std::lock_guard<std::mutex> lock(wake_mutex_);
      running_ = false;
    }
    wake_.notify_all();
    if (std::this_thread::get_id() == capture_id_.load()) return;  // from a callback: joined later
    std::lock_guard<std::mutex> lock(control_);
    if (capture_.joinable()) capture_.join();
  }

 private:
  void openCapture(const std::string& spec) {
    std::string reason;
    try {
      if (spec.rfind("v4l2:", 0) == 0) {
        const std::string path = spec.substr(5);
        if (path.empty()) throw DeviceError(spec + ": expected a device path, e.g. v4l2:/dev/video0");
        if (!cap_.open(path, cv::CAP_V4L2)) reason = v4l2Reason(path);
      } else if (spec.rfind("camera:", 0) == 0) {
        const std::string idx = spec.substr(7);
        if (idx.empty() || idx.find_first_not_of("0123456789") != std::string::npos || idx.size() > 4)
          throw DeviceError(spec + ": expected a camera index, e.g. camera:0");
        if (!cap_.open(std::stoi(idx), cv::CAP_ANY)) reason = "no camera with index " + idx + " could be opened";
      } else {
        file_ = isRegularFile(spec);
        if (!cap_.open(spec, cv::CAP_ANY))
          reason = file_ ? "no OpenCV backend can decode this video file"
                         : "no such file, and no OpenCV backend accepts it as a pipeline";
      }
    } catch (const cv::Exception& e) {
      reason = detail::errorText(e);
    }
    if (!reason.empty()) throw DeviceError(spec + ": cannot open the camera (" + reason + ")");
    backend_ = cap_.getBackendName();
  }

  void configure(const HardwareConfig& config) {
    cap_.set(cv::CAP_PROP_FRAME_WIDTH, config.camera_width);
    cap_.set(cv::CAP_PROP_FRAME_HEIGHT, config.camera_height);
    // V4L2_CID_EXPOSURE_AUTO: 1 = manual, 3 = aperture priority (automatic); OpenCV's V4L2 backend passes the
    // value through. Other backends interpret it their own way, hence no error for automatic mode.
    if (config.camera_exposure == -1) {
      cap_.set(cv::CAP_PROP_AUTO_EXPOSURE, 3);
    } else {
      cap_.set(cv::CAP_PROP_AUTO_EXPOSURE, 1);
      // An explicit exposure the camera refuses would otherwise go unnoticed in every image.
      if (!cap_.set(cv::CAP_PROP_EXPOSURE, config.camera_exposure))
        throw DeviceError(name_ + ": the camera (" + backend_ + ") refuses exposure " +
                          std::to_string(config.camera_exposure) + "; use camera_exposure: -1 for automatic");
    }
  }

  /// Seconds on the rig clock (steady clock) for the frame just grabbed between t0 and t1.
  double timestamp(double t0, double t1, bool first_of_run) {
    const double pos = cap_.get(cv::CAP_PROP_POS_MSEC) / 1000.0;
    if (!file_) {
      // V4L2 stamps buffers with CLOCK_MONOTONIC, which is the steady clock on Linux: the capture time itself.
      // Other backends report other clocks (or 0): then the grab time is the best estimate.
      if (std::isfinite(pos) && pos > 0 && std::abs(pos - t1) < 1.0) return pos;
      return 0.5 * (t0 + t1);
    }
    // A file: media time, mapped onto the steady clock at the first frame of each run. POS_MSEC when it
    // advances, else the frame's index in the file over the nominal rate.
    double media;
    if (std::isfinite(pos) && pos > last_media_)
      media = pos;
    else if (fps_ > 0)
      media = static_cast<double>(file_frame_ - 1) / fps_;
    else
      return 0.5 * (t0 + t1);
    if (first_of_run) origin_ = t1 - media;
    last_media_ = media;
    return std::max(origin_ + media, last_stamp_ + 1e-6);  // strictly increasing even if media time stalls
  }

  /// Waits until `t` (steady seconds) or stop(); false when stopped.
  bool sleepUntil(double t) {
    std::unique_lock<std::mutex> lock(wake_mutex_);
    const auto deadline = std::chrono::steady_clock::time_point(
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(t)));
    wake_.wait_until(lock, deadline, [this] { return !running_; });
    return running_;
  }

  /// The frame as CV_8UC3 BGR (VideoCapture converts to BGR by default; grey or BGRA sources are expanded).
  static bool toBgr(const cv::Mat& in, cv::Mat& out) {
    if (in.type() == CV_8UC3) {
      out = in.clone();  // the capture reuses its buffer for the next frame
    } else if (in.type() == CV_8UC1) {
      cv::merge(std::vector<cv::Mat>{in, in, in}, out);
    } else if (in.type() == CV_8UC4) {
      out.create(in.size(), CV_8UC3);
      const int from_to[] = {0, 0, 1, 1, 2, 2};
      cv::mixChannels(&in, 1, &out, 1, from_to, 3);
    } else {
      return false;
    }
    return true;
  }

  void fail(const std::string& what) {
    if (callbacks_.error) callbacks_.error(stream_, name_ + ": " + what + "; the stream is dead");
  }

  void captureLoop() {
    capture_id_ = std::this_thread::get_id();
    for (bool first = true; running_; first = false) {
      const double t0 = steadySeconds();
      const bool grabbed = cap_.grab();
      const double t1 = steadySeconds();
      if (!running_) break;
      cv::Mat raw;
      if (!grabbed || !cap_.retrieve(raw) || raw.empty()) {
        ended_ = true;
        if (file_) {
          if (callbacks_.end) callbacks_.end();
        } else {
          fail("cannot read a frame (the camera stopped delivering)");
        }
        break;
      }
      ++file_frame_;
      if (raw.cols != model_.width || raw.rows != model_.height) {
        fail("delivered a " + size(raw.cols, raw.rows) + " frame, expected " + size(model_.width, model_.height));
        break;
      }
      auto image = std::make_shared<cv::Mat>();
      if (!toBgr(raw, *image)) {
        fail("delivered frames of OpenCV type " + std::to_string(raw.type()) + ", expected 8-bit BGR or grey");
        break;
      }
      StreamFrame f;
      f.stream = stream_;
      f.timestamp = timestamp(t0, t1, first);
      last_stamp_ = f.timestamp;
      f.image = std::move(image);
      // A file is paced like the camera it stands in for; a frame a stop() interrupts is dropped.
      if (file_ && !sleepUntil(f.timestamp)) break;
      if (!running_) break;
      f.sequence = sequence_++;
      if (callbacks_.frame) callbacks_.frame(std::move(f));
    }
    capture_id_ = std::thread::id();
  }

  const std::string name_;
  const int stream_;
  const CameraModel model_;
  cv::VideoCapture cap_;
  std::string backend_;
  bool file_ = false;
  float fps_ = 0;

  std::mutex control_;  // serialises start/stop; never taken by the capture thread
  DeviceCallbacks callbacks_;
  std::thread capture_;
  std::atomic<std::thread::id> capture_id_{};
  std::atomic<bool> running_{false}, ended_{false};
  std::mutex wake_mutex_;
  std::condition_variable wake_;
  // Capture-thread state (threads of successive runs are joined in between): the sequence continues across
  // runs; media-time mapping for files.
  std::uint64_t sequence_ = 0, file_frame_ = 0;
  double origin_ = 0, last_media_ = -1, last_stamp_ = -1;
};

}  // namespace

std::unique_ptr<Device> makeOpenCvCameraDevice(const std::string& spec, int stream, const HardwareConfig& config,
                                               const CameraModel& model) {
  return std::make_unique<OpenCvCameraDevice>(spec, stream, config, model);
}

}  // namespace tricam
