// tricam — the MESA SwissRanger SR4000 as a Device (stream 0).
//
// Three layers: libusb finds the camera and watches for it being unplugged (it is the only part that works
// without MESA's software); MesaLibrary binds libMesaSR, loaded with dlopen so that tricam builds and runs
// without the proprietary SDK; Sr4000Device opens, configures and reads the camera through that binding.
//
// Life cycle: the factory checks what can be checked without taking the camera — the spec, the rig's ToF size,
// the USB enumeration and the library with all its symbols — so a missing camera or library fails at once with
// a clear DeviceError. start() opens and configures the camera (SR_OpenUSB/SR_OpenETH …) and spawns the
// capture thread (and the libusb event thread); stop() joins them and calls SR_Close, so start/stop cycles
// reopen the camera.
//
// Test and diagnostic hook: when the environment variable TRICAM_MESASR_LIBRARY names a file, that library is
// opened instead of libmesasr.so.1 and the USB enumeration and hot-plug watch are skipped (the tests point it
// at test/grabber/fake_mesasr.c's library; it also lets one try another libMesaSR build without installing it).
#include <tricam/devices/device.h>

#include <arpa/inet.h>
#include <dlfcn.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>

#include <libusb.h>

#include "mesa_library.h"

namespace tricam {
namespace mesa {

int acquireFlag(const std::string& name) {
  for (const auto& f : kAcquireFlags)
    if (name == f.name) return f.value;
  return -1;
}

std::string acquireFlagNames() {
  std::string s;
  for (const auto& f : kAcquireFlags) s += (s.empty() ? "" : ", ") + std::string(f.name);
  return s;
}

const Modulation* findModulation(double mhz) {
  for (const auto& m : kSr4000Modulations)
    if (std::abs(m.mhz - mhz) < 1e-6) return &m;
  return nullptr;
}

namespace {

// Resolves `name` into `fn`; a missing symbol means a libMesaSR build we cannot drive.
template <class Fn>
void resolve(void* handle, const std::string& path, const char* name, Fn& fn, bool required = true) {
  dlerror();
  void* sym = dlsym(handle, name);
  if (!sym && required) {
    const char* err = dlerror();
    throw DeviceError("sr4000: " + path + " has no symbol " + name + " (" + (err ? err : "null") +
                      "); it is not a libMesaSR 1.0.14-compatible library");
  }
  fn = reinterpret_cast<Fn>(sym);
}

}  // namespace

MesaLibrary::MesaLibrary(const std::string& path) {
  std::vector<std::string> names;
  if (path.empty())
    names = {"libmesasr.so.1", "libmesasr.so"};
  else
    names = {path};
  std::string errors;
  for (const std::string& n : names) {
    // RTLD_LOCAL: the vendor library drags in libusb-0.1, whose symbols must not interpose on anything else.
    handle_ = dlopen(n.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle_) {
      path_ = n;
      break;
    }
    const char* err = dlerror();
    errors += (errors.empty() ? "" : "; ") + std::string(err ? err : n + ": unknown dlopen error");
  }
  if (!handle_) {
    if (path.empty())
      throw DeviceError("sr4000: cannot load MESA's libMesaSR (tried libmesasr.so.1, libmesasr.so: " + errors +
                        "); install MESA's libmesasr-dev package (libmesasr.so.1.0.14), which provides it");
    throw DeviceError("sr4000: cannot load the libMesaSR at " + path + " (" + errors + ")");
  }
  try {
    resolve(handle_, path_, "SR_OpenUSB", OpenUSB);
    resolve(handle_, path_, "SR_OpenETH", OpenETH);
    resolve(handle_, path_, "SR_Close", Close);
    resolve(handle_, path_, "SR_SetMode", SetMode);
    resolve(handle_, path_, "SR_Acquire", Acquire);
    resolve(handle_, path_, "SR_GetRows", GetRows);
    resolve(handle_, path_, "SR_GetCols", GetCols);
    resolve(handle_, path_, "SR_GetImageList", GetImageList);
    resolve(handle_, path_, "SR_SetTimeout", SetTimeout);
    resolve(handle_, path_, "SR_CoordTrfFlt", CoordTrfFlt);
    resolve(handle_, path_, "SR_SetIntegrationTime", SetIntegrationTime);
    resolve(handle_, path_, "SR_SetModulationFrequency", SetModulationFrequency);
    resolve(handle_, path_, "SR_GetDeviceString", GetDeviceString);
    resolve(handle_, path_, "SR_ReadSerial", ReadSerial, false);
    resolve(handle_, path_, "SR_GetVersion", GetVersion, false);
  } catch (...) {
    dlclose(handle_);
    throw;
  }
}

MesaLibrary::~MesaLibrary() {
  if (handle_) dlclose(handle_);
}

std::string MesaLibrary::version() const {
  if (!GetVersion) return {};
  unsigned short v[4] = {0, 0, 0, 0};
  if (GetVersion(v) < 0) return {};
  // The library prints its version as v[3].v[2].v[1].v[0].
  return std::to_string(v[3]) + "." + std::to_string(v[2]) + "." + std::to_string(v[1]) + "." + std::to_string(v[0]);
}

}  // namespace mesa

namespace {

constexpr int kSr4000Cols = 176, kSr4000Rows = 144;
constexpr int kUsbVendorMesa = 0x1ad2, kUsbVendorCsem = 0x0852;
constexpr int kUsbProductSr4000 = 0x0075, kUsbProductSr3000 = 0x0074;
// SR_Acquire blocks until a frame arrives or this timeout passes; it bounds how long stop() waits for the
// capture thread (the longest SR4000 frame, 4 × 25.8 ms integration plus read-out, is far shorter).
constexpr int kAcquireTimeoutMs = 400;
// Consecutive SR_Acquire failures tolerated (a USB hiccup) before the stream is reported dead.
constexpr int kMaxAcquireFailures = 3;
constexpr std::uint16_t kDistanceInvalidFrom = 0xFFF8;

double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string hex(unsigned v, int width = 0) {
  std::ostringstream os;
  os << "0x" << std::hex;
  if (width) os.width(width), os.fill('0');
  os << v;
  return os.str();
}

/// A parsed device string.
struct Sr4000Spec {
  bool ethernet = false;
  unsigned serial = 0;  ///< USB: 0 = the first camera, else the last 8 hex digits of the S/N
  std::string address;  ///< Ethernet: IPv4 address
};

Sr4000Spec parseSpec(const std::string& spec) {
  const std::string usage =
      "expected sr4000, sr4000:0 (first camera), sr4000:0x4000002f (serial) or sr4000:eth:192.168.1.33";
  Sr4000Spec s;
  if (spec == "sr4000") return s;
  if (spec.rfind("sr4000:", 0) != 0) throw DeviceError(spec + ": not an SR4000 device string (" + usage + ")");
  const std::string arg = spec.substr(7);
  if (arg.rfind("eth:", 0) == 0) {
    s.ethernet = true;
    s.address = arg.substr(4);
    in_addr probe{};
    if (inet_pton(AF_INET, s.address.c_str(), &probe) != 1)
      throw DeviceError(spec + ": \"" + s.address + "\" is not an IPv4 address (" + usage + ")");
    return s;
  }
  if (arg == "0") return s;
  if (arg.size() > 2 && (arg.rfind("0x", 0) == 0 || arg.rfind("0X", 0) == 0)) {
    const std::string digits = arg.substr(2);
    if (digits.size() <= 8 && digits.find_first_not_of("0123456789abcdefABCDEF") == std::string::npos) {
      s.serial = static_cast<unsigned>(std::stoul(digits, nullptr, 16));
      if (s.serial != 0) return s;
    }
    throw DeviceError(spec + ": expected a non-zero serial of at most 8 hex digits (the last 8 of the printed S/N, "
                             "00-00-40-00-00-2F → 0x4000002f)");
  }
  if (!arg.empty() && arg.find_first_not_of("0123456789") == std::string::npos)
    // libMesaSR opens "the first camera" or one by serial; it has no notion of the n-th camera.
    throw DeviceError(spec + ": only index 0 (the first camera) is supported; open other cameras by serial, e.g. "
                             "sr4000:0x4000002f");
  throw DeviceError(spec + ": cannot parse \"" + arg + "\" (" + usage + ")");
}

/// A USB device's place on the bus, to recognise it again in a hot-plug event.
struct UsbPort {
  int bus, address;
  bool operator==(const UsbPort& o) const { return bus == o.bus && address == o.address; }
};

/** \brief libusb on a private context: finds SR4000s and reports when one leaves the bus. */
class UsbMonitor {
 public:
  UsbMonitor() {
    const int rc = libusb_init(&ctx_);
    if (rc != 0)
      throw DeviceError(std::string("sr4000: cannot initialise libusb (") + libusb_strerror(rc) +
                        "), so USB cameras cannot be enumerated");
  }
  ~UsbMonitor() {
    stopWatching();
    libusb_exit(ctx_);
  }
  UsbMonitor(const UsbMonitor&) = delete;
  UsbMonitor& operator=(const UsbMonitor&) = delete;

