// Device faults through the grabber, from a device that misbehaves on request (fault_device.h): a stall, clocks
// that repeat, go back or restart, frames without depth, a camera that changes resolution, a capture thread
// that throws. Each is reported through the error signal, the frames around it are delivered as stated, and
// stop() returns within 1 s.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

#include <tricam/grabber/grabber.h>

#include "fault_device.h"

namespace {

using namespace tricam;
using tricam::test::FaultDevice;
using tricam::test::FaultPlan;
using FusedCloud = pcl::PointCloud<PointFused>;

const std::string kData = TRICAM_DATA_DIR;

const Rig& rig() {
  static const Rig r = Rig::load(kData + "/rigs/tricam.yaml");
  return r;
}

/// The grabber over fault devices, with a queue deep enough that no set is dropped for fusion's pace.
struct FaultRun {
  std::unique_ptr<TricamGrabber> grabber;
  std::mutex m;
  std::vector<FusedCloud::ConstPtr> clouds;
  std::vector<RawFrameSet::ConstPtr> raw;
  std::vector<std::string> errors;
  std::vector<std::size_t> clouds_at_error;  ///< clouds delivered when each error arrived

  explicit FaultRun(std::vector<FaultPlan> plans) {
    std::vector<std::unique_ptr<Device>> devs;
    for (auto& p : plans) devs.push_back(std::make_unique<FaultDevice>(rig(), std::move(p)));
    GrabberOptions o;
    o.queue = 64;
    grabber = std::make_unique<TricamGrabber>(std::move(devs), rig(), o);
    std::function<TricamGrabber::sig_cb_fused_validity_cloud> fc = [this](const FusedCloud::ConstPtr& c) {
      std::lock_guard<std::mutex> l(m);
      clouds.push_back(c);
    };
    grabber->registerCallback(fc);
    std::function<TricamGrabber::sig_cb_frame_set> rc = [this](const RawFrameSet::ConstPtr& s) {
      std::lock_guard<std::mutex> l(m);
      raw.push_back(s);
    };
    grabber->registerCallback(rc);
    std::function<TricamGrabber::sig_cb_error> ec = [this](const std::string& e) {
      std::lock_guard<std::mutex> l(m);
      errors.push_back(e);
      clouds_at_error.push_back(clouds.size());
    };
    grabber->registerCallback(ec);
  }
  std::size_t count() {
    std::lock_guard<std::mutex> l(m);
    return clouds.size();
  }
  /// Starts and waits until the grabber stops by itself (the devices end) or `seconds` pass.
  bool runToEnd(double seconds) {
    grabber->start();
    return waitFor([&] { return !grabber->isRunning(); }, seconds);
  }
  template <class P>
  static bool waitFor(P pred, double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (!pred()) {
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
  }
  /// stop()'s duration in seconds.
  double timedStop() {
    const auto t0 = std::chrono::steady_clock::now();
    grabber->stop();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
};

bool expectOneLine(const std::string& m) { return m.find('\n') == std::string::npos && m.find(".cpp") == std::string::npos; }

/// The cloud's timestamp in seconds (header.stamp is in µs).
double stamp(const FusedCloud& c) { return static_cast<double>(c.header.stamp) * 1e-6; }

int visibleAtCentre(const FusedCloud& c) { return static_cast<int>(c.at(88, 72).visible); }

std::size_t finitePoints(const FusedCloud& c) {
  std::size_t n = 0;
  for (const auto& p : c.points) n += std::isfinite(p.z);
  return n;
}

TEST(GrabberFaults, AStreamThatStallsForTwoSecondsIsReportedAndDeliveryResumes) {
  FaultPlan p;
  p.stall_before = 20;
  p.stall_seconds = 2.0;
  FaultRun r({p});
  ASSERT_TRUE(r.runToEnd(15));
  EXPECT_LT(r.timedStop(), 1.0);
  EXPECT_EQ(r.clouds.size(), 40u) << "every set, before and after the stall";
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0], "fault: no frame for 1.0 s on stream tof, left, right (stalled)");
  EXPECT_LE(r.clouds_at_error[0], 20u) << "reported during the stall, before any set after it";
  EXPECT_TRUE(expectOneLine(r.errors[0]));
}

TEST(GrabberFaults, StopDuringAStallReturnsWithinOneSecond) {
  FaultPlan p;
  p.stall_before = 5;
  p.stall_seconds = 30.0;
  FaultRun r({p});
  r.grabber->start();
  ASSERT_TRUE(FaultRun::waitFor([&] { return r.count() >= 5; }, 10));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // into the stall
  EXPECT_LT(r.timedStop(), 1.0);
  EXPECT_FALSE(r.grabber->isRunning());
  EXPECT_EQ(r.clouds.size(), 5u);
}

TEST(GrabberFaults, AnOutOfOrderFrameIsDroppedAndReported) {
  FaultPlan p;
  p.edit = [&](int k, std::vector<StreamFrame>& fs) {  // the ToF frames of sets 10 and 11 arrive swapped
    if (k == 10) fs[0].timestamp = p.clock0 + 11 * p.period;
    if (k == 11) fs[0].timestamp = p.clock0 + 10 * p.period;
  };
  FaultRun r({p});
  ASSERT_TRUE(r.runToEnd(15));
  EXPECT_LT(r.timedStop(), 1.0);
  ASSERT_EQ(r.clouds.size(), 39u) << "all but the frame that came late";
  for (std::size_t i = 0; i < r.clouds.size(); ++i) {
    const int k = static_cast<int>(i < 10 ? i : i + 1);
    EXPECT_NEAR(stamp(*r.clouds[i]), p.clock0 + k * p.period, 1e-6) << "cloud " << i;
    EXPECT_EQ(visibleAtCentre(*r.clouds[i]), 3) << "cloud " << i << ": coloured by both cameras";
  }
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0],
            "fault: stream tof: frame timestamp 100.2500 s is before the previous frame's 100.2750 s (out of order); frame dropped");
  EXPECT_EQ(r.grabber->stats().dropped[0], 1u);
}

