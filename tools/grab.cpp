// tricam-grab: the main job. Runs a device (the virtual rig's demo scene by default) through TricamGrabber,
// fuses the frames, writes binary PCDs and optionally records the raw frame sets.
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <sstream>

#include <pcl/io/pcd_io.h>

#include <tricam/cli/cli.h>
#include <tricam/grabber/grabber.h>

namespace {

const char* kUsage =
    "usage: tricam-grab [--device D] [--frames N] [--out DIR] [--no-pcd] [--record DIR] [--json]\n"
    "                   [--method visibility|improved|paper|zbuffer|mesh|none] [--alpha A]\n"
    "                   [--policy primary|most-direct] [--mixed keep|uncolour|drop]\n"
    "                   [--no-compensation] [--cameras NAME,NAME] [--tolerance SECONDS]\n"
    "  Fuses N frame sets (default 10) from device D (default: the virtual rig's demo scene, paper_fig7) and\n"
    "  writes per frame DIR/NNNNNN_rgba.pcd (PointXYZRGBA) and DIR/NNNNNN_fused.pcd (the validity type) in\n"
    "  binary PCD (DIR defaults to tricam_out). Devices: \"\" | virtual[:SCENE.yaml] | playback:DIR[?realtime&\n"
    "  repeat&trigger&preload] | a recording directory | a rig YAML file with a devices node (hardware).\n"
    "  --record DIR also writes the raw frame sets as a recording that playback:DIR reproduces bit for bit.\n"
    "  Per frame it prints the points, the fraction occluded in each camera, the fraction compensated\n"
    "  (coloured although the first camera cannot see it) and the fraction without colour. --mixed sets what\n"
    "  becomes of mixed (flying) pixels: kept and coloured, kept without colour (default), or dropped (NaN).\n";

struct Totals {
  std::size_t frames = 0, points = 0, no_colour = 0, compensated = 0;
  std::vector<std::size_t> occluded;
};

}  // namespace