  /// The SR4000s on the bus now; throws DeviceError when there are none (naming an SR3000 if that is what is
  /// connected, since libMesaSR would open it but tricam is built for the SR4000's 176 × 144 sensor).
  std::vector<UsbPort> findSr4000(const std::string& name) {
    libusb_device** list = nullptr;
    const ssize_t n = libusb_get_device_list(ctx_, &list);
    if (n < 0)
      throw DeviceError(name + ": cannot list USB devices (" + libusb_strerror(static_cast<int>(n)) + ")");
    std::vector<UsbPort> sr4000;
    std::string sr3000;
    for (ssize_t i = 0; i < n; ++i) {
      libusb_device_descriptor d{};
      if (libusb_get_device_descriptor(list[i], &d) != 0) continue;
      const UsbPort port{libusb_get_bus_number(list[i]), libusb_get_device_address(list[i])};
      if (d.idVendor == kUsbVendorMesa && d.idProduct == kUsbProductSr4000) sr4000.push_back(port);
      if ((d.idVendor == kUsbVendorMesa || d.idVendor == kUsbVendorCsem) && d.idProduct == kUsbProductSr3000) {
        std::ostringstream os;
        os << std::hex;
        os.width(4), os.fill('0'), os << d.idVendor << ":";
        os.width(4), os << d.idProduct;
        sr3000 = os.str();
      }
    }
    libusb_free_device_list(list, 1);
    if (sr4000.empty() && !sr3000.empty())
      throw DeviceError(name + ": found a SwissRanger SR3000 (USB " + sr3000 +
                        "), which is not supported; tricam needs an SR4000 (USB 1ad2:0075)");
    if (sr4000.empty())
      throw DeviceError(name + ": no SR4000 (USB 1ad2:0075) found; is it plugged in and allowed by the udev rule "
                               "data/udev/46-tricam-sr4000.rules?");
    return sr4000;
  }

