// tricam-bench, grabber: playback of a recording from memory through TricamGrabber's PointXYZRGBA callback —
// sustained fused frames per second (as fast as possible: sets queue, so latency there includes queueing),
// latency when paced (frame set complete → callback), and memory over 100 000 frames.
//
//   build/bin/tricam-bench --benchmark_filter=Playback
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

#include <benchmark/benchmark.h>

#include <tricam/grabber/grabber.h>

namespace {

/// A 3-frame-set recording of the demo scene, made once per process.
const std::string& recording() {
  static const std::string dir = [] {
    const std::string d = "/tmp/tricam-bench-recording-" + std::to_string(::getpid());
    std::system(("rm -rf '" + d + "'").c_str());
    tricam::TricamGrabber g("virtual:" + std::string(TRICAM_DATA_DIR) + "/scenes/paper_fig7.yaml?realtime=0&frames=3");
    tricam::RecordingWriter w(d, g.rig());
    std::function<tricam::TricamGrabber::sig_cb_frame_set> f = [&](const tricam::RawFrameSet::ConstPtr& s) { w.write(*s); };
    g.registerCallback(f);
    g.start();
    while (g.isRunning()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    g.stop();
    return d;
  }();
  return dir;
}

double rssMegabytes() {
  std::ifstream s("/proc/self/statm");
  long pages = 0, resident = 0;
  s >> pages >> resident;
  return resident * static_cast<double>(::sysconf(_SC_PAGESIZE)) / 1e6;
}

/// Each iteration: 1000 fused clouds delivered to the callback.
void BM_PlaybackFromMemory(benchmark::State& state) {
  tricam::TricamGrabber g("playback:" + recording() + "?preload&repeat");
  pcl::Grabber& pg = g;
  std::atomic<long> n{0};
  std::function<tricam::TricamGrabber::sig_cb_fused_cloud> cb = [&](const pcl::PointCloud<pcl::PointXYZRGBA>::ConstPtr& c) {
    benchmark::DoNotOptimize(c->points.data());
    ++n;
  };
  pg.registerCallback(cb);
  pg.start();
  while (n < 100) std::this_thread::sleep_for(std::chrono::milliseconds(1));  // warm up
  const long start = n;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    const long target = n + 1000;
    while (n < target) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const long frames = n - start;
  pg.stop();
  const tricam::GrabberStats st = g.stats();
  state.counters["fused_fps"] = frames / secs;
  state.counters["latency_median_ms"] = st.latency_median_ms;
  state.counters["latency_max_ms"] = st.latency_max_ms;
  state.counters["dropped"] = static_cast<double>(st.queue_dropped + st.dropped[0]);
}
BENCHMARK(BM_PlaybackFromMemory)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);

/// Latency without queueing: the recording paced in real time at 100× its rate (3000 frame sets/s offered
/// would saturate; 10× = 300/s leaves the pipeline idle between sets, as a live 30 fps rig would).
void BM_PlaybackLatency(benchmark::State& state) {
  tricam::TricamGrabber g("playback:" + recording() + "?preload&repeat&realtime&rate=10");
  std::atomic<long> n{0};
  std::function<tricam::TricamGrabber::sig_cb_fused_cloud> cb = [&](const pcl::PointCloud<pcl::PointXYZRGBA>::ConstPtr&) { ++n; };
  g.registerCallback(cb);
  g.start();
  for (auto _ : state) {
    const long target = n + 300;
    while (n < target) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  g.stop();
  const tricam::GrabberStats st = g.stats();
  state.counters["latency_median_ms"] = st.latency_median_ms;
  state.counters["latency_max_ms"] = st.latency_max_ms;
  state.counters["fused_fps"] = st.fps;
}
BENCHMARK(BM_PlaybackLatency)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

/// 100 000 fused frames; resident memory after the first 1000 and at the end.
void BM_PlaybackMemory100k(benchmark::State& state) {
  for (auto _ : state) {
    tricam::TricamGrabber g("playback:" + recording() + "?preload&repeat");
    std::atomic<long> n{0};
    std::function<tricam::TricamGrabber::sig_cb_fused_cloud> cb = [&](const pcl::PointCloud<pcl::PointXYZRGBA>::ConstPtr&) { ++n; };
    g.registerCallback(cb);
    g.start();
    while (n < 1000) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const double rss0 = rssMegabytes();
    while (n < 100000) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const double rss1 = rssMegabytes();
    g.stop();
    state.counters["rss_after_1k_MB"] = rss0;
    state.counters["rss_after_100k_MB"] = rss1;
    state.counters["frames"] = static_cast<double>(n.load());
  }
}
BENCHMARK(BM_PlaybackMemory100k)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
