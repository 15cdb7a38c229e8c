// tricam — devices: the sources of ToF and colour frames behind one small interface. The grabber pairs
// their frames by timestamp and fuses them; a device only captures.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

#include <tricam/core/cv_image.h>
#include <tricam/core/mapping.h>
#include <tricam/core/rig.h>
#include <tricam/core/tof_image.h>

namespace tricam {

/** \brief One frame of one stream. Stream 0 is the ToF camera, stream c + 1 colour camera c of the rig. */
struct StreamFrame {
  int stream = 0;
  std::uint64_t sequence = 0;  ///< per stream, counted by the device
  double timestamp = 0;        ///< seconds on the rig's common clock (mid-exposure where known)
  std::shared_ptr<const TofImage> tof;   ///< stream 0
  std::shared_ptr<const cv::Mat> image;  ///< stream > 0: CV_8UC3 BGR
};

/// A device could not be opened, configured or read; the message names the device and what went wrong.
class DeviceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/** \brief What a device reports to. All three may be called from the device's capture thread(s); they
 * must not block for long. */
struct DeviceCallbacks {
  std::function<void(StreamFrame&&)> frame;
  /// A stream failed or stopped delivering (the device keeps the others going if it can).
  std::function<void(int stream, const std::string& message)> error;
  /// The device has no more frames (end of a recording without repeat).
  std::function<void()> end;
};

/** \brief A source of frames for one or more streams. */
class Device {
 public:
  virtual ~Device() = default;
  /// E.g. "virtual:paper_fig7", "playback:/data/rec1", "sr4000:0x4000002f", "v4l2:/dev/video0".
  virtual std::string name() const = 0;
  /// The streams this device delivers (0 = ToF, c + 1 = colour camera c).
  virtual std::vector<int> streams() const = 0;
  /// Starts capturing: spawns the device's thread(s), which call `callbacks`. Throws DeviceError.
  virtual void start(const DeviceCallbacks& callbacks) = 0;
  /// Stops capturing and joins the threads; returns within 1 s; idempotent; never throws.
  virtual void stop() noexcept = 0;
  /// Nominal frame rate (0 = trigger based).
  virtual float framesPerSecond() const = 0;
  /// Trigger mode: delivers the next frame set now. Returns false when the device has no trigger mode.
  virtual bool trigger() { return false; }
  /// The rig calibration the device carries (virtual rig, recording), or null (hardware: from the rig file).
  virtual const Rig* rig() const { return nullptr; }
  /// True when the device waits for the consumer instead of dropping frames (playback as fast as possible):
  /// the grabber then applies back-pressure rather than dropping.
  virtual bool blocking() const { return false; }
  /// True for sensors, whose streams can stall (a cable, a driver): the grabber reports a stream without frames
  /// for GrabberOptions::stall_timeout. The virtual rig and playback produce frames as fast as they render or
  /// decode, so a slow frame there is no fault.
  virtual bool sensor() const { return true; }
};

/** \brief Starts a device's capture thread running `loop`. An exception escaping `loop` would end the process
 * (std::terminate); here it is reported as callbacks.error(stream, "<device>: capture failed: <what>") followed by
 * callbacks.end(): the device delivers no more. Every device starts its threads through this. */
std::thread startCaptureThread(const std::string& device, int stream, const DeviceCallbacks& callbacks,
                               std::function<void()> loop);

/** \brief The rig calibration plus how to reach its hardware: the rig YAML may carry a `devices` node:
 * \code
 * devices:
 *    tof: "sr4000:0"                     # or "sr4000:0x4000002f" (serial), "sr4000:eth:192.168.1.33"
 *    cameras: [ "v4l2:/dev/video0", "v4l2:/dev/video1" ]   # one per rig colour camera, or "camera:0"
 *    modulation_mhz: 30                  # SR4000: 29, 30, 31, 14.5, 15, 15.5
 *    integration_time: 30                # SR4000 register 0..255 (0.3 ms + n · 0.1 ms)
 *    acquire_mode: [ "AM_COR_FIX_PTRN", "AM_CONV_GRAY", "AM_DENOISE_ANF", "AM_CONF_MAP" ]
 *    camera_width: 1024
 *    camera_height: 768
 *    camera_exposure: -1                 # OpenCV CAP_PROP_EXPOSURE; −1 = automatic
 * \endcode */
struct HardwareConfig {
  std::string tof = "sr4000:0";
  std::vector<std::string> cameras;
  double modulation_mhz = 30.0;
  int integration_time = 30;
  std::vector<std::string> acquire_mode{"AM_COR_FIX_PTRN", "AM_CONV_GRAY", "AM_DENOISE_ANF", "AM_CONF_MAP"};
  int camera_width = 1024, camera_height = 768;
  double camera_exposure = -1;
  /// Reads the `devices` node of a rig file (defaults when absent). Throws ConfigError naming file and field.
  static HardwareConfig load(const std::string& rig_path);
};

/** \brief The virtual rig as a device: renders the scene's frame sets (frame k at time k / fps) on its capture
 * thread, all streams hardware-synchronised. `realtime` paces them at the scene's fps (when rendering is
 * faster); `max_frames` > 0 ends after that many (0 = run until stopped). */
struct VirtualDeviceOptions {
  bool realtime = true;
  int max_frames = 0;
  int threads = 2;
};
std::unique_ptr<Device> makeVirtualDevice(const std::string& scene_path, const VirtualDeviceOptions& options = {});

/** \brief Playback of a recording (see recording.h). `realtime` paces by the recorded timestamps (× `rate`),
 * otherwise as fast as the consumer takes them; `trigger` delivers one frame set per Device::trigger();
 * `repeat` starts over at the end; `preload` decodes every frame set into memory when opened. */
struct PlaybackOptions {
  bool realtime = false;
  double rate = 1.0;
  bool trigger = false;
  bool repeat = false;
  bool preload = false;
};
std::unique_ptr<Device> makePlaybackDevice(const std::string& dir, const PlaybackOptions& options = {});

/** \brief Locates a data file shipped with tricam (`scenes/paper_fig7.yaml`, …): $TRICAM_DATA_DIR, then the
 * installed share/tricam, then the source tree's data/. Throws DeviceError naming the places tried. */
std::string findDataFile(const std::string& relative);
/// The default virtual-rig scene (the demo): scenes/paper_fig7.yaml.
std::string defaultScenePath();

/// The SR4000 over USB (libusb enumeration, MESA's libMesaSR loaded with dlopen). Stream 0.
std::unique_ptr<Device> makeSr4000Device(const std::string& spec, const HardwareConfig& config, const Rig& rig);
/// A colour camera through OpenCV's VideoCapture (V4L2 path or index). Delivers stream `stream`.
std::unique_ptr<Device> makeOpenCvCameraDevice(const std::string& spec, int stream, const HardwareConfig& config,
                                               const CameraModel& model);

}  // namespace tricam