  /// Calls `left(port)` from an event thread whenever an SR4000 leaves the bus. Returns false when this libusb
  /// has no hot-plug support (the capture thread then notices the loss through SR_Acquire failures).
  bool watch(std::function<void(const UsbPort&)> left) {
    if (!libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG)) return false;
    left_ = std::move(left);
    if (libusb_hotplug_register_callback(ctx_, LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT, LIBUSB_HOTPLUG_NO_FLAGS,
                                         kUsbVendorMesa, kUsbProductSr4000, LIBUSB_HOTPLUG_MATCH_ANY, &onEvent, this,
                                         &handle_) != LIBUSB_SUCCESS)
      return false;
    watching_ = true;
    events_ = std::thread([this] {
      events_id_ = std::this_thread::get_id();
      // A short timeout so that stopWatching() joins promptly.
      while (watching_) {
        timeval tv{0, 100 * 1000};
        libusb_handle_events_timeout_completed(ctx_, &tv, nullptr);
      }
    });
    return true;
  }

  bool onEventThread() const { return events_id_.load() == std::this_thread::get_id(); }

  void stopWatching() noexcept {
    if (!events_.joinable() && !watching_) return;
    watching_ = false;
    if (events_.joinable()) {
      if (events_.get_id() == std::this_thread::get_id()) return;  // from the callback: joined later
      events_.join();
    }
    libusb_hotplug_deregister_callback(ctx_, handle_);
  }

 private:
  static int LIBUSB_CALL onEvent(libusb_context*, libusb_device* dev, libusb_hotplug_event, void* self) {
    auto* m = static_cast<UsbMonitor*>(self);
    if (m->left_) m->left_(UsbPort{libusb_get_bus_number(dev), libusb_get_device_address(dev)});
    return 0;  // stay registered
  }

