// tricam-render: renders frame sets of a virtual-rig scene to image files, with their ground truth — for
// looking at a scene, and as a data-set generator (rows rendered on --threads cores).
#include <cstdio>
#include <iostream>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <tricam/cli/cli.h>
#include <tricam/sim/virtual_rig.h>

namespace {
const char* kUsage =
    "usage: tricam-render --scene FILE --out DIR [--frames N] [--first F] [--threads T]\n"
    "  Writes, per frame set F: F_<camera>.png (colour images), F_distance.png, F_amplitude.png,\n"
    "  F_confidence.png (the SR4000's 16-bit channels), F_amplitude_view.png (8-bit, for looking at),\n"
    "  and F_truth_<camera>.png (ground truth per ToF pixel: 0 no depth, 1 outside, 2 visible, 3 occluded,\n"
    "  scaled by 80 for viewing; mixed pixels 255).\n";
}

int main(int argc, char** argv) {
  using namespace tricam;
  return cli::run("tricam-render", kUsage, [&]() -> int {
    cli::Args args(argc, argv, {"help"}, {"scene", "out", "frames", "first", "threads"});
    if (args.has("help")) {
      std::cout << kUsage;
      return 0;
    }
    cli::noPositional(args);
    if (!args.has("scene") || !args.has("out")) throw cli::UsageError("--scene FILE and --out DIR are required");
    const int first = args.getInt("first", 0), threads = args.getInt("threads", 2);
    if (first < 0) throw cli::UsageError("--first must be at least 0");
    if (args.getInt("frames", 1) < 1) throw cli::UsageError("--frames must be at least 1");
    if (threads < 1) throw cli::UsageError("--threads must be at least 1");
    const sim::Scene scene = sim::Scene::load(args.get("scene"));
    sim::VirtualRig rig(scene, threads);
    const int n = args.getInt("frames", scene.frames);
    const std::string dir = args.get("out");
    cli::ensureDirectory(dir);
    sim::FrameSet fs;
    sim::GroundTruth gt;
    for (int f = first; f < first + n; ++f) {
      rig.render(f, fs, &gt);
      char prefix[64];
      std::snprintf(prefix, sizeof prefix, "/%06d_", f);
      const std::string p = dir + prefix;
      auto write = [&](const std::string& path, const cv::Mat& m) {
        if (!cv::imwrite(path, m)) throw std::runtime_error(path + ": cannot write the image");
      };
      for (std::size_t c = 0; c < fs.images.size(); ++c) write(p + scene.rig.cameras[c].name + ".png", fs.images[c]);
      const int w = fs.tof.width, h = fs.tof.height;
      write(p + "distance.png", cv::Mat(h, w, CV_16UC1, fs.tof.distance.data()));
      write(p + "amplitude.png", cv::Mat(h, w, CV_16UC1, fs.tof.amplitude.data()));
      write(p + "confidence.png", cv::Mat(h, w, CV_16UC1, fs.tof.confidence.data()));
      cv::Mat amp(h, w, CV_16UC1, fs.tof.amplitude.data()), view;
      cv::Mat ampf;
      amp.convertTo(ampf, CV_32F, 1.0 / 4.0);
      cv::normalize(ampf, ampf, 0, 255, cv::NORM_MINMAX);
      ampf.convertTo(view, CV_8U);
      write(p + "amplitude_view.png", view);
      for (std::size_t c = 0; c < gt.status.size(); ++c) {
        cv::Mat t(h, w, CV_8UC1);
        for (int i = 0; i < w * h; ++i) t.data[i] = gt.tof.mixed[i] ? 255 : static_cast<std::uint8_t>(80 * gt.status[c][i]);
        write(p + "truth_" + scene.rig.cameras[c].name + ".png", t);
      }
      std::cerr << "\rframe " << (f - first + 1) << "/" << n << std::flush;
    }
    std::cerr << "\n";
    return 0;
  });
}
