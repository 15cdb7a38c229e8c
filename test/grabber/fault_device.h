// A test device that misbehaves on request: it stalls, throws from its capture thread, or has its frames edited
// (timestamps, depth, image sizes) before delivery. A wall at 2 m and grey images, paced in real time.
#pragma once
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <tricam/devices/device.h>

namespace tricam {
namespace test {

struct FaultPlan {
  std::string name = "fault";
  std::vector<int> streams{0, 1, 2};  ///< the streams this device delivers
  int sets = 40;
  double period = 0.025;   ///< seconds between frame sets, on the device's clock and in real time
  double clock0 = 100.0;   ///< the device clock at set 0
  int stall_before = -1;   ///< the device pauses before delivering this set …
  double stall_seconds = 0;  ///< … for this long (a stop() ends the pause)
  int throw_before = -1;   ///< the capture loop throws before delivering this set
  /// Edits set k's frames (in delivery order) before they are delivered: stamps, depth, images, extra frames.
  std::function<void(int k, std::vector<StreamFrame>& frames)> edit;
};

class FaultDevice : public Device {
 public:
  FaultDevice(const Rig& rig, FaultPlan plan) : rig_(rig), plan_(std::move(plan)) {
    auto tof = std::make_shared<TofImage>();
    tof->resize(rig.tof.width, rig.tof.height);
    for (int r = 0; r < rig.tof.height; ++r)
      for (int c = 0; c < rig.tof.width; ++c) {
        const std::size_t i = static_cast<std::size_t>(r) * rig.tof.width + c;
        tof->z[i] = 2.f;
        tof->x[i] = static_cast<float>(2.0 * (c - rig.tof.cx) / rig.tof.fx);
        tof->y[i] = static_cast<float>(2.0 * (r - rig.tof.cy) / rig.tof.fy);
        tof->distance[i] = 26000;
      }
    tof_ = tof;
    for (const auto& cam : rig.cameras)
      images_.push_back(std::make_shared<const cv::Mat>(cam.model.height, cam.model.width, CV_8UC3, cv::Scalar(40, 90, 160)));
  }
  ~FaultDevice() override { stop(); }

  std::string name() const override { return plan_.name; }
  std::vector<int> streams() const override { return plan_.streams; }
  float framesPerSecond() const override { return static_cast<float>(1.0 / plan_.period); }
  const Rig* rig() const override { return &rig_; }

  void start(const DeviceCallbacks& cb) override {
    std::lock_guard<std::mutex> control(control_);
    halt();
    stop_ = false;
    thread_ = startCaptureThread(name(), plan_.streams.front(), cb, [this, cb] { run(cb); });
  }
  void stop() noexcept override {
    std::lock_guard<std::mutex> control(control_);
    halt();
  }

  /// The standard frames of set k (before any edit).
  std::vector<StreamFrame> frames(int k) const {
    std::vector<StreamFrame> out;
    for (int s : plan_.streams) {
      StreamFrame f;
      f.stream = s;
      f.sequence = static_cast<std::uint64_t>(k);
      f.timestamp = plan_.clock0 + k * plan_.period;
      if (s == 0) f.tof = tof_;
      else f.image = images_[s - 1];
      out.push_back(std::move(f));
    }
    return out;
  }

 private:
  void halt() noexcept {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  /// Waits until `t`; false if stop() came first.
  bool waitUntil(std::chrono::steady_clock::time_point t) {
    std::unique_lock<std::mutex> lock(mutex_);
    return !cv_.wait_until(lock, t, [&] { return stop_.load(); });
  }

  void run(const DeviceCallbacks& cb) {
    using clock = std::chrono::steady_clock;
    auto due = clock::now();
    for (int k = 0; k < plan_.sets; ++k) {
      if (k == plan_.stall_before) {
        due += std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(plan_.stall_seconds));
      }
      if (!waitUntil(due)) return;
      if (k == plan_.throw_before) throw std::runtime_error("USB transfer failed");
      std::vector<StreamFrame> fs = frames(k);
      if (plan_.edit) plan_.edit(k, fs);
      for (StreamFrame& f : fs) {
        if (stop_) return;
        cb.frame(std::move(f));
      }
      due += std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(plan_.period));
    }
    if (!stop_ && cb.end) cb.end();
  }

  Rig rig_;
  FaultPlan plan_;
  std::shared_ptr<const TofImage> tof_;
  std::vector<std::shared_ptr<const cv::Mat>> images_;
  std::mutex control_, mutex_;
  std::condition_variable cv_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace test
}  // namespace tricam
