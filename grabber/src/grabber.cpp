// tricam — TricamGrabber (see grabber.h).
#include <tricam/grabber/grabber.h>

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <sstream>

#include <opencv2/core/persistence.hpp>
#include <pcl/exceptions.h>

#include <tricam/cloud/cloud.h>

#include <tricam/core/file_storage.h>

namespace tricam {

namespace {

double nowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool isDirectory(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// Splits "path?a&b=2" into the path and its options.
std::string splitOptions(const std::string& spec, std::vector<std::pair<std::string, std::string>>& opts) {
  const auto q = spec.find('?');
  if (q == std::string::npos) return spec;
  std::stringstream ss(spec.substr(q + 1));
  std::string item;
  while (std::getline(ss, item, '&')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    opts.emplace_back(item.substr(0, eq), eq == std::string::npos ? "1" : item.substr(eq + 1));
  }
  return spec.substr(0, q);
}

bool flag(const std::string& v) { return v != "0" && v != "false" && v != "no"; }

/// True if a YAML file is a virtual-rig scene (it lists objects) rather than a rig configuration.
bool isSceneFile(const std::string& path) {
  try {
    cv::FileStorage fs;
    return detail::openForReading(path, "scene", fs).empty() && !fs["objects"].empty();
  } catch (const cv::Exception&) {
    return false;
  }
}

struct Opened {
  std::vector<std::unique_ptr<Device>> devices;
  Rig rig;
};

Opened openDevices(const std::string& device) {
  Opened o;
  std::vector<std::pair<std::string, std::string>> opts;
  std::string spec = splitOptions(device, opts);
  auto unknown = [&](const std::string& key) {
    throw DeviceError(device + ": unknown option '" + key + "'");
  };
  if (spec.empty() || spec == "virtual" || spec.rfind("virtual:", 0) == 0 ||
      ((endsWith(spec, ".yaml") || endsWith(spec, ".yml")) && isSceneFile(spec))) {
    std::string scene = spec.rfind("virtual:", 0) == 0 ? spec.substr(8) : (spec == "virtual" ? "" : spec);
    if (scene.empty()) scene = defaultScenePath();
    VirtualDeviceOptions vo;
    for (const auto& [k, v] : opts) {
      if (k == "realtime") vo.realtime = flag(v);
      else if (k == "frames") vo.max_frames = std::stoi(v);
      else if (k == "threads") vo.threads = std::stoi(v);
      else unknown(k);
    }
    o.devices.push_back(makeVirtualDevice(scene, vo));
  } else if (spec.rfind("playback:", 0) == 0 || isDirectory(spec)) {
    const std::string dir = spec.rfind("playback:", 0) == 0 ? spec.substr(9) : spec;
    PlaybackOptions po;
    for (const auto& [k, v] : opts) {
      if (k == "realtime") po.realtime = flag(v);
      else if (k == "rate") po.rate = std::stod(v);
      else if (k == "repeat") po.repeat = flag(v);
      else if (k == "trigger") po.trigger = flag(v);
      else if (k == "preload") po.preload = flag(v);
      else unknown(k);
    }
    if (!(po.rate > 0)) throw DeviceError(device + ": rate must be positive");
    o.devices.push_back(makePlaybackDevice(dir, po));
  } else if (endsWith(spec, ".yaml") || endsWith(spec, ".yml")) {
    // A rig configuration: the hardware it names.
    o.rig = Rig::load(spec);
    const HardwareConfig hw = HardwareConfig::load(spec);
    o.devices.push_back(makeSr4000Device(hw.tof, hw, o.rig));
    if (!hw.cameras.empty() && hw.cameras.size() != o.rig.cameras.size())
      throw DeviceError(spec + ": devices.cameras lists " + std::to_string(hw.cameras.size()) + " cameras, the rig has " +
                        std::to_string(o.rig.cameras.size()));
    for (std::size_t c = 0; c < hw.cameras.size(); ++c)
      o.devices.push_back(makeOpenCvCameraDevice(hw.cameras[c], static_cast<int>(c) + 1, hw, o.rig.cameras[c].model));
    return o;
  } else {
    throw DeviceError("'" + device + "': unknown device (expected \"\", virtual[:SCENE.yaml], playback:DIR, a recording "
                      "directory, or a rig YAML file with a devices node)");
  }
  o.rig = *o.devices.front()->rig();
  return o;
}

}  // namespace

namespace {
/// The grabber's errors are pcl::IOException, as PCL's grabbers throw; built without PCL's source location, so
/// that the message names the file or device and nothing of the code.
pcl::IOException ioError(const std::string& what) { return pcl::IOException("[TricamGrabber] " + what); }
}  // namespace

TricamGrabber::TricamGrabber(const std::string& device) : TricamGrabber(device, Options()) {}

TricamGrabber::TricamGrabber(const std::string& device, const Options& options) {
  Opened o;
  try {
    o = openDevices(device);
  } catch (const std::exception& e) {
    throw ioError(e.what());
  }
  init(std::move(o.devices), o.rig, options);
  name_ = device.empty() ? "virtual" : device;
}

TricamGrabber::TricamGrabber(std::vector<std::unique_ptr<Device>> devices, const Rig& rig, const Options& options) {
  init(std::move(devices), rig, options);
}

void TricamGrabber::init(std::vector<std::unique_ptr<Device>> devices, const Rig& rig, const Options& options) {
  devices_ = std::move(devices);
  rig_ = rig;
  options_ = options;
  try {
    rig_.validate("rig");
    fuser_ = std::make_unique<Fuser>(rig_, options_.fusion);
  } catch (const std::exception& e) {
    throw ioError(e.what());
  }
  if (devices_.empty()) throw ioError("no devices");
  stream_device_.assign(rig_.cameras.size() + 1, -1);
  for (std::size_t i = 0; i < devices_.size(); ++i) {
    const auto& d = devices_[i];
    name_ += (name_.empty() ? "" : "+") + d->name();
    blocking_ = blocking_ || d->blocking();
    for (int s : d->streams())
      if (s >= 0 && s < static_cast<int>(stream_device_.size()) && stream_device_[s] < 0) stream_device_[s] = static_cast<int>(i);
  }
  pending_fusion_ = options_.fusion;
  fuser_->allocate(fused_);
  amplitude_.resize(fuser_->size());
  confidence_.resize(fuser_->size());
  stats_.streams.push_back(rig_.tof_name);
  for (const auto& c : rig_.cameras) stats_.streams.push_back(c.name);
  sig_rgba_ = createSignal<sig_cb_fused_cloud>();
  sig_fused_ = createSignal<sig_cb_fused_validity_cloud>();
  sig_depth_ = createSignal<sig_cb_depth_cloud>();
  sig_raw_ = createSignal<sig_cb_frame_set>();
  sig_error_ = createSignal<sig_cb_error>();
}

TricamGrabber::~TricamGrabber() noexcept {
  try {
    stop();
    if (fusion_thread_.joinable()) {
      if (fusion_thread_.get_id() == std::this_thread::get_id()) fusion_thread_.detach();
      else fusion_thread_.join();
    }
    disconnect_all_slots<sig_cb_fused_cloud>();
    disconnect_all_slots<sig_cb_fused_validity_cloud>();
    disconnect_all_slots<sig_cb_depth_cloud>();
    disconnect_all_slots<sig_cb_frame_set>();
    disconnect_all_slots<sig_cb_error>();
  } catch (...) {
  }
}

void TricamGrabber::start() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (running_) return;
  if (fusion_thread_.joinable()) {  // a thread that stopped itself from a callback
    lock.unlock();
    fusion_thread_.join();
    lock.lock();
  }
  sync_ = std::make_unique<Synchronizer>(static_cast<int>(rig_.cameras.size()), options_.sync_tolerance);
  queue_.clear();
  errors_.clear();
  stopping_ = false;
  tof_dead_ = false;
  ended_ = 0;
  const std::size_t streams = rig_.cameras.size() + 1;
  live_.clear();
  for (const auto& d : devices_) live_.push_back(d->sensor() && !d->blocking() && d->framesPerSecond() > 0);
  device_ended_.assign(devices_.size(), false);
  const double now = nowSeconds();
  last_arrival_.assign(streams, now);
  stalled_.assign(streams, false);
  stamp_reported_.assign(streams, -1e300);
  next_stall_check_ = now;
  bad_size_.assign(rig_.cameras.size(), {0, 0});
  no_depth_reported_ = false;
  running_ = true;
  fusion_thread_ = std::thread([this] { run(); });
  lock.unlock();
  try {
    for (std::size_t i = 0; i < devices_.size(); ++i) {
      DeviceCallbacks cb;
      cb.frame = [this](StreamFrame&& f) { onFrame(std::move(f)); };
      cb.error = [this](int s, const std::string& m) { onError(s, m); };
      cb.end = [this, i] { onEnd(i); };
      devices_[i]->start(cb);
    }
  } catch (const std::exception& e) {
    stop();
    throw ioError(e.what());
  }
}

void TricamGrabber::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    running_ = false;
  }
  work_cv_.notify_all();
  space_cv_.notify_all();
  for (auto& d : devices_) d->stop();  // joins the capture threads (never throws)
  if (fusion_thread_.joinable() && fusion_thread_.get_id() != std::this_thread::get_id()) fusion_thread_.join();
  // Called from a callback: the fusion thread ends when the callback returns; start() or the destructor joins it.
}