  libusb_context* ctx_ = nullptr;
  libusb_hotplug_callback_handle handle_{};
  std::function<void(const UsbPort&)> left_;
  std::atomic<bool> watching_{false};
  std::atomic<std::thread::id> events_id_{};
  std::thread events_;
};

/** \brief The SR4000 device: one capture thread calling SR_Acquire. */
class Sr4000Device final : public Device {
 public:
  Sr4000Device(const std::string& spec, const HardwareConfig& config, const Rig& rig)
      : name_(spec), spec_(parseSpec(spec)), config_(config), width_(rig.tof.width), height_(rig.tof.height) {
    // The sensor is 176 × 144; a rig calibrated for another size cannot describe this camera.
    if (width_ != kSr4000Cols || height_ != kSr4000Rows)
      throw DeviceError(name_ + ": the SR4000 delivers " + size(kSr4000Cols, kSr4000Rows) +
                        " frames but the rig's ToF model is " + size(width_, height_));
    modulation_ = mesa::findModulation(config.modulation_mhz);
    if (!modulation_)
      throw DeviceError(name_ + ": modulation " + std::to_string(config.modulation_mhz) +
                        " MHz is not an SR4000 frequency (29, 30, 31, 14.5, 15, 15.5)");
    if (config.integration_time < 0 || config.integration_time > 255)
      throw DeviceError(name_ + ": integration time register " + std::to_string(config.integration_time) +
                        " is outside 0..255");
    for (const std::string& f : config.acquire_mode) {
      const int v = mesa::acquireFlag(f);
      if (v < 0) throw DeviceError(name_ + ": unknown acquisition-mode flag " + f);
      mode_ |= v;
    }
    const char* override_path = std::getenv("TRICAM_MESASR_LIBRARY");
    const bool overridden = override_path && *override_path;
    if (!spec_.ethernet && !overridden) {
      usb_ = std::make_unique<UsbMonitor>();
      usb_->findSr4000(name_);
    }
    lib_ = std::make_unique<mesa::MesaLibrary>(overridden ? override_path : "");
  }

  ~Sr4000Device() override {
    stop();
    // stop() from the capture thread itself (a callback) leaves the thread for another stop() to join; if the
    // device is destroyed on that very thread, there is nobody left to join it.
    if (capture_.joinable()) capture_.detach();
  }

  std::string name() const override { return name_; }
  std::vector<int> streams() const override { return {0}; }

  void start(const DeviceCallbacks& callbacks) override {
    std::lock_guard<std::mutex> lock(control_);
    if (running_) return;
    finishStop();  // a stop() issued from one of our threads left the threads and the camera for us
    callbacks_ = callbacks;
    if (usb_) ports_ = usb_->findSr4000(name_);  // the ports the hot-plug watch recognises as ours
    open();
    dead_ = false;
    running_ = true;
    if (usb_) usb_->watch([this](const UsbPort& p) { onUnplug(p); });
    capture_ = startCaptureThread(name(), 0, callbacks_, [this] { captureLoop(); });
  }

  void stop() noexcept override {
    running_ = false;
    // From a callback on one of our own threads: joining it here would deadlock. The threads end on their own
    // and the next start(), stop() or the destructor joins them.
    if (std::this_thread::get_id() == capture_id_.load() || (usb_ && usb_->onEventThread())) return;
    std::lock_guard<std::mutex> lock(control_);
    finishStop();
  }

  float framesPerSecond() const override {
    // Nominal, from the timing model T_frame ≈ max(1/50 s, 4 · T_int) (sr4000.md §8.3 step 14, unverified):
    // four phase images per frame, the SR4000's ≈50 fps ceiling.
    const double t_int = 0.3e-3 + 0.1e-3 * config_.integration_time;
    return static_cast<float>(1.0 / std::max(1.0 / 50.0, 4.0 * t_int));
  }

 private:
  static std::string size(int w, int h) { return std::to_string(w) + "×" + std::to_string(h); }