TEST(GrabberFaults, ARepeatedTimestampIsDroppedAndReported) {
  FaultPlan p;
  p.edit = [](int k, std::vector<StreamFrame>& fs) {  // set 10's ToF frame twice
    if (k == 10) fs.insert(fs.begin() + 1, fs[0]);
  };
  FaultRun r({p});
  ASSERT_TRUE(r.runToEnd(15));
  EXPECT_LT(r.timedStop(), 1.0);
  ASSERT_EQ(r.clouds.size(), 40u);
  for (std::size_t i = 0; i < r.clouds.size(); ++i)
    EXPECT_NEAR(stamp(*r.clouds[i]), p.clock0 + i * p.period, 1e-6) << "cloud " << i;
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0], "fault: stream tof: frame timestamp 100.2500 s repeats the previous frame's; frame dropped");
}

TEST(GrabberFaults, AClockThatJumpsBackRestartsTheStreamsAndPairingGoesOn) {
  FaultPlan p;
  p.edit = [](int k, std::vector<StreamFrame>& fs) {  // from set 20 on the device clock is 50 s behind
    if (k >= 20)
      for (auto& f : fs) f.timestamp -= 50.0;
  };
  FaultRun r({p});
  ASSERT_TRUE(r.runToEnd(15));
  EXPECT_LT(r.timedStop(), 1.0);
  ASSERT_EQ(r.clouds.size(), 40u) << "the sets after the jump are paired on the new clock";
  for (std::size_t i = 0; i < r.clouds.size(); ++i) {
    EXPECT_NEAR(stamp(*r.clouds[i]), p.clock0 + i * p.period - (i >= 20 ? 50.0 : 0.0), 1e-6) << "cloud " << i;
    EXPECT_EQ(visibleAtCentre(*r.clouds[i]), 3) << "cloud " << i;
  }
  ASSERT_EQ(r.errors.size(), 3u) << "one per stream";
  const char* names[] = {"tof", "left", "right"};
  for (int s = 0; s < 3; ++s)
    EXPECT_EQ(r.errors[s], std::string("fault: stream ") + names[s] +
                               ": frame timestamp jumped back from 100.4750 s to 50.5000 s; the stream's clock restarted");
}