float TricamGrabber::getFramesPerSecond() const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (fused_times_.size() >= 2)
    return static_cast<float>((fused_times_.size() - 1) / (fused_times_.back() - fused_times_.front()));
  float nominal = 0;
  for (const auto& d : devices_) nominal = std::max(nominal, d->framesPerSecond());
  return nominal;
}

void TricamGrabber::setFusionOptions(const FusionOptions& options) {
  Fuser check(rig_, options);  // validates (throws ConfigError) before anything changes
  std::lock_guard<std::mutex> lock(mutex_);
  pending_fusion_ = options;
  fusion_changed_ = true;
}

FusionOptions TricamGrabber::fusionOptions() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pending_fusion_;
}

bool TricamGrabber::trigger() {
  bool any = false;
  for (auto& d : devices_) any = d->trigger() || any;
  return any;
}

GrabberStats TricamGrabber::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  GrabberStats s = stats_;
  if (sync_) {
    s.frames_in = sync_->received();
    s.dropped = sync_->dropped();
  }
  if (fused_times_.size() >= 2) s.fps = (fused_times_.size() - 1) / (fused_times_.back() - fused_times_.front());
  if (!latencies_.empty()) {
    std::vector<double> l = latencies_;
    std::nth_element(l.begin(), l.begin() + l.size() / 2, l.end());
    s.latency_median_ms = l[l.size() / 2];
    s.latency_max_ms = *std::max_element(latencies_.begin(), latencies_.end());
  }
  return s;
}

