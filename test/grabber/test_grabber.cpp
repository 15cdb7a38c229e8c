// TricamGrabber through pcl::Grabber: the virtual rig, recording and bit-exact playback, faults (a camera
// or the ToF stopping, a damaged recording), trigger mode, stop() from a callback, start/stop cycles.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <fstream>
#include <mutex>
#include <thread>

#include <pcl/exceptions.h>

#include <tricam/grabber/grabber.h>

namespace {

using namespace tricam;
using Cloud = pcl::PointCloud<pcl::PointXYZRGBA>;
using FusedCloud = pcl::PointCloud<PointFused>;

const std::string kData = TRICAM_DATA_DIR;
const std::string kTmp = TRICAM_TEST_TMP;

std::string freshDir(const std::string& name) {
  const std::string d = kTmp + "/grab_" + name;
  std::system(("rm -rf '" + d + "'").c_str());
  return d;
}

/// Waits until `pred` holds or `seconds` pass.
template <class P>
bool waitFor(P pred, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

/// A fast synthetic device: a wall at 2 m and grey images, `period` seconds apart on its clock (no sleeping);
/// stream `kill_stream` reports an error and stops delivering after `kill_after` sets.
class FakeDevice : public Device {
 public:
  explicit FakeDevice(const Rig& rig, int sets = 1000000, int kill_stream = -1, int kill_after = 0)
      : rig_(rig), sets_(sets), kill_stream_(kill_stream), kill_after_(kill_after) {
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
  ~FakeDevice() override { stop(); }
  std::string name() const override { return "fake"; }
  std::vector<int> streams() const override { return {0, 1, 2}; }
  float framesPerSecond() const override { return 30.f; }
  bool blocking() const override { return true; }
  const Rig* rig() const override { return &rig_; }
  void start(const DeviceCallbacks& cb) override {
    std::lock_guard<std::mutex> lock(control_);
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    stop_ = false;
    thread_ = std::thread([this, cb] {
      for (int k = 0; k < sets_ && !stop_; ++k) {
        for (int s = 0; s <= static_cast<int>(images_.size()) && !stop_; ++s) {
          if (s == kill_stream_ && k == kill_after_) cb.error(s, "fake: stream " + std::to_string(s) + " stopped");
          if (s == kill_stream_ && k >= kill_after_) {
            if (s == 0) return;
            continue;
          }
          StreamFrame f;
          f.stream = s;
          f.sequence = k;
          f.timestamp = k / 30.0;
          if (s == 0) f.tof = tof_;
          else f.image = images_[s - 1];
          cb.frame(std::move(f));
        }
      }
      if (!stop_ && cb.end) cb.end();
    });
  }
  void stop() noexcept override {
    stop_ = true;
    std::lock_guard<std::mutex> lock(control_);
    if (thread_.joinable()) thread_.join();
  }

 private:
  std::mutex control_;
  Rig rig_;
  int sets_, kill_stream_, kill_after_;
  std::shared_ptr<const TofImage> tof_;
  std::vector<std::shared_ptr<const cv::Mat>> images_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

std::unique_ptr<TricamGrabber> fakeGrabber(int sets = 1000000, int kill_stream = -1, int kill_after = 0) {
  const Rig rig = Rig::load(kData + "/rigs/tricam.yaml");
  std::vector<std::unique_ptr<Device>> devs;
  devs.push_back(std::make_unique<FakeDevice>(rig, sets, kill_stream, kill_after));
  return std::make_unique<TricamGrabber>(std::move(devs), rig);
}

/// Collects fused clouds from any pcl::Grabber.
struct Collector {
  std::mutex m;
  std::vector<Cloud::ConstPtr> clouds;
  std::vector<std::string> errors;
  void attach(pcl::Grabber& g) {
    std::function<void(const Cloud::ConstPtr&)> f = [this](const Cloud::ConstPtr& c) {
      std::lock_guard<std::mutex> l(m);
      clouds.push_back(c);
    };
    g.registerCallback(f);
    std::function<void(const std::string&)> e = [this](const std::string& s) {
      std::lock_guard<std::mutex> l(m);
      errors.push_back(s);
    };
    g.registerCallback(e);
  }
  std::size_t count() {
    std::lock_guard<std::mutex> l(m);
    return clouds.size();
  }
};

/// Field by field, bit for bit (x, y, z, rgba: what the cloud carries; not the struct's padding).
bool sameCloud(const Cloud& a, const Cloud& b) {
  if (a.width != b.width || a.height != b.height || a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto& p = a.points[i];
    const auto& q = b.points[i];
    if (std::memcmp(&p.x, &q.x, 3 * sizeof(float)) != 0 || p.rgba != q.rgba) return false;
  }
  return true;
}

TEST(GrabberVirtual, PclGrabberInterfaceDeliversFusedOrganizedClouds) {
  TricamGrabber tg("virtual:" + kData + "/scenes/paper_fig7.yaml?realtime=0&frames=2");
  pcl::Grabber& g = tg;
  EXPECT_TRUE(g.providesCallback<TricamGrabber::sig_cb_fused_cloud>());
  EXPECT_TRUE(g.providesCallback<TricamGrabber::sig_cb_fused_validity_cloud>());
  EXPECT_TRUE(g.providesCallback<TricamGrabber::sig_cb_depth_cloud>());
  EXPECT_TRUE(g.providesCallback<TricamGrabber::sig_cb_frame_set>());
  Collector col;
  col.attach(g);
  std::atomic<int> fused_clouds{0}, coloured{0};
  std::function<TricamGrabber::sig_cb_fused_validity_cloud> fv = [&](const FusedCloud::ConstPtr& c) {
    ++fused_clouds;
    for (const auto& p : c->points) coloured += p.source > 0;
  };
  g.registerCallback(fv);
  g.start();
  EXPECT_TRUE(waitFor([&] { return col.count() >= 2; }, 60));
  g.stop();
  EXPECT_FALSE(g.isRunning());
  ASSERT_GE(col.count(), 2u);
  const Cloud& c = *col.clouds[0];
  EXPECT_EQ(c.width, 176u);
  EXPECT_EQ(c.height, 144u);
  EXPECT_FALSE(c.is_dense);
  EXPECT_EQ(c.header.frame_id, "tricam_tof_optical_frame");
  EXPECT_EQ(col.clouds[1]->header.seq, 1u);
  EXPECT_EQ(fused_clouds.load(), 2);
  EXPECT_GT(coloured.load(), 2 * 20000);
  EXPECT_EQ(tg.stats().fused, 2u);
  EXPECT_NE(tg.getName().find("paper_fig7"), std::string::npos);
}

TEST(GrabberPlayback, ReproducesTheRecordedFusedCloudsBitForBit) {
  const std::string dir = freshDir("bitexact");
  std::vector<Cloud::ConstPtr> live;
  {
    TricamGrabber tg("virtual:" + kData + "/scenes/paper_fig7.yaml?realtime=0&frames=3");
    RecordingWriter rec(dir, tg.rig());
    Collector col;
    col.attach(tg);
    std::function<TricamGrabber::sig_cb_frame_set> raw = [&](const RawFrameSet::ConstPtr& s) { rec.write(*s); };
    tg.registerCallback(raw);
    tg.start();
    ASSERT_TRUE(waitFor([&] { return !tg.isRunning(); }, 60)) << "the virtual device ends after 3 frames";
    tg.stop();
    live = col.clouds;
  }
  ASSERT_EQ(live.size(), 3u);
  for (const std::string& spec : {dir, "playback:" + dir + "?preload", "playback:" + dir + "?realtime&rate=4"}) {
    TricamGrabber pb(spec);
    Collector col;
    col.attach(pb);
    pb.start();
    ASSERT_TRUE(waitFor([&] { return !pb.isRunning(); }, 30)) << spec;
    pb.stop();
    ASSERT_EQ(col.count(), 3u) << spec;
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(sameCloud(*live[k], *col.clouds[k])) << spec << " frame " << k;
      EXPECT_EQ(live[k]->header.stamp, col.clouds[k]->header.stamp);
    }
  }
}

TEST(GrabberPlayback, DamagedRecordingPlaysUpToTheDamageAndReportsIt) {
  const std::string dir = freshDir("damaged");
  {
    TricamGrabber tg("virtual:" + kData + "/scenes/paper_fig7.yaml?realtime=0&frames=3");
    RecordingWriter rec(dir, tg.rig());
    std::function<TricamGrabber::sig_cb_frame_set> raw = [&](const RawFrameSet::ConstPtr& s) { rec.write(*s); };
    tg.registerCallback(raw);
    tg.start();
    ASSERT_TRUE(waitFor([&] { return !tg.isRunning(); }, 60));
  }
  std::ofstream(dir + "/000002_distance.png", std::ios::trunc) << "garbage";
  TricamGrabber pb(dir);
  Collector col;
  col.attach(pb);
  pb.start();
  ASSERT_TRUE(waitFor([&] { return !pb.isRunning(); }, 30));
  pb.stop();
  EXPECT_EQ(col.count(), 2u);
  ASSERT_FALSE(col.errors.empty());
  EXPECT_NE(col.errors[0].find("000002_distance.png"), std::string::npos) << col.errors[0];
}

TEST(GrabberPlayback, TriggerModeDeliversOneSetPerTrigger) {
  const std::string dir = freshDir("trigger");
  {
    TricamGrabber tg("virtual:" + kData + "/scenes/paper_fig7.yaml?realtime=0&frames=2");
    RecordingWriter rec(dir, tg.rig());
    std::function<TricamGrabber::sig_cb_frame_set> raw = [&](const RawFrameSet::ConstPtr& s) { rec.write(*s); };
    tg.registerCallback(raw);
    tg.start();
    ASSERT_TRUE(waitFor([&] { return !tg.isRunning(); }, 60));
  }
  TricamGrabber pb("playback:" + dir + "?trigger&repeat");
  EXPECT_EQ(pb.getFramesPerSecond(), 0.f);
  Collector col;
  col.attach(pb);
  pb.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(col.count(), 0u) << "nothing before a trigger";
  for (int k = 1; k <= 3; ++k) {
    ASSERT_TRUE(pb.trigger());
    EXPECT_TRUE(waitFor([&] { return col.count() == static_cast<std::size_t>(k); }, 10)) << "trigger " << k;
  }
  pb.stop();
  EXPECT_EQ(col.count(), 3u);
}

TEST(GrabberFaults, ACameraThatStopsIsReportedAndFusionGoesOnWithTheOther) {
  auto g = fakeGrabber(40, /*kill_stream=*/2, /*kill_after=*/10);
  Collector col;
  col.attach(*g);
  std::atomic<int> right_seen{0}, left_only{0};
  std::function<TricamGrabber::sig_cb_fused_validity_cloud> fv = [&](const FusedCloud::ConstPtr& c) {
    const auto& p = c->at(88, 72);
    if ((static_cast<int>(p.visible) >> 1) & 1) ++right_seen;
    else if (static_cast<int>(p.visible) & 1) ++left_only;
  };
  g->registerCallback(fv);
  g->start();
  ASSERT_TRUE(waitFor([&] { return !g->isRunning(); }, 20));
  g->stop();
  EXPECT_EQ(col.count(), 40u);
  EXPECT_EQ(right_seen.load(), 10);
  EXPECT_EQ(left_only.load(), 30);
  ASSERT_EQ(col.errors.size(), 1u);
  EXPECT_NE(col.errors[0].find("stream 2"), std::string::npos);
  EXPECT_EQ(g->stats().errors, 1u);
}

TEST(GrabberFaults, WhenTheTofIsGoneTheGrabberStopsCleanly) {
  auto g = fakeGrabber(1000000, /*kill_stream=*/0, /*kill_after=*/5);
  Collector col;
  col.attach(*g);
  g->start();
  ASSERT_TRUE(waitFor([&] { return !g->isRunning(); }, 5)) << "the grabber must stop by itself";
  g->stop();
  EXPECT_EQ(col.count(), 5u);
  ASSERT_FALSE(col.errors.empty());
  EXPECT_NE(col.errors[0].find("stream 0"), std::string::npos);
}

TEST(GrabberThreads, StopFromACallbackReturnsWithinOneSecond) {
  auto g = fakeGrabber();
  pcl::Grabber* pg = g.get();
  std::atomic<double> took{-1};
  std::atomic<int> calls{0};
  std::function<TricamGrabber::sig_cb_fused_cloud> f = [&](const Cloud::ConstPtr&) {
    if (++calls == 3) {
      const auto t0 = std::chrono::steady_clock::now();
      pg->stop();
      took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  };
  pg->registerCallback(f);
  pg->start();
  ASSERT_TRUE(waitFor([&] { return took.load() >= 0; }, 10));
  EXPECT_LT(took.load(), 1.0);
  EXPECT_FALSE(pg->isRunning());
  const int after = calls.load();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(calls.load(), after) << "no callback after stop()";
  pg->start();  // joins the thread that stopped itself, and runs again
  EXPECT_TRUE(waitFor([&] { return calls.load() > after; }, 10));
  pg->stop();
}

TEST(GrabberThreads, ThousandStartStopCyclesWithoutDeadlock) {
  auto g = fakeGrabber();
  std::atomic<long> calls{0};
  std::function<TricamGrabber::sig_cb_fused_cloud> f = [&](const Cloud::ConstPtr&) { ++calls; };
  g->registerCallback(f);
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < 1000; ++k) {
    g->start();
    if (k % 100 == 0) waitFor([&] { return calls.load() > 0; }, 5);
    g->stop();
    ASSERT_FALSE(g->isRunning()) << "cycle " << k;
  }
  EXPECT_GT(calls.load(), 0);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 300.0);
}

TEST(GrabberOptions, FusionOptionsTakeEffectWhileRunning) {
  auto g = fakeGrabber();
  std::atomic<int> seen_left{0}, total{0};
  std::function<TricamGrabber::sig_cb_fused_validity_cloud> fv = [&](const FusedCloud::ConstPtr& c) {
    ++total;
    seen_left += c->at(88, 72).source == 1.f;
  };
  g->registerCallback(fv);
  FusionOptions o;
  o.priority = {1, 0};  // right camera first
  g->setFusionOptions(o);
  g->start();
  ASSERT_TRUE(waitFor([&] { return total.load() >= 5; }, 10));
  g->stop();
  EXPECT_EQ(seen_left.load(), 0) << "with the right camera first, nothing is coloured from the left";
}

TEST(GrabberErrors, UnknownDeviceAndBadRecordingAreClear) {
  try {
    TricamGrabber g("tape:/dev/st0");
    FAIL();
  } catch (const pcl::IOException& e) {
    EXPECT_NE(std::string(e.what()).find("unknown device"), std::string::npos) << e.what();
  }
  try {
    TricamGrabber g("playback:/nonexistent/recording");
    FAIL();
  } catch (const pcl::IOException& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/recording"), std::string::npos) << e.what();
  }
  try {
    TricamGrabber g("virtual:/nonexistent/scene.yaml");
    FAIL();
  } catch (const pcl::IOException& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scene.yaml"), std::string::npos) << e.what();
  }
}

}  // namespace