int main(int argc, char** argv) {
  using namespace tricam;
  return cli::run("tricam-grab", kUsage, [&]() -> int {
    cli::Args args(argc, argv, {"json", "help", "no-compensation", "no-pcd"},
                   {"device", "frames", "out", "record", "method", "alpha", "policy", "cameras", "tolerance", "mixed"});
    if (args.has("help")) {
      std::cout << kUsage;
      return 0;
    }
    cli::noPositional(args);
    const int frames = args.getInt("frames", 10);
    if (frames < 1) throw cli::UsageError("--frames must be at least 1");
    const std::string out_dir = args.get("out", "tricam_out");
    const bool write_pcd = !args.has("no-pcd");
    const bool json = args.has("json");

    GrabberOptions gopt;
    gopt.sync_tolerance = args.getDouble("tolerance", gopt.sync_tolerance);
    if (!(gopt.sync_tolerance >= 0)) throw cli::UsageError("--tolerance: expected seconds >= 0");
    if (args.has("method"))
      gopt.fusion.occlusion.method = cli::parseOption("method", args.get("method"), parseOcclusionMethod);
    gopt.fusion.occlusion.alpha = static_cast<float>(args.getDouble("alpha", 0));
    cli::validateOptions([&] { validate(gopt.fusion.occlusion); });
    if (args.has("policy"))
      gopt.fusion.policy = cli::parseOption("policy", args.get("policy"), parseCompensationPolicy);
    if (args.has("mixed")) gopt.fusion.mixed_policy = cli::parseOption("mixed", args.get("mixed"), parseMixedPolicy);
    gopt.fusion.compensate = !args.has("no-compensation");

    auto grabber = std::make_unique<TricamGrabber>(args.get("device", ""), gopt);
    const Rig& rig = grabber->rig();
    const std::size_t nc = rig.cameras.size();
    if (args.has("cameras")) {
      std::vector<bool> use(nc, false);
      std::stringstream ss(args.get("cameras"));
      std::string name;
      while (std::getline(ss, name, ',')) {
        const int c = rig.findCamera(name);
        if (c < 0) throw cli::UsageError("--cameras: the rig has no camera '" + name + "'");
        use[c] = true;
      }
      FusionOptions f = grabber->fusionOptions();
      f.use_camera = use;
      grabber->setFusionOptions(f);
    }
    if (write_pcd) cli::ensureDirectory(out_dir);
    std::unique_ptr<RecordingWriter> recorder;
    if (args.has("record")) {
      cli::ensureDirectory(args.get("record"));
      recorder = std::make_unique<RecordingWriter>(args.get("record"), rig);
    }

    std::mutex m;
    std::condition_variable done_cv;
    Totals tot;
    tot.occluded.assign(nc, 0);
    std::string failure;
    bool done = false;
    const auto t0 = std::chrono::steady_clock::now();
    pcl::Grabber* g = grabber.get();  // the tool uses only pcl::Grabber's interface, as a PCL application would
    // A callback's failure (a PCD or frame set that cannot be written) stops the run; it is reported after stop(),
    // since an exception must not leave the grabber's thread.
    auto fail = [&](const std::string& what) {
      std::lock_guard<std::mutex> lock(m);
      if (failure.empty()) failure = what;
      done = true;
      done_cv.notify_all();
    };
    auto savePcd = [&](const std::string& path, const auto& cloud) {
      try {
        if (pcl::io::savePCDFileBinary(path, cloud) < 0) fail(path + ": cannot write the PCD file");
      } catch (const std::exception&) {  // pcl::IOException: its text names PCL's writer, not the file
        fail(path + ": cannot write the PCD file");
      }
    };

    std::function<TricamGrabber::sig_cb_fused_validity_cloud> on_fused =
        [&](const pcl::PointCloud<PointFused>::ConstPtr& cloud) {
          std::size_t pts = 0, none = 0, comp = 0;
          std::vector<std::size_t> occl(nc, 0);
          for (const PointFused& p : cloud->points) {
            if (!std::isfinite(p.z)) continue;
            ++pts;
            const int vis = static_cast<int>(p.visible), occ = static_cast<int>(p.occluded);
            for (std::size_t c = 0; c < nc; ++c) occl[c] += (occ >> c) & 1;
            if (p.source == 0) ++none;
            else if (!(vis & 1)) ++comp;  // coloured although the first camera cannot see it
          }
          if (write_pcd) {
            char name[64];
            std::snprintf(name, sizeof name, "/%06u_fused.pcd", cloud->header.seq);
            savePcd(out_dir + name, *cloud);
          }
          std::lock_guard<std::mutex> lock(m);
          if (done) return;
          ++tot.frames;
          tot.points += pts;
          tot.no_colour += none;
          tot.compensated += comp;
          for (std::size_t c = 0; c < nc; ++c) tot.occluded[c] += occl[c];
          const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          std::ostream& os = json ? std::cerr : std::cout;
          char line[256];
          int len = std::snprintf(line, sizeof line, "frame %4zu  points %5zu", tot.frames, pts);
          for (std::size_t c = 0; c < nc; ++c)
            len += std::snprintf(line + len, sizeof line - len, "  occluded[%s] %.4f", rig.cameras[c].name.c_str(),
                                 pts ? double(occl[c]) / pts : 0.0);
          std::snprintf(line + len, sizeof line - len, "  compensated %.4f  no colour %.4f  %.2f fps",
                        pts ? double(comp) / pts : 0.0, pts ? double(none) / pts : 0.0, tot.frames / secs);
          os << line << "\n";
          if (isatty(STDERR_FILENO)) {
            const int width = 30, fill = static_cast<int>(width * tot.frames / frames);
            std::fprintf(stderr, "\r[%s%s] %zu/%d ", std::string(fill, '#').c_str(), std::string(width - fill, ' ').c_str(),
                         tot.frames, frames);
            if (static_cast<int>(tot.frames) == frames) std::fprintf(stderr, "\n");
          }
          if (static_cast<int>(tot.frames) >= frames) {
            done = true;
            done_cv.notify_all();
          }
        };
    g->registerCallback(on_fused);
    if (write_pcd) {
      std::function<TricamGrabber::sig_cb_fused_cloud> on_rgba = [&](const pcl::PointCloud<pcl::PointXYZRGBA>::ConstPtr& c) {
        char name[64];
        std::snprintf(name, sizeof name, "/%06u_rgba.pcd", c->header.seq);
        savePcd(out_dir + name, *c);
      };
      g->registerCallback(on_rgba);
    }
    if (recorder) {
      std::function<TricamGrabber::sig_cb_frame_set> on_raw = [&](const RawFrameSet::ConstPtr& s) {
        try {
          recorder->write(*s);
        } catch (const std::exception& e) {
          fail(cli::errorMessage(e));
        }
      };
      g->registerCallback(on_raw);
    }
    std::function<TricamGrabber::sig_cb_error> on_error = [&](const std::string& msg) {
      std::cerr << "tricam-grab: " << msg << "\n";
    };
    g->registerCallback(on_error);

    g->start();
    {
      std::unique_lock<std::mutex> lock(m);
      while (!done && g->isRunning()) done_cv.wait_for(lock, std::chrono::milliseconds(50));
      done = true;
    }
    g->stop();
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!failure.empty()) throw std::runtime_error(failure);
    const GrabberStats st = grabber->stats();
    if (tot.frames == 0) throw std::runtime_error("no frame set was fused (device " + grabber->getName() + ")");
    const double fps = tot.frames / secs;
    const double pts = static_cast<double>(tot.points);
    if (json) {
      cli::Json j(std::cout);
      j.beginObject();
      j.value("device", grabber->getName()).value("frames", tot.frames).value("fps", fps);
      j.value("points_per_frame", pts / tot.frames);
      j.value("no_color_fraction", pts > 0 ? tot.no_colour / pts : 0.0);
      j.value("compensated_fraction", pts > 0 ? tot.compensated / pts : 0.0);
      j.beginObject("occluded_fraction");
      for (std::size_t c = 0; c < nc; ++c) j.value(rig.cameras[c].name, pts > 0 ? tot.occluded[c] / pts : 0.0);
      j.endObject();
      j.beginObject("stats").value("sets", st.sets).value("fused", st.fused).value("queue_dropped", st.queue_dropped);
      j.value("errors", st.errors).value("latency_median_ms", st.latency_median_ms);
      j.beginArray("streams");
      for (std::size_t s = 0; s < st.streams.size(); ++s) {
        j.beginObject().value("name", st.streams[s]);
        j.value("frames_in", s < st.frames_in.size() ? st.frames_in[s] : 0);
        j.value("dropped", s < st.dropped.size() ? st.dropped[s] : 0);
        j.endObject();
      }
      j.endArray().endObject();
      if (recorder) j.value("recorded", recorder->written()).value("recording", recorder->directory());
      if (write_pcd) j.value("out", out_dir);
      j.endObject();
      std::cout << "\n";
    } else {
      std::printf("%zu frame sets in %.2f s (%.2f fps); no colour %.4f, compensated %.4f%s%s\n", tot.frames, secs, fps,
                  pts > 0 ? tot.no_colour / pts : 0.0, pts > 0 ? tot.compensated / pts : 0.0,
                  write_pcd ? (", PCDs in " + out_dir).c_str() : "",
                  recorder ? (", recorded to " + recorder->directory()).c_str() : "");
    }
    return 0;
  });
}