// ---------------------------------------------------------------------------------------------------------
// Device threads
// ---------------------------------------------------------------------------------------------------------
std::string TricamGrabber::streamName(int stream) const {
  const std::string n = stream >= 0 && stream < static_cast<int>(stats_.streams.size()) ? stats_.streams[stream]
                                                                                       : std::to_string(stream);
  const int d = stream >= 0 && stream < static_cast<int>(stream_device_.size()) ? stream_device_[stream] : -1;
  return (d >= 0 ? devices_[d]->name() + ": " : std::string()) + "stream " + n;
}

void TricamGrabber::report(const std::string& message) {
  ++stats_.errors;
  errors_.push_back(message);
  work_cv_.notify_one();
}

void TricamGrabber::onFrame(StreamFrame&& f) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!running_ || !sync_) return;
  const int s = f.stream;
  const bool known = s >= 0 && s < static_cast<int>(last_arrival_.size());
  const double now = nowSeconds(), t = f.timestamp, previous = known ? sync_->last(s) : 0;
  if (known) {
    last_arrival_[s] = now;
    stalled_[s] = false;
  }
  std::vector<MatchedSet> ready;
  const Synchronizer::Arrival arrival = sync_->push(std::move(f), now, ready);
  // A device whose clock misbehaves on every frame is reported at most once a second per stream.
  if (arrival != Synchronizer::Arrival::kAccepted && known && now - stamp_reported_[s] >= 1.0) {
    stamp_reported_[s] = now;
    char what[160];
    if (arrival == Synchronizer::Arrival::kRepeated)
      std::snprintf(what, sizeof what, "frame timestamp %.4f s repeats the previous frame's; frame dropped", t);
    else if (arrival == Synchronizer::Arrival::kLate)
      std::snprintf(what, sizeof what, "frame timestamp %.4f s is before the previous frame's %.4f s (out of order); frame dropped",
                    t, previous);
    else
      std::snprintf(what, sizeof what, "frame timestamp jumped back from %.4f s to %.4f s; the stream's clock restarted",
                    previous, t);
    report(streamName(s) + ": " + what);
  }
  enqueue(ready, lock);
}

void TricamGrabber::checkStalls(double now) {
  if (!(options_.stall_timeout > 0) || !sync_) return;
  for (std::size_t i = 0; i < devices_.size(); ++i) {
    if (!live_[i] || device_ended_[i]) continue;
    std::string names;
    for (std::size_t s = 0; s < stream_device_.size(); ++s) {
      if (stream_device_[s] != static_cast<int>(i) || stalled_[s]) continue;
      if (s == 0 ? tof_dead_ : !sync_->alive(static_cast<int>(s))) continue;
      if (now - last_arrival_[s] <= options_.stall_timeout) continue;
      stalled_[s] = true;
      names += (names.empty() ? "" : ", ") + stats_.streams[s];
    }
    if (names.empty()) continue;
    char secs[32];
    std::snprintf(secs, sizeof secs, "%.1f", options_.stall_timeout);
    report(devices_[i]->name() + ": no frame for " + secs + " s on stream " + names + " (stalled)");
  }
}

