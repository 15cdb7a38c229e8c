// tricam — the virtual rig as a device: frame sets rendered on the capture thread.
#include <tricam/devices/device.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include <tricam/sim/virtual_rig.h>

namespace tricam {

namespace {

class VirtualDevice : public Device {
 public:
  VirtualDevice(const std::string& path, const VirtualDeviceOptions& o) : options_(o) {
    try {
      scene_ = sim::Scene::load(path);
    } catch (const std::exception& e) {
      throw DeviceError(std::string("virtual: ") + e.what());
    }
    rig_ = std::make_unique<sim::VirtualRig>(scene_, o.threads);
  }
  ~VirtualDevice() override { stop(); }

  std::string name() const override { return "virtual:" + scene_.name; }
  std::vector<int> streams() const override {
    std::vector<int> s{0};
    for (std::size_t c = 0; c < scene_.rig.cameras.size(); ++c) s.push_back(static_cast<int>(c) + 1);
    return s;
  }
  const Rig* rig() const override { return &scene_.rig; }
  float framesPerSecond() const override { return static_cast<float>(scene_.fps); }
  // Rendering paces itself; when not real time the consumer's pace is taken (no frame is dropped).
  bool blocking() const override { return !options_.realtime; }
  bool sensor() const override { return false; }

  // start() and stop() may be called from different threads (stop() from a grabber callback while the
  // user's thread is still in start()): `control_` serialises them; the capture thread never takes it.
  void start(const DeviceCallbacks& cb) override {
    std::lock_guard<std::mutex> lock(control_);
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    stop_ = false;
    thread_ = startCaptureThread(name(), 0, cb, [this, cb] { run(cb); });
  }
  void stop() noexcept override {
    stop_ = true;
    std::lock_guard<std::mutex> lock(control_);
    if (thread_.joinable()) thread_.join();
  }

 private:
  void run(DeviceCallbacks cb) {
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    sim::FrameSet fs;
    for (int k = 0; !stop_ && (options_.max_frames <= 0 || k < options_.max_frames); ++k) {
      if (options_.realtime) {
        const auto due = t0 + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(k / scene_.fps));
        while (!stop_ && clock::now() < due) std::this_thread::sleep_for(std::chrono::milliseconds(2));
        if (stop_) break;
      }
      for (auto& m : fs.images) m.release();  // fresh images: the previous ones now belong to the consumer
      try {
        rig_->render(k, fs);
      } catch (const std::exception& e) {
        if (cb.error) cb.error(0, std::string("virtual: frame ") + std::to_string(k) + ": " + e.what());
        break;
      }
      auto tof = std::make_shared<TofImage>(static_cast<const TofImage&>(fs.tof));  // the channels, not the scratch
      StreamFrame f;
      f.stream = 0;
      f.sequence = static_cast<std::uint64_t>(k);
      f.timestamp = fs.tof_timestamp;
      f.tof = std::move(tof);
      cb.frame(std::move(f));
      for (std::size_t c = 0; c < fs.images.size() && !stop_; ++c) {
        StreamFrame g;
        g.stream = static_cast<int>(c) + 1;
        g.sequence = static_cast<std::uint64_t>(k);
        g.timestamp = fs.image_timestamps[c];
        g.image = std::make_shared<const cv::Mat>(fs.images[c]);
        cb.frame(std::move(g));
      }
    }
    if (!stop_ && cb.end) cb.end();
  }

  VirtualDeviceOptions options_;
  sim::Scene scene_;
  std::unique_ptr<sim::VirtualRig> rig_;
  std::atomic<bool> stop_{false};
  std::mutex control_;
  std::thread thread_;
};

}  // namespace

std::unique_ptr<Device> makeVirtualDevice(const std::string& scene_path, const VirtualDeviceOptions& options) {
  return std::make_unique<VirtualDevice>(scene_path, options);
}

}  // namespace tricam