  /// Opens and configures the camera; on any failure closes it again and throws.
  void open() {
    mesa::SRCAM cam = nullptr;
    if (spec_.ethernet) {
      const int rc = lib_->OpenETH(&cam, spec_.address.c_str());
      if (rc <= 0 || !cam)
        throw DeviceError(name_ + ": SR_OpenETH(" + spec_.address + ") failed (returned " + std::to_string(rc) +
                          "); is the camera powered and reachable at that address?");
    } else {
      const int rc = lib_->OpenUSB(&cam, spec_.serial);
      if (rc <= 0 || !cam)
        throw DeviceError(name_ + ": SR_OpenUSB(serial " + hex(spec_.serial) + ") found no camera (returned " +
                          std::to_string(rc) + "); is it plugged in, allowed by the udev rule and not in use?");
    }
    cam_ = cam;
    try {
      configure();
    } catch (...) {
      lib_->Close(cam_);
      cam_ = nullptr;
      throw;
    }
  }

  void configure() {
    char buf[256] = {0};
    // A real buffer and its real length (the ROS driver passed an uninitialised length here).
    if (lib_->GetDeviceString(cam_, buf, static_cast<int>(sizeof buf)) >= 0) {
      buf[sizeof buf - 1] = 0;
      device_string_ = buf;
    }
    const int rows = static_cast<int>(lib_->GetRows(cam_)), cols = static_cast<int>(lib_->GetCols(cam_));
    if (cols != width_ || rows != height_)
      throw DeviceError(name_ + ": the camera delivers " + size(cols, rows) + " frames but the rig's ToF model is " +
                        size(width_, height_));
    lib_->SetTimeout(cam_, kAcquireTimeoutMs);
    // Setters: libMesaSR returns ≥ 0 on success (0, or the bytes written to the camera) and < 0 on failure.
    int rc = lib_->SetModulationFrequency(cam_, modulation_->value);
    if (rc < 0) fail("SR_SetModulationFrequency(" + std::to_string(modulation_->mhz) + " MHz)", rc);
    rc = lib_->SetIntegrationTime(cam_, static_cast<unsigned char>(config_.integration_time));
    if (rc < 0) fail("SR_SetIntegrationTime(" + std::to_string(config_.integration_time) + ")", rc);
    rc = lib_->SetMode(cam_, mode_);
    if (rc < 0) fail("SR_SetMode(" + hex(static_cast<unsigned>(mode_)) + ")", rc);
    findImages();  // after SetMode: the library may have reallocated its buffers
  }

  [[noreturn]] void fail(const std::string& call, int rc) const {
    throw DeviceError(name_ + ": " + call + " failed (returned " + std::to_string(rc) + ")");
  }

  /// Walks the image list by type rather than trusting positions (distance, amplitude, then confidence).
  void findImages() {
    mesa::ImgEntry* list = nullptr;
    const int n = lib_->GetImageList(cam_, &list);
    if (n <= 0 || !list) fail("SR_GetImageList", n);
    distance_ = amplitude_ = confidence_ = nullptr;
    for (int i = 0; i < n; ++i) {
      const mesa::ImgEntry& e = list[i];
      const std::uint16_t** slot = e.imgType == mesa::IT_DISTANCE    ? &distance_
                                   : e.imgType == mesa::IT_AMPLITUDE ? &amplitude_
                                   : e.imgType == mesa::IT_CONF_MAP  ? &confidence_
                                                                     : nullptr;
      if (!slot) continue;
      if (e.dataType != mesa::DT_USHORT || e.width != width_ || e.height != height_ || !e.data)
        throw DeviceError(name_ + ": image " + std::to_string(i) + " (type " + std::to_string(e.imgType) +
                          ") is " + size(e.width, e.height) + " of data type " + std::to_string(e.dataType) +
                          "; expected " + size(width_, height_) + " unsigned short");
      *slot = static_cast<const std::uint16_t*>(e.data);
    }
    if (!distance_ || !amplitude_)
      throw DeviceError(name_ + ": SR_GetImageList has no " + (distance_ ? "amplitude" : "distance") + " image");
    if ((mode_ & mesa::AM_CONF_MAP) && !confidence_)
      throw DeviceError(name_ + ": AM_CONF_MAP is set but SR_GetImageList has no confidence image");
  }