void TricamGrabber::enqueue(std::vector<MatchedSet>& ready, std::unique_lock<std::mutex>& lock) {
  for (MatchedSet& m : ready) {
    ++stats_.sets;
    if (queue_.size() >= options_.queue) {
      if (blocking_) {
        // Back-pressure: a recording played as fast as possible waits for fusion instead of dropping.
        space_cv_.wait(lock, [&] { return stopping_ || queue_.size() < options_.queue; });
        if (stopping_) return;
      } else {
        queue_.pop_front();
        ++stats_.queue_dropped;
      }
    }
    queue_.push_back(std::move(m));
  }
  if (!ready.empty()) work_cv_.notify_one();
}

void TricamGrabber::onError(int stream, const std::string& message) {
  std::cerr << "[TricamGrabber] " << message << "\n";  // the log
  std::unique_lock<std::mutex> lock(mutex_);
  ++stats_.errors;
  errors_.push_back(message);
  if (stream == 0) {
    tof_dead_ = true;  // without the ToF nothing can be fused: stop cleanly
  } else if (sync_) {
    std::vector<MatchedSet> ready;
    sync_->markDead(stream, nowSeconds(), ready);  // keep fusing with the cameras that are left
    enqueue(ready, lock);
  }
  work_cv_.notify_one();
}

void TricamGrabber::onEnd(std::size_t device) {
  std::unique_lock<std::mutex> lock(mutex_);
  ++ended_;
  device_ended_[device] = true;
  // Its streams deliver no more: without the ToF nothing can be fused; colour streams are no longer waited for.
  std::vector<MatchedSet> ready;
  for (std::size_t s = 0; s < stream_device_.size(); ++s) {
    if (stream_device_[s] != static_cast<int>(device)) continue;
    if (s == 0) tof_dead_ = true;
    else if (sync_) sync_->markDead(static_cast<int>(s), nowSeconds(), ready);
  }
  enqueue(ready, lock);
  work_cv_.notify_one();
}

// ---------------------------------------------------------------------------------------------------------
// Fusion thread
// ---------------------------------------------------------------------------------------------------------
void TricamGrabber::run() {
  for (;;) {
    std::unique_lock<std::mutex> lock(mutex_);
    auto pending = [&] {
      return stopping_ || !queue_.empty() || !errors_.empty() || tof_dead_ || ended_ >= devices_.size();
    };
    // Stalled streams are looked for every 100 ms, busy or idle.
    for (;;) {
      const double now = nowSeconds();
      if (now >= next_stall_check_) {
        checkStalls(now);
        next_stall_check_ = now + 0.1;
      }
      if (pending()) break;
      if (options_.stall_timeout > 0)
        work_cv_.wait_for(lock, std::chrono::duration<double>(next_stall_check_ - now));
      else
        work_cv_.wait(lock);
    }
    if (stopping_) return;
    if (!errors_.empty()) {
      const std::string msg = std::move(errors_.front());
      errors_.pop_front();
      lock.unlock();
      if (sig_error_->num_slots() > 0) (*sig_error_)(msg);
      continue;
    }
    if (queue_.empty()) {  // the ToF is gone or every device ended: stop delivering
      running_ = false;
      return;
    }
    MatchedSet set = std::move(queue_.front());
    queue_.pop_front();
    if (fusion_changed_) {
      fuser_->setOptions(pending_fusion_);
      fusion_changed_ = false;
    }
    lock.unlock();
    space_cv_.notify_one();
    process(set);
  }
}

