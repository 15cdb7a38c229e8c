// tricam — the rig as a pcl::Grabber: devices → timestamp pairing → fusion → PCL callbacks.
#pragma once
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <pcl/io/grabber.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <tricam/devices/device.h>
#include <tricam/core/fusion.h>
#include <tricam/cloud/point_types.h>
#include <tricam/devices/recording.h>
#include <tricam/devices/synchronizer.h>

namespace tricam {

/// Counters readable at any time (TricamGrabber::stats()).
struct GrabberStats {
  std::vector<std::string> streams;       ///< "tof", then the colour cameras' names
  std::vector<std::uint64_t> frames_in;   ///< per stream
  std::vector<std::uint64_t> dropped;     ///< per stream: late or unpaired
  std::uint64_t sets = 0;                 ///< paired frame sets
  std::uint64_t fused = 0;                ///< frame sets fused and delivered
  std::uint64_t queue_dropped = 0;        ///< sets dropped because fusion fell behind (live devices only)
  std::uint64_t errors = 0;
  double fps = 0;                         ///< fused frames per second over the last 30
  double latency_median_ms = 0;           ///< set complete → first callback, over the last 1024 sets
  double latency_max_ms = 0;
};

struct GrabberOptions {
  FusionOptions fusion;
  double sync_tolerance = 0.010;  ///< seconds between a ToF frame and its colour frames
  std::size_t queue = 4;          ///< paired sets waiting for fusion
  /// Seconds without a frame on a stream of a live sensor (Device::sensor(), neither waiting for the consumer
  /// nor trigger based) before the stream is reported as stalled; 0 = never.
  double stall_timeout = 1.0;
};

/** \brief A pcl::Grabber for one ToF camera and N colour cameras.
 *
 * Device strings:
 * - `""` or `"virtual"`: the virtual rig with the demo scene (scenes/paper_fig7.yaml);
 *   `"virtual:SCENE.yaml"`: another scene (add `?realtime=0` to render as fast as possible, `&frames=N`);
 * - `"playback:DIR"`, or just a recording directory: its frame sets; options after `?`, joined by `&`:
 *   `realtime` (pace by the recorded stamps; `rate=R` scales), `repeat`, `trigger` (one set per trigger()),
 *   `preload` (decode everything into memory first);
 * - a rig YAML file with a `devices` node (see HardwareConfig): the SR4000 and OpenCV colour cameras.
 *
 * Signals (register with registerCallback<Signature>): the fused organized cloud as PointXYZRGBA (alpha 255 =
 * coloured) and as PointFused (validity fields), depth only as PointXYZ, the raw frame set, and errors. Only
 * what has listeners is built. Callbacks run on the grabber's fusion thread, in frame order; stop() may be
 * called from any thread, a callback included, and returns within 1 s. Clouds: width × height of the ToF,
 * header.stamp = the ToF timestamp in µs on the rig's clock, header.seq = frame-set index, header.frame_id =
 * "tricam_tof_optical_frame". */
class TricamGrabber : public pcl::Grabber {
 public:
  using sig_cb_fused_cloud = void(const pcl::PointCloud<pcl::PointXYZRGBA>::ConstPtr&);
  using sig_cb_fused_validity_cloud = void(const pcl::PointCloud<PointFused>::ConstPtr&);
  using sig_cb_depth_cloud = void(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr&);
  using sig_cb_frame_set = void(const RawFrameSet::ConstPtr&);
  using sig_cb_error = void(const std::string&);

  using Options = GrabberOptions;

  /// Throws pcl::IOException naming the device and the reason when it cannot be opened.
  explicit TricamGrabber(const std::string& device = "");
  TricamGrabber(const std::string& device, const Options& options);
  /// A grabber over given devices (the first must deliver stream 0) and a rig calibration.
  TricamGrabber(std::vector<std::unique_ptr<Device>> devices, const Rig& rig, const Options& options = {});
  ~TricamGrabber() noexcept override;

  void start() override;
  void stop() override;
  bool isRunning() const override { return running_; }
  std::string getName() const override { return "TricamGrabber(" + name_ + ")"; }
  float getFramesPerSecond() const override;

  /// Detector and α, compensation policy, which cameras are used; takes effect at the next frame set.
  void setFusionOptions(const FusionOptions& options);
  FusionOptions fusionOptions() const;
  /// Trigger mode (playback with `trigger`): requests the next frame set. False if no device is triggerable.
  bool trigger();
  const Rig& rig() const { return rig_; }
  GrabberStats stats() const;

 private:
  void init(std::vector<std::unique_ptr<Device>> devices, const Rig& rig, const Options& options);
  void onFrame(StreamFrame&& f);
  void onError(int stream, const std::string& message);
  void onEnd(std::size_t device);
  /// Queues a fault for the error signal (mutex_ held).
  void report(const std::string& message);
  void checkStalls(double now);
  std::string streamName(int stream) const;
  void enqueue(std::vector<MatchedSet>& ready, std::unique_lock<std::mutex>& lock);
  void run();
  void process(MatchedSet& set);

  std::string name_;
  Rig rig_;
  Options options_;
  std::vector<std::unique_ptr<Device>> devices_;
  bool blocking_ = false;

  boost::signals2::signal<sig_cb_fused_cloud>* sig_rgba_ = nullptr;
  boost::signals2::signal<sig_cb_fused_validity_cloud>* sig_fused_ = nullptr;
  boost::signals2::signal<sig_cb_depth_cloud>* sig_depth_ = nullptr;
  boost::signals2::signal<sig_cb_frame_set>* sig_raw_ = nullptr;
  boost::signals2::signal<sig_cb_error>* sig_error_ = nullptr;

  // Shared between the device threads, the fusion thread and the user (all under mutex_).
  mutable std::mutex mutex_;
  std::condition_variable work_cv_, space_cv_;
  std::unique_ptr<Synchronizer> sync_;
  std::deque<MatchedSet> queue_;
  std::deque<std::string> errors_;
  std::atomic<bool> running_{false};
  bool stopping_ = false, tof_dead_ = false;
  std::size_t ended_ = 0;
  std::vector<int> stream_device_;       ///< per stream: the device delivering it (−1: none)
  std::vector<bool> live_, device_ended_;  ///< per device: checked for stalls; has ended
  std::vector<double> last_arrival_;     ///< per stream: steady-clock seconds of its last frame (or of start())
  std::vector<bool> stalled_;            ///< per stream: reported stalled, no frame since
  std::vector<double> stamp_reported_;   ///< per stream: when a timestamp fault was last reported
  double next_stall_check_ = 0;
  FusionOptions pending_fusion_;
  bool fusion_changed_ = false;
  GrabberStats stats_;
  std::vector<double> latencies_;  ///< ring of the last 1024 (ms)
  std::size_t latency_next_ = 0;
  std::deque<double> fused_times_;
  std::thread fusion_thread_;
  std::uint64_t next_index_ = 0;

  // Fusion-thread state.
  std::unique_ptr<Fuser> fuser_;
  FusedFrame fused_;
  std::vector<float> amplitude_, confidence_;
  std::vector<int> last_sizes_;
  std::vector<std::pair<int, int>> bad_size_;  ///< per camera: the wrong image size last reported ({0, 0}: none)
  bool no_depth_reported_ = false;
};

}  // namespace tricam