TEST(GrabberFaults, FramesWithoutDepthAreDeliveredAndReported) {
  FaultPlan p;
  auto nan = std::make_shared<TofImage>();
  nan->resize(rig().tof.width, rig().tof.height);
  auto zero = std::make_shared<TofImage>(*nan);
  for (std::size_t i = 0; i < nan->size(); ++i) {
    nan->x[i] = nan->y[i] = nan->z[i] = NAN;
    zero->x[i] = zero->y[i] = zero->z[i] = 0.f;
  }
  p.edit = [&](int k, std::vector<StreamFrame>& fs) {
    if (k == 10) fs[0].tof = nan;
    if (k == 20) fs[0].tof = zero;
  };
  FaultRun r({p});
  ASSERT_TRUE(r.runToEnd(15));
  EXPECT_LT(r.timedStop(), 1.0);
  ASSERT_EQ(r.clouds.size(), 40u);
  const std::size_t all = static_cast<std::size_t>(rig().tof.width) * rig().tof.height;
  for (std::size_t i = 0; i < r.clouds.size(); ++i)
    EXPECT_EQ(finitePoints(*r.clouds[i]), i == 10 || i == 20 ? 0u : all) << "cloud " << i;
  ASSERT_EQ(r.errors.size(), 2u);
  EXPECT_EQ(r.errors[0], "frame set 10: fault: stream tof: no valid depth in the ToF frame (every z is NaN)");
  EXPECT_EQ(r.errors[1], "frame set 20: fault: stream tof: no valid depth in the ToF frame (every z is 0)");
}

TEST(GrabberFaults, ACameraThatChangesResolutionIsLeftOutUntilItRecovers) {
  FaultPlan p;
  auto small = std::make_shared<const cv::Mat>(384, 512, CV_8UC3, cv::Scalar(40, 90, 160));
  p.edit = [&](int k, std::vector<StreamFrame>& fs) {
    if (k >= 15 && k < 25) fs[2].image = small;
  };
  FaultRun r({p});
  ASSERT_TRUE(r.runToEnd(15));
  EXPECT_LT(r.timedStop(), 1.0);
  ASSERT_EQ(r.clouds.size(), 40u) << "the ToF and the other camera go on";
  ASSERT_EQ(r.raw.size(), 40u);
  for (std::size_t i = 0; i < r.clouds.size(); ++i) {
    const bool without = i >= 15 && i < 25;
    EXPECT_EQ(visibleAtCentre(*r.clouds[i]), without ? 1 : 3) << "cloud " << i;
    EXPECT_EQ(!r.raw[i]->images[1], without) << "raw set " << i << ": the wrong-size image is not passed on";
    ASSERT_TRUE(r.raw[i]->images[0]);
  }
  ASSERT_EQ(r.errors.size(), 1u) << "reported once, not per frame";
  EXPECT_EQ(r.errors[0], "frame set 15: fault: stream right: image is 512x384, the calibration of camera 'right' expects "
                         "1024x768; fusing without it until it does");
}

TEST(GrabberFaults, ADeviceThatThrowsFromItsCaptureThreadIsReportedAndTheGrabberStops) {
  FaultPlan p;
  p.throw_before = 10;
  FaultRun r({p});
  ASSERT_TRUE(r.runToEnd(15)) << "without the ToF the grabber stops by itself";
  EXPECT_LT(r.timedStop(), 1.0);
  EXPECT_EQ(r.clouds.size(), 10u) << "every set before the failure";
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0], "fault: capture failed: USB transfer failed");
}

TEST(GrabberFaults, ACameraDeviceThatThrowsIsReportedAndFusionGoesOnWithTheOthers) {
  FaultPlan tof_left;
  tof_left.name = "fault-tof-left";
  tof_left.streams = {0, 1};
  FaultPlan right;
  right.name = "fault-right";
  right.streams = {2};
  right.throw_before = 10;
  FaultRun r({tof_left, right});
  ASSERT_TRUE(r.runToEnd(15));
  EXPECT_LT(r.timedStop(), 1.0);
  ASSERT_EQ(r.clouds.size(), 40u);
  for (std::size_t i = 0; i < r.clouds.size(); ++i)
    EXPECT_EQ(visibleAtCentre(*r.clouds[i]), i < 10 ? 3 : 1) << "cloud " << i;
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0], "fault-right: capture failed: USB transfer failed");
}

}  // namespace