void TricamGrabber::process(MatchedSet& set) {
  const TofImage& tof = *set.tof.tof;
  const XyzView xyz = tof.xyzView();
  const std::uint64_t index = next_index_++;
  auto fault = [&](const std::string& what) {
    std::lock_guard<std::mutex> lock(mutex_);
    report("frame set " + std::to_string(index) + ": " + what);
  };
  std::vector<ImageView> images(rig_.cameras.size());
  std::vector<int> sizes{tof.width, tof.height};
  for (std::size_t c = 0; c < images.size(); ++c) {
    auto& img = set.images[c].image;
    const CameraModel& m = rig_.cameras[c].model;
    if (img && (img->cols != m.width || img->rows != m.height)) {
      // A camera that changed its resolution: fused without (and kept out of the raw set, which a recording
      // could not play back) until it delivers its calibrated size again; reported once per change.
      if (bad_size_[c] != std::make_pair(img->cols, img->rows)) {
        bad_size_[c] = {img->cols, img->rows};
        fault(streamName(static_cast<int>(c) + 1) + ": image is " + std::to_string(img->cols) + "x" +
              std::to_string(img->rows) + ", the calibration of camera '" + rig_.cameras[c].name + "' expects " +
              std::to_string(m.width) + "x" + std::to_string(m.height) + "; fusing without it until it does");
      }
      img.reset();
    } else if (img) {
      bad_size_[c] = {0, 0};
    }
    if (img) images[c] = imageView(*img);
    sizes.push_back(images[c].data ? images[c].width * 100000 + images[c].height * 10 + images[c].channels : 0);
  }
  {
    // A ToF frame without any usable depth (lens covered, sensor fault) is delivered as it is, and reported
    // when such frames begin.
    std::size_t nan = 0, zero = 0;
    bool valid = false;
    for (std::size_t i = 0; i < tof.z.size() && !valid; ++i) {
      const float z = tof.z[i];
      valid = z > 0.0f && std::isfinite(z);
      nan += std::isnan(z);
      zero += z == 0.0f;
    }
    if (!valid && !no_depth_reported_)
      fault(streamName(0) + ": no valid depth in the ToF frame (" +
            (nan == tof.z.size() ? "every z is NaN" : zero == tof.z.size() ? "every z is 0" : "no z is finite and positive") + ")");
    no_depth_reported_ = !valid;
  }
  if (sizes != last_sizes_) {  // a new input configuration: check it once, not per frame
    try {
      fuser_->checkInputs(xyz, images);
      last_sizes_ = sizes;
    } catch (const std::exception& e) {
      fault(e.what());
      return;
    }
  }
  const bool want_rgba = sig_rgba_->num_slots() > 0, want_fused = sig_fused_->num_slots() > 0;
  const bool want_depth = sig_depth_->num_slots() > 0, want_raw = sig_raw_->num_slots() > 0;
  pcl::PCLHeader header;
  header.stamp = static_cast<std::uint64_t>(std::llround(std::max(0.0, set.tof.timestamp) * 1e6));
  header.seq = static_cast<std::uint32_t>(index);
  header.frame_id = "tricam_tof_optical_frame";
  if (want_rgba || want_fused) {
    TofCues cues;
    if (tof.amplitude.size() == tof.size()) cues.amplitude = tof.amplitude.data();
    if (tof.confidence.size() == tof.size()) cues.confidence = tof.confidence.data();
    fuser_->fuse(xyz, images, fused_, cues);
  }
  bool first = true;
  auto noteLatency = [&] {
    if (!first) return;
    first = false;
    const double ms = (nowSeconds() - set.arrival) * 1e3;
    std::lock_guard<std::mutex> lock(mutex_);
    if (latencies_.size() < 1024) latencies_.push_back(ms);
    else latencies_[latency_next_++ % 1024] = ms;
  };
  if (want_rgba) {
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZRGBA>>();
    toPointCloud(xyz, fused_, *cloud);
    cloud->header = header;
    noteLatency();
    (*sig_rgba_)(cloud);
  }
  if (want_fused) {
    for (std::size_t i = 0; i < tof.size(); ++i) {
      amplitude_[i] = static_cast<float>((tof.amplitude[i] & 0x7FFF) >> 2);
      confidence_[i] = static_cast<float>(tof.confidence[i]);
    }
    auto cloud = std::make_shared<pcl::PointCloud<PointFused>>();
    toPointCloud(xyz, fused_, amplitude_.data(), confidence_.data(), *cloud);
    cloud->header = header;
    noteLatency();
    (*sig_fused_)(cloud);
  }
  if (want_depth) {
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    toPointCloud(xyz, *cloud);
    cloud->header = header;
    noteLatency();
    (*sig_depth_)(cloud);
  }
  if (want_raw) {
    auto raw = std::make_shared<RawFrameSet>();
    raw->index = index;
    raw->tof_timestamp = set.tof.timestamp;
    raw->tof = set.tof.tof;
    for (const auto& im : set.images) {
      raw->images.push_back(im.image);
      raw->image_timestamps.push_back(im.image ? im.timestamp : std::nan(""));
    }
    noteLatency();
    (*sig_raw_)(raw);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  ++stats_.fused;
  fused_times_.push_back(nowSeconds());
  if (fused_times_.size() > 30) fused_times_.pop_front();
}

}  // namespace tricam
