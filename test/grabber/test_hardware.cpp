// Hardware devices without hardware: the rig file's `devices` node, the SR4000's clear failures when the camera
// or MESA's library is missing, the libMesaSR binding and capture path against a fake library
// (test/grabber/fake_mesasr.c), and OpenCV cameras played from video files.
#include <dlfcn.h>
#include <stdlib.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <tricam/devices/device.h>

#include "mesa_library.h"

namespace {

using namespace tricam;
using Clock = std::chrono::steady_clock;

const std::string kRigPath = std::string(TRICAM_DATA_DIR) + "/rigs/tricam.yaml";

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The reference rig plus a `devices` node, written to the test's temporary directory.
std::string writeRig(const std::string& name, const std::string& devices) {
  const std::string path = std::string(TRICAM_TEST_TMP) + "/" + name;
  std::ofstream(path) << readFile(kRigPath) << "devices:\n" << devices;
  return path;
}

std::string loadError(const std::string& path) {
  try {
    HardwareConfig::load(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

template <class F>
std::string deviceError(F&& f) {
  try {
    f();
  } catch (const DeviceError& e) {
    return e.what();
  }
  return "(no error)";
}

// --- HardwareConfig ----------------------------------------------------------------------------------------

TEST(HardwareConfig, DefaultsWithoutDevicesNode) {
  const HardwareConfig c = HardwareConfig::load(kRigPath);
  const HardwareConfig d;
  EXPECT_EQ(c.tof, d.tof);
  EXPECT_TRUE(c.cameras.empty());
  EXPECT_EQ(c.modulation_mhz, 30.0);
  EXPECT_EQ(c.integration_time, 30);
  EXPECT_EQ(c.acquire_mode, d.acquire_mode);
  EXPECT_EQ(c.camera_width, 1024);
  EXPECT_EQ(c.camera_height, 768);
  EXPECT_EQ(c.camera_exposure, -1);
}

TEST(HardwareConfig, ParsesEveryField) {
  const std::string path = writeRig("hw_full.yaml",
                                    "   tof: \"sr4000:0x4000002f\"\n"
                                    "   cameras: [ \"v4l2:/dev/video0\", \"camera:1\" ]\n"
                                    "   modulation_mhz: 14.5\n"
                                    "   integration_time: 255\n"
                                    "   acquire_mode: [ \"AM_COR_FIX_PTRN\", \"AM_MEDIAN\", \"AM_CONF_MAP\" ]\n"
                                    "   camera_width: 640\n"
                                    "   camera_height: 480\n"
                                    "   camera_exposure: 120.5\n");
  const HardwareConfig c = HardwareConfig::load(path);
  EXPECT_EQ(c.tof, "sr4000:0x4000002f");
  EXPECT_EQ(c.cameras, (std::vector<std::string>{"v4l2:/dev/video0", "camera:1"}));
  EXPECT_EQ(c.modulation_mhz, 14.5);
  EXPECT_EQ(c.integration_time, 255);
  EXPECT_EQ(c.acquire_mode, (std::vector<std::string>{"AM_COR_FIX_PTRN", "AM_MEDIAN", "AM_CONF_MAP"}));
  EXPECT_EQ(c.camera_width, 640);
  EXPECT_EQ(c.camera_height, 480);
  EXPECT_EQ(c.camera_exposure, 120.5);
}

TEST(HardwareConfig, IntegerModulationAndPartialNode) {
  const HardwareConfig c = HardwareConfig::load(writeRig("hw_partial.yaml", "   modulation_mhz: 15\n"));
  EXPECT_EQ(c.modulation_mhz, 15.0);
  EXPECT_EQ(c.integration_time, 30);  // the rest keeps its defaults
}

TEST(HardwareConfig, EachErrorNamesFileAndField) {
  struct Case {
    const char* devices;
    const char* field;    // after "<file>: "
    const char* message;  // part of the explanation
  };
  const Case cases[] = {
      {"   modulation: 30\n", "devices.modulation", "unknown key"},
      {"   modulation_mhz: 20\n", "devices.modulation_mhz", "expected one of 29, 30, 31, 14.5, 15, 15.5 MHz; got 20"},
      {"   modulation_mhz: \"30\"\n", "devices.modulation_mhz", "expected a number"},
      {"   integration_time: 256\n", "devices.integration_time", "0..255"},
      {"   integration_time: -1\n", "devices.integration_time", "got -1"},
      {"   integration_time: 30.5\n", "devices.integration_time", "expected an integer"},
      {"   acquire_mode: [ \"AM_COR_FIX_PTRN\", \"AM_FAST\" ]\n", "devices.acquire_mode[1]", "unknown flag \"AM_FAST\""},
      {"   acquire_mode: \"AM_COR_FIX_PTRN\"\n", "devices.acquire_mode", "expected a list of strings"},
      {"   cameras: [ \"v4l2:/dev/video0\" ]\n", "devices.cameras", "expected 2 device strings"},
      {"   cameras: [ \"camera:0\", 1 ]\n", "devices.cameras[1]", "expected a non-empty string"},
      {"   tof: 4\n", "devices.tof", "expected a non-empty string, got 4"},
      {"   camera_width: 0\n", "devices.camera_width", "1..16384"},
      {"   camera_height: \"768\"\n", "devices.camera_height", "expected an integer"},
      {"   camera_exposure: [ 1 ]\n", "devices.camera_exposure", "expected a number"},
  };
  int n = 0;
  for (const Case& c : cases) {
    const std::string path = writeRig("hw_bad" + std::to_string(n++) + ".yaml", c.devices);
    const std::string msg = loadError(path);
    EXPECT_EQ(msg.rfind(path + ": " + c.field + ": ", 0), 0u) << c.devices << " → " << msg;
    EXPECT_NE(msg.find(c.message), std::string::npos) << c.devices << " → " << msg;
  }
}

TEST(HardwareConfig, DevicesMustBeAMappingAndTheFileMustExist) {
  const std::string path = std::string(TRICAM_TEST_TMP) + "/hw_scalar.yaml";
  std::ofstream(path) << readFile(kRigPath) << "devices: 3\n";
  EXPECT_NE(loadError(path).find(path + ": devices: expected a mapping"), std::string::npos);
  EXPECT_NE(loadError("/nonexistent/rig.yaml").find("/nonexistent/rig.yaml: cannot open"), std::string::npos);
}

// --- SR4000 --------------------------------------------------------------------------------------------------

/// The fake libMesaSR's test hooks; the device opens the same file, so dlopen shares one instance.
class FakeMesa {
 public:
  FakeMesa() {
    handle_ = dlopen(TRICAM_FAKE_MESASR, RTLD_NOW | RTLD_LOCAL);
    if (!handle_) return;
    set_ = reinterpret_cast<int (*)(const char*, int)>(dlsym(handle_, "fake_mesasr_set"));
    get_ = reinterpret_cast<int (*)(const char*)>(dlsym(handle_, "fake_mesasr_get"));
    set("reset", 0);
  }
  ~FakeMesa() {
    if (handle_) dlclose(handle_);
  }
  bool ok() const { return set_ && get_; }
  void set(const char* key, int v) { set_(key, v); }
  int get(const char* key) const { return get_(key); }

 private:
  void* handle_ = nullptr;
  int (*set_)(const char*, int) = nullptr;
  int (*get_)(const char*) = nullptr;
};

/// Collects what a device reports; waits on a condition variable rather than sleeping.
struct Collector {
  std::mutex m;
  std::condition_variable cv;
  std::vector<StreamFrame> frames;
  std::vector<std::pair<int, std::string>> errors;
  bool ended = false;
  std::function<void(Collector&)> on_frame;  // called with the lock released

  DeviceCallbacks callbacks() {
    DeviceCallbacks cb;
    cb.frame = [this](StreamFrame&& f) {
      {
        std::lock_guard<std::mutex> l(m);
        frames.push_back(std::move(f));
      }
      cv.notify_all();
      if (on_frame) on_frame(*this);
    };
    cb.error = [this](int stream, const std::string& msg) {
      {
        std::lock_guard<std::mutex> l(m);
        errors.emplace_back(stream, msg);
      }
      cv.notify_all();
    };
    cb.end = [this] {
      {
        std::lock_guard<std::mutex> l(m);
        ended = true;
      }
      cv.notify_all();
    };
    return cb;
  }
  template <class Pred>
  bool waitFor(Pred p, double seconds = 10) {
    std::unique_lock<std::mutex> l(m);
    return cv.wait_for(l, std::chrono::duration<double>(seconds), [&] { return p(*this); });
  }
  std::size_t frameCount() {
    std::lock_guard<std::mutex> l(m);
    return frames.size();
  }
};

/// Points the device at the fake library for the scope of a test (the documented diagnostic hook).
struct FakeLibraryEnv {
  explicit FakeLibraryEnv(const char* path = TRICAM_FAKE_MESASR) { setenv("TRICAM_MESASR_LIBRARY", path, 1); }
  ~FakeLibraryEnv() { unsetenv("TRICAM_MESASR_LIBRARY"); }
};

double stopSeconds(Device& d) {
  const auto t0 = Clock::now();
  d.stop();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

TEST(Sr4000Device, AbsentCameraOrLibraryGivesClearError) {
  unsetenv("TRICAM_MESASR_LIBRARY");
  const Rig rig = Rig::load(kRigPath);
  const std::string msg = deviceError([&] { makeSr4000Device("sr4000:0", HardwareConfig(), rig); });
  // Whichever is checked first on this machine: the USB enumeration or the library.
  const bool no_usb = msg.find("sr4000:0: no SR4000 (USB 1ad2:0075) found") != std::string::npos &&
                      msg.find("data/udev/46-tricam-sr4000.rules") != std::string::npos;
  const bool no_libusb = msg.find("cannot initialise libusb") != std::string::npos;
  const bool no_lib = msg.find("libmesasr.so.1") != std::string::npos &&
                      msg.find("libmesasr-dev") != std::string::npos;
  EXPECT_TRUE(no_usb || no_libusb || no_lib) << msg;
}

TEST(Sr4000Device, EthernetWithoutLibraryNamesTheLibrary) {
  unsetenv("TRICAM_MESASR_LIBRARY");
  void* vendor = dlopen("libmesasr.so.1", RTLD_NOW | RTLD_LOCAL);
  if (vendor) {
    dlclose(vendor);
    GTEST_SKIP() << "MESA's libmesasr.so.1 is installed here";
  }
  const std::string msg =
      deviceError([] { makeSr4000Device("sr4000:eth:192.168.1.33", HardwareConfig(), Rig::load(kRigPath)); });
  EXPECT_NE(msg.find("cannot load MESA's libMesaSR (tried libmesasr.so.1, libmesasr.so: libmesasr.so.1:"),
            std::string::npos)
      << msg;  // dlerror's text follows each name
  EXPECT_NE(msg.find("install MESA's libmesasr-dev package"), std::string::npos) << msg;
}

TEST(Sr4000Device, RejectsBadSpecs) {
  FakeLibraryEnv env;
  const Rig rig = Rig::load(kRigPath);
  const std::pair<const char*, const char*> cases[] = {
      {"sr4000:1", "sr4000:1: only index 0"},
      {"sr4000:eth:camera.local", "is not an IPv4 address"},
      {"sr4000:0xZZ", "sr4000:0xZZ: expected a non-zero serial"},
      {"sr4000:0x123456789", "at most 8 hex digits"},
      {"sr4000:usb", "sr4000:usb: cannot parse"},
      {"kinect", "kinect: not an SR4000 device string"},
  };
  for (const auto& c : cases) {
    const std::string& spec = c.first;
    const std::string msg = deviceError([&] { makeSr4000Device(spec, HardwareConfig(), rig); });
    EXPECT_NE(msg.find(c.second), std::string::npos) << spec << " → " << msg;
  }
}

TEST(Sr4000Device, RigOfAnotherSizeIsRejected) {
  FakeLibraryEnv env;
  Rig rig = Rig::load(kRigPath);
  rig.tof.width = 160;
  rig.tof.height = 120;
  const std::string msg = deviceError([&] { makeSr4000Device("sr4000", HardwareConfig(), rig); });
  EXPECT_NE(msg.find("176×144"), std::string::npos) << msg;
  EXPECT_NE(msg.find("160×120"), std::string::npos) << msg;
}

TEST(Sr4000MesaLibrary, BindsTheFakeLibrary) {
  mesa::MesaLibrary lib(TRICAM_FAKE_MESASR);
  EXPECT_EQ(lib.path(), TRICAM_FAKE_MESASR);
  EXPECT_EQ(lib.version(), "1.0.14.706");
  ASSERT_TRUE(lib.OpenUSB && lib.Acquire && lib.CoordTrfFlt && lib.GetImageList && lib.ReadSerial);
  mesa::SRCAM cam = nullptr;
  ASSERT_EQ(lib.OpenUSB(&cam, 0), 1);
  EXPECT_EQ(lib.GetCols(cam), 176u);
  EXPECT_EQ(lib.GetRows(cam), 144u);
  EXPECT_EQ(lib.SetMode(cam, 0x911), 0);
  mesa::ImgEntry* list = nullptr;
  ASSERT_EQ(lib.GetImageList(cam, &list), 3);
  // The packed layout: the third entry sits 2 × 20 bytes in, where the library put it.
  EXPECT_EQ(list[2].imgType, mesa::IT_CONF_MAP);
  EXPECT_EQ(list[2].dataType, mesa::DT_USHORT);
  EXPECT_EQ(list[2].width, 176);
  EXPECT_EQ(list[2].height, 144);
  EXPECT_GT(lib.Acquire(cam), 0);
  EXPECT_EQ(lib.Close(cam), 0);
}

TEST(Sr4000MesaLibrary, MissingSymbolOrFileIsNamed) {
  const std::string missing = deviceError([] { mesa::MesaLibrary lib(TRICAM_FAKE_MESASR_INCOMPLETE); });
  EXPECT_NE(missing.find("has no symbol SR_CoordTrfFlt"), std::string::npos) << missing;
  const std::string absent = deviceError([] { mesa::MesaLibrary lib("/nonexistent/libmesasr.so.1"); });
  EXPECT_NE(absent.find("/nonexistent/libmesasr.so.1"), std::string::npos) << absent;
}

TEST(Sr4000Device, CapturesFramesThroughTheFakeLibrary) {
  FakeMesa fake;
  ASSERT_TRUE(fake.ok());
  FakeLibraryEnv env;
  HardwareConfig config;
  config.modulation_mhz = 15;
  config.integration_time = 42;
  config.acquire_mode = {"AM_COR_FIX_PTRN", "AM_CONV_GRAY", "AM_DENOISE_ANF", "AM_CONF_MAP"};
  auto dev = makeSr4000Device("sr4000:0x4000002f", config, Rig::load(kRigPath));
  EXPECT_EQ(dev->name(), "sr4000:0x4000002f");
  EXPECT_EQ(dev->streams(), std::vector<int>{0});
  EXPECT_FLOAT_EQ(dev->framesPerSecond(), 50.f);  // 4 × 4.5 ms < 20 ms: the frame-rate ceiling
  Collector c;
  dev->start(c.callbacks());
  ASSERT_TRUE(c.waitFor([](Collector& s) { return s.frames.size() >= 5; })) << "no frames from the fake library";
  EXPECT_LT(stopSeconds(*dev), 1.0);

  // What reached the library: serial, modulation enum, register, the OR of the flags, a bounded timeout.
  EXPECT_EQ(static_cast<unsigned>(fake.get("serial")), 0x4000002fu);
  EXPECT_EQ(fake.get("modulation"), mesa::MF_15MHz);
  EXPECT_EQ(fake.get("integration_time"), 42);
  EXPECT_EQ(fake.get("mode"), 0x01 | 0x10 | 0x800 | 0x100);
  EXPECT_GT(fake.get("timeout"), 0);
  EXPECT_LE(fake.get("timeout"), 1000);
  EXPECT_GE(fake.get("device_string_buflen"), 64);
  EXPECT_EQ(fake.get("opened"), 1);
  EXPECT_EQ(fake.get("closed"), 1);  // SR_Close on stop

  std::lock_guard<std::mutex> l(c.m);
  ASSERT_TRUE(c.errors.empty()) << c.errors[0].second;
  for (std::size_t k = 0; k < c.frames.size(); ++k) {
    const StreamFrame& f = c.frames[k];
    EXPECT_EQ(f.stream, 0);
    EXPECT_EQ(f.sequence, k);
    if (k) {
      EXPECT_GT(f.timestamp, c.frames[k - 1].timestamp);
    }
    ASSERT_TRUE(f.tof);
    const TofImage& t = *f.tof;
    ASSERT_EQ(t.width, 176);
    ASSERT_EQ(t.height, 144);
    ASSERT_EQ(t.x.size(), t.size());
    ASSERT_EQ(t.confidence.size(), t.size());
    EXPECT_EQ(t.range_m, 10.0);
    // Frame k + 1 of the fake: d = 1 m + 5 mm · c + 1 mm · k. Non-zero data proves the image list was re-read
    // after SR_SetMode (the fake's pre-SetMode buffers stay zero).
    const int r = 100, col = 150, i = r * 176 + col;
    const double d = 1.0 + 0.005 * col + 0.001 * static_cast<double>(k);
    EXPECT_NEAR(t.distance[i] * t.range_m / 65535.0, d, 2e-3);
    EXPECT_EQ(t.distance[i] & 3, 0);
    EXPECT_EQ(t.amplitude[i], (1000 + r) << 2);
    EXPECT_EQ(t.confidence[i], 0xFFFF - r);
    // Optical frame: right of and below the centre are +x and +y (the SR frame has them negative).
    EXPECT_NEAR(t.z[i], d, 1e-5);
    EXPECT_NEAR(t.x[i], (col - 88) / 250.0 * d, 1e-5);
    EXPECT_NEAR(t.y[i], (r - 72) / 250.0 * d, 1e-5);
    EXPECT_GT(t.x[i], 0);
    EXPECT_GT(t.y[i], 0);
    // Invalid (0) and saturated (≥ 0xFFF8) distances have no point.
    EXPECT_EQ(t.distance[0], 0);
    EXPECT_TRUE(std::isnan(t.x[0]) && std::isnan(t.y[0]) && std::isnan(t.z[0]));
    EXPECT_EQ(t.distance[1], 0xFFF8);
    EXPECT_TRUE(std::isnan(t.z[1]));
    EXPECT_FALSE(std::isnan(t.z[2]));
  }
}

TEST(Sr4000Device, WithoutConfidenceMapEveryPixelIsConfident) {
  FakeMesa fake;
  ASSERT_TRUE(fake.ok());
  FakeLibraryEnv env;
  HardwareConfig config;
  config.acquire_mode = {"AM_COR_FIX_PTRN"};
  auto dev = makeSr4000Device("sr4000", config, Rig::load(kRigPath));
  Collector c;
  dev->start(c.callbacks());
  ASSERT_TRUE(c.waitFor([](Collector& s) { return !s.frames.empty(); }));
  dev->stop();
  EXPECT_EQ(fake.get("mode"), 0x01);
  std::lock_guard<std::mutex> l(c.m);
  const TofImage& t = *c.frames[0].tof;
  EXPECT_EQ(t.range_m, 5.0);
  EXPECT_EQ(t.confidence, AlignedVector<std::uint16_t>(t.size(), 0xFFFF));
}

TEST(Sr4000Device, AcquireFailuresReportTheStreamDead) {
  FakeMesa fake;
  ASSERT_TRUE(fake.ok());
  FakeLibraryEnv env;
  auto dev = makeSr4000Device("sr4000:0", HardwareConfig(), Rig::load(kRigPath));
  fake.set("fail_after", 3);
  Collector c;
  dev->start(c.callbacks());
  ASSERT_TRUE(c.waitFor([](Collector& s) { return !s.errors.empty(); }));
  EXPECT_LT(stopSeconds(*dev), 1.0);
  std::lock_guard<std::mutex> l(c.m);
  EXPECT_EQ(c.frames.size(), 3u);
  ASSERT_EQ(c.errors.size(), 1u);
  EXPECT_EQ(c.errors[0].first, 0);
  EXPECT_NE(c.errors[0].second.find("sr4000:0: SR_Acquire failed 3 times in a row (last returned -1)"),
            std::string::npos)
      << c.errors[0].second;
  EXPECT_NE(c.errors[0].second.find("the ToF stream is dead"), std::string::npos);
  EXPECT_NE(c.errors[0].second.find("fake SR4000"), std::string::npos);  // the device string, for the log
}

TEST(Sr4000Device, OpenAndSizeFailuresAtStart) {
  FakeMesa fake;
  ASSERT_TRUE(fake.ok());
  FakeLibraryEnv env;
  const Rig rig = Rig::load(kRigPath);
  {
    auto dev = makeSr4000Device("sr4000:0", HardwareConfig(), rig);
    fake.set("no_camera", 1);
    const std::string msg = deviceError([&] { dev->start(Collector().callbacks()); });
    EXPECT_NE(msg.find("sr4000:0: SR_OpenUSB(serial 0x0) found no camera (returned 0)"), std::string::npos) << msg;
    fake.set("no_camera", 0);
  }
  {
    auto dev = makeSr4000Device("sr4000:eth:192.168.1.33", HardwareConfig(), rig);
    fake.set("cols", 160);
    const std::string msg = deviceError([&] { dev->start(Collector().callbacks()); });
    EXPECT_NE(msg.find("the camera delivers 160×144 frames but the rig's ToF model is 176×144"), std::string::npos)
        << msg;
    EXPECT_EQ(fake.get("opened"), fake.get("closed"));  // closed again after the failed configuration
  }
}

TEST(Sr4000Device, StopFromCallbackThenRestart) {
  FakeMesa fake;
  ASSERT_TRUE(fake.ok());
  FakeLibraryEnv env;
  auto dev = makeSr4000Device("sr4000", HardwareConfig(), Rig::load(kRigPath));
  Device* raw = dev.get();
  Collector c;
  c.on_frame = [raw](Collector&) { raw->stop(); };  // from the capture thread: must not deadlock
  dev->start(c.callbacks());
  ASSERT_TRUE(c.waitFor([](Collector& s) { return !s.frames.empty(); }));
  EXPECT_LT(stopSeconds(*dev), 1.0);
  EXPECT_EQ(c.frameCount(), 1u);
  Collector again;
  dev->start(again.callbacks());  // reopens the camera
  ASSERT_TRUE(again.waitFor([](Collector& s) { return s.frames.size() >= 2; }));
  dev->stop();
  dev->stop();  // idempotent
  EXPECT_EQ(fake.get("opened"), 2);
  EXPECT_EQ(fake.get("closed"), 2);
}

// --- OpenCV cameras ------------------------------------------------------------------------------------------

/// A short MJPG AVI whose frame k is filled with grey level 20 · k.
std::string writeVideo(const std::string& name, int w, int h, int frames, double fps) {
  const std::string path = std::string(TRICAM_TEST_TMP) + "/" + name;
  cv::VideoWriter out(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, cv::Size(w, h));
  if (!out.isOpened()) return {};
  for (int k = 0; k < frames; ++k) out.write(cv::Mat(h, w, CV_8UC3, cv::Scalar::all(20 * k)));
  return path;
}

TEST(OpenCvCamera, MissingDeviceFailsClearly) {
  const CameraModel model = Rig::load(kRigPath).cameras[0].model;
  const std::string msg = deviceError([&] { makeOpenCvCameraDevice("v4l2:/dev/video99", 1, HardwareConfig(), model); });
  EXPECT_EQ(msg, "v4l2:/dev/video99: cannot open the camera (no such device)");
  const std::string file = deviceError([&] { makeOpenCvCameraDevice("/nonexistent/left.avi", 1, HardwareConfig(), model); });
  EXPECT_NE(file.find("/nonexistent/left.avi: cannot open the camera (no such file"), std::string::npos) << file;
  EXPECT_NE(deviceError([&] { makeOpenCvCameraDevice("camera:x", 1, HardwareConfig(), model); })
                .find("camera:x: expected a camera index"),
            std::string::npos);
  EXPECT_NE(deviceError([&] { makeOpenCvCameraDevice("v4l2:", 1, HardwareConfig(), model); })
                .find("v4l2:: expected a device path"),
            std::string::npos);
}

TEST(OpenCvCamera, VideoFilePlaysAsACamera) {
  const Rig rig = Rig::load(kRigPath);
  const CameraModel& model = rig.cameras[1].model;
  const int n = 8;
  const double fps = 25;
  const std::string path = writeVideo("camera_ok.avi", model.width, model.height, n, fps);
  ASSERT_FALSE(path.empty()) << "cv::VideoWriter cannot write MJPG AVI here";
  auto dev = makeOpenCvCameraDevice(path, 2, HardwareConfig(), model);
  EXPECT_EQ(dev->name(), path);
  EXPECT_EQ(dev->streams(), std::vector<int>{2});
  EXPECT_NEAR(dev->framesPerSecond(), fps, 1e-3);
  Collector c;
  dev->start(c.callbacks());
  ASSERT_TRUE(c.waitFor([](Collector& s) { return s.ended; })) << "the file did not end";
  EXPECT_LT(stopSeconds(*dev), 1.0);
  std::lock_guard<std::mutex> l(c.m);
  EXPECT_TRUE(c.errors.empty());
  ASSERT_EQ(c.frames.size(), static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const StreamFrame& f = c.frames[k];
    EXPECT_EQ(f.stream, 2);
    EXPECT_EQ(f.sequence, static_cast<std::uint64_t>(k));
    ASSERT_TRUE(f.image);
    EXPECT_EQ(f.image->type(), CV_8UC3);
    EXPECT_EQ(f.image->cols, model.width);
    EXPECT_EQ(f.image->rows, model.height);
    EXPECT_NEAR(cv::mean(*f.image)[0], 20.0 * k, 3.0);  // MJPG is lossy, a flat grey nearly not
    // Played in real time: consecutive stamps one frame period apart.
    if (k) {
      EXPECT_NEAR(f.timestamp - c.frames[k - 1].timestamp, 1.0 / fps, 0.25 / fps);
    }
  }
  // On the steady clock, so it pairs with the other devices' stamps.
  const double now = std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
  EXPECT_NEAR(c.frames.back().timestamp, now, 2.0);
}

TEST(OpenCvCamera, StopMidStreamAndPlayAgain) {
  const CameraModel model = Rig::load(kRigPath).cameras[0].model;
  const std::string path = writeVideo("camera_long.avi", model.width, model.height, 50, 10);
  ASSERT_FALSE(path.empty());
  auto dev = makeOpenCvCameraDevice(path, 1, HardwareConfig(), model);
  Collector c;
  dev->start(c.callbacks());
  ASSERT_TRUE(c.waitFor([](Collector& s) { return s.frames.size() >= 2; }));
  EXPECT_LT(stopSeconds(*dev), 1.0);  // interrupts the real-time pacing
  const std::size_t got = c.frameCount();
  EXPECT_LT(got, 50u);
  Collector again;
  dev->start(again.callbacks());  // continues where it stopped
  ASSERT_TRUE(again.waitFor([](Collector& s) { return !s.frames.empty(); }));
  dev->stop();
  std::lock_guard<std::mutex> l(again.m);
  EXPECT_EQ(again.frames[0].sequence, got);  // one count per stream, across runs
  // The file continues too; a frame grabbed while stop() interrupted its pacing may have been dropped.
  const double grey = cv::mean(*again.frames[0].image)[0];
  const auto level = [](std::size_t k) { return std::min(255.0, 20.0 * static_cast<double>(k)); };
  EXPECT_TRUE(std::abs(grey - level(got)) < 3 || std::abs(grey - level(got + 1)) < 3) << grey << " after " << got;
}

TEST(OpenCvCamera, WrongSizeFileIsRejected) {
  const CameraModel model = Rig::load(kRigPath).cameras[0].model;
  const std::string path = writeVideo("camera_small.avi", 320, 240, 3, 10);
  ASSERT_FALSE(path.empty());
  const std::string msg = deviceError([&] { makeOpenCvCameraDevice(path, 1, HardwareConfig(), model); });
  EXPECT_EQ(msg, path + ": delivers 320×240 frames but the rig's camera model expects 1024×768");
}

}  // namespace
