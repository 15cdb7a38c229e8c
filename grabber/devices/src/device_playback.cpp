// tricam — playback of a recording as a device.
#include <tricam/devices/device.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

#include <tricam/devices/recording.h>

namespace tricam {

namespace {

class PlaybackDevice : public Device {
 public:
  PlaybackDevice(const std::string& dir, const PlaybackOptions& o) : options_(o) {
    try {
      reader_ = std::make_unique<RecordingReader>(dir, o.preload);
    } catch (const std::exception& e) {
      throw DeviceError(std::string("playback: ") + e.what());
    }
    if (reader_->frames() == 0)
      throw DeviceError("playback: " + dir + ": the recording has no complete frame set" +
                        (reader_->damage().empty() ? "" : " (" + reader_->damage() + ")"));
    if (reader_->frames() >= 2) {
      const double first = reader_->timestamp(0), last = reader_->timestamp(reader_->frames() - 1);
      period_ = (last - first) / static_cast<double>(reader_->frames() - 1);
      duration_ = last - first + period_;
    }
  }
  ~PlaybackDevice() override { stop(); }

  std::string name() const override { return "playback:" + reader_->directory(); }
  std::vector<int> streams() const override {
    std::vector<int> s{0};
    for (std::size_t c = 0; c < reader_->rig().cameras.size(); ++c) s.push_back(static_cast<int>(c) + 1);
    return s;
  }
  const Rig* rig() const override { return &reader_->rig(); }
  float framesPerSecond() const override {
    if (options_.trigger) return 0.f;
    return period_ > 0 ? static_cast<float>(options_.rate / period_) : 0.f;
  }
  bool blocking() const override { return !options_.realtime; }
  bool sensor() const override { return false; }

  // `control_` serialises start() and stop() across threads; the playback thread never takes it.
  void start(const DeviceCallbacks& cb) override {
    std::lock_guard<std::mutex> control(control_);
    halt();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = false;
      triggers_ = 0;
    }
    thread_ = startCaptureThread(name(), 0, cb, [this, cb] { run(cb); });
  }
  void stop() noexcept override {
    std::lock_guard<std::mutex> control(control_);
    halt();
  }
  void halt() noexcept {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

  bool trigger() override {
    if (!options_.trigger) return false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++triggers_;
    }
    cv_.notify_all();
    return true;
  }

 private:
  void run(DeviceCallbacks cb) {
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    const std::size_t n = reader_->frames();
    const double first = reader_->timestamp(0);
    std::uint64_t seq = 0;
    for (std::uint64_t loop = 0; !stop_; ++loop) {
      for (std::size_t k = 0; k < n && !stop_; ++k, ++seq) {
        if (options_.trigger) {
          std::unique_lock<std::mutex> lock(mutex_);
          cv_.wait(lock, [&] { return stop_ || triggers_ > 0; });
          if (stop_) return;
          --triggers_;
        }
        RawFrameSet::ConstPtr set;
        try {
          set = reader_->read(k);
        } catch (const std::exception& e) {
          if (cb.error) cb.error(0, std::string("playback: ") + e.what() + " (playback stops after frame set " + std::to_string(k) + ")");
          if (cb.end) cb.end();
          return;
        }
        // Repeats continue the clock so that timestamps keep increasing.
        const double offset = static_cast<double>(loop) * duration_;
        if (options_.realtime && !options_.trigger) {
          const double at = (set->tof_timestamp - first + offset) / options_.rate;
          const auto due = t0 + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(at));
          std::unique_lock<std::mutex> lock(mutex_);
          cv_.wait_until(lock, due, [&] { return stop_.load(); });
          if (stop_) return;
        }
        StreamFrame f;
        f.stream = 0;
        f.sequence = seq;
        f.timestamp = set->tof_timestamp + offset;
        f.tof = set->tof;
        cb.frame(std::move(f));
        for (std::size_t c = 0; c < set->images.size(); ++c) {
          if (!set->images[c]) continue;
          StreamFrame g;
          g.stream = static_cast<int>(c) + 1;
          g.sequence = seq;
          g.timestamp = set->image_timestamps[c] + offset;
          g.image = set->images[c];
          cb.frame(std::move(g));
        }
      }
      if (!reader_->damage().empty() && cb.error) cb.error(0, "playback: " + reader_->damage());
      if (!options_.repeat) break;
    }
    if (!stop_ && cb.end) cb.end();
  }

  PlaybackOptions options_;
  std::unique_ptr<RecordingReader> reader_;
  double period_ = 0, duration_ = 0;
  std::mutex mutex_, control_;
  std::condition_variable cv_;
  std::atomic<bool> stop_{false};
  std::uint64_t triggers_ = 0;
  std::thread thread_;
};

}  // namespace

std::unique_ptr<Device> makePlaybackDevice(const std::string& dir, const PlaybackOptions& options) {
  return std::make_unique<PlaybackDevice>(dir, options);
}

}  // namespace tricam