  void captureLoop() {
    capture_id_ = std::this_thread::get_id();
    int failures = 0;
    while (running_) {
      const double t0 = steadySeconds();
      const int rc = lib_->Acquire(cam_);
      const double t1 = steadySeconds();
      if (!running_) break;
      if (rc <= 0) {
        if (++failures < kMaxAcquireFailures) continue;
        reportDead(name_ + ": SR_Acquire failed " + std::to_string(failures) + " times in a row (last returned " +
                   std::to_string(rc) + ")" + (unplug_seen_ ? " after an SR4000 was unplugged" : "") +
                   "; the ToF stream is dead");
        break;
      }
      failures = 0;
      StreamFrame f;
      f.stream = 0;
      f.timestamp = 0.5 * (t0 + t1);  // the exposure lies between the two (as the ROS driver stamps it)
      f.tof = readFrame();
      if (!running_) break;
      f.sequence = sequence_++;  // continues across start/stop: one count per stream
      if (callbacks_.frame) callbacks_.frame(std::move(f));
    }
    capture_id_ = std::thread::id();
  }

  std::shared_ptr<const TofImage> readFrame() {
    auto img = std::make_shared<TofImage>();
    img->width = width_;
    img->height = height_;
    img->range_m = modulation_->range_m;
    const std::size_t n = img->size();
    img->distance.assign(distance_, distance_ + n);
    img->amplitude.assign(amplitude_, amplitude_ + n);
    // Without AM_CONF_MAP there is no confidence: every pixel counts as fully confident.
    if (confidence_)
      img->confidence.assign(confidence_, confidence_ + n);
    else
      img->confidence.assign(n, 0xFFFF);
    img->x.resize(n), img->y.resize(n), img->z.resize(n);
    const int pitch = static_cast<int>(sizeof(float));
    const bool xyz_ok = lib_->CoordTrfFlt(cam_, img->x.data(), img->y.data(), img->z.data(), pitch, pitch, pitch) >= 0;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint16_t d = img->distance[i];
      if (!xyz_ok || d == 0 || d >= kDistanceInvalidFrom) {
        img->x[i] = img->y[i] = img->z[i] = nan;
      } else {
        // SR axes (x left, y up) → optical frame (x right, y down); z stays forward.
        img->x[i] = -img->x[i];
        img->y[i] = -img->y[i];
      }
    }
    return img;
  }

  void onUnplug(const UsbPort& port) {
    if (std::find(ports_.begin(), ports_.end(), port) == ports_.end()) return;  // not one present at start
    unplug_seen_ = true;
    // With one SR4000 on the bus it was ours; with several we cannot tell which one libMesaSR opened, so the
    // capture thread's SR_Acquire failures decide.
    if (ports_.size() == 1) {
      reportDead(name_ + ": the SR4000 was unplugged (USB bus " + std::to_string(port.bus) + ", address " +
                 std::to_string(port.address) + "); the ToF stream is dead");
      running_ = false;
    }
  }

  void reportDead(const std::string& message) {
    if (dead_.exchange(true)) return;  // once, whether the hot-plug watch or the capture thread saw it first
    const std::string full = device_string_.empty() ? message : message + " [" + device_string_ + "]";
    if (callbacks_.error) callbacks_.error(0, full);
  }

  /// Joins the threads and closes the camera; `control_` is held.
  void finishStop() noexcept {
    if (capture_.joinable()) capture_.join();
    if (usb_) usb_->stopWatching();
    if (cam_) {
      lib_->Close(cam_);
      cam_ = nullptr;
    }
    unplug_seen_ = false;
  }

  const std::string name_;
  const Sr4000Spec spec_;
  const HardwareConfig config_;
  const int width_, height_;
  const mesa::Modulation* modulation_ = nullptr;
  int mode_ = 0;
  std::unique_ptr<UsbMonitor> usb_;
  std::unique_ptr<mesa::MesaLibrary> lib_;

  std::mutex control_;  // serialises start/stop; never taken by the capture or event thread
  DeviceCallbacks callbacks_;
  mesa::SRCAM cam_ = nullptr;
  std::string device_string_;
  const std::uint16_t *distance_ = nullptr, *amplitude_ = nullptr, *confidence_ = nullptr;
  std::vector<UsbPort> ports_;
  std::uint64_t sequence_ = 0;  // capture thread only (successive threads are joined in between)
  std::atomic<bool> running_{false}, dead_{false}, unplug_seen_{false};
  std::atomic<std::thread::id> capture_id_{};
  std::thread capture_;
};

}  // namespace

std::unique_ptr<Device> makeSr4000Device(const std::string& spec, const HardwareConfig& config, const Rig& rig) {
  return std::make_unique<Sr4000Device>(spec, config, rig);
}

}  // namespace tricam
