// tricam-view: renders PCD clouds offscreen into one PNG (3-D views through VTK, or the organized grid
// without X). Thin CLI over tricam_view: parse and check options, load, colour, render, compose, write.
#include <chrono>
#include <iostream>
#include <memory>

#include <opencv2/imgcodecs.hpp>

#include <tricam/cli/cli.h>
#include <tricam/core/rig.h>
#include <tricam/view/cloud.h>
#include <tricam/view/image2d.h>
#include <tricam/view/options.h>
#include <tricam/view/recording_frame.h>
#include <tricam/view/render.h>
#include <tricam/view/scene.h>
#include <tricam/view/xserver.h>

namespace {

const char* kUsage =
    "usage: tricam-view FILE.pcd [FILE.pcd ...] --out IMAGE.png\n"
    "                   [--mode rgb|validity|source|depth|amplitude|overlay|field:NAME]\n"
    "                   [--view tof|left|right|CAMERA|orbit:AZ,EL|grid] [--rig rig.yaml] [--size WxH]\n"
    "                   [--point-size N] [--titles A,B,...] [--background R,G,B] [--scale K]\n"
    "                   [--range MIN,MAX] [--legend on|off] [--verbose]\n"
    "  Renders the clouds side by side (one panel each, titles above, legend below) into one image.\n"
    "  Input: any PCD with x, y, z (tricam::PointFused, PointXYZRGBA, PointXYZRGB, ...), or a frame set of a\n"
    "  tricam recording, DIR#N (N = 0 without #), fused with the default detector (its rig serves --view).\n"
    "  Modes:\n"
    "    (default: rgb if the first file has an rgb/rgba field, else depth)\n"
    "    rgb        the point colour; no colour (source 0, or alpha 0 without a source field) grey\n"
    "    validity   one colour per category; first match wins:\n"
    "                 mixed (flying) pixel  marked by the mixed-pixel detector (field mixed = 1)\n"
    "                 compensated      coloured by a camera other than its first camera (the lowest-index\n"
    "                                  camera it projects into), whose occluded bit is set\n"
    "                 occluded in left occluded bit 0 set (and not compensated)\n"
    "                 occluded in right occluded bit of camera 1 (or any camera >= 1) set\n"
    "                 no colour        source 0, occluded nowhere\n"
    "                 seen by every camera  visible bit of every camera set\n"
    "                 outside some image    coloured, occluded nowhere, outside some camera's image\n"
    "               (needs fields visible, occluded, source, and mixed where present; camera count from\n"
    "               --rig, else >= 2)\n"
    "    source     the camera that coloured the point\n"
    "    depth, amplitude, field:NAME   colormap of z, amplitude or any numeric field, common range\n"
    "               (--range MIN,MAX overrides), NaN grey, colour bar in the legend\n"
    "    overlay    rgb with points occluded in left / right blended 50 % with red / orange\n"
    "  Views (--size WxH is the size of one panel):\n"
    "    tof        ToF camera: origin, +z, y down; intrinsics from --rig or fx=fy=250, c=(88,72), 176x144;\n"
    "               default size 704x576\n"
    "    left, right, CAMERA  that rig camera's pose and intrinsics (needs --rig; distortion not drawn)\n"
    "    orbit:AZ,EL  around the centroid; orbit:0,0 = the ToF's direction (default size 800x600)\n"
    "    grid       organized clouds only: one pixel per point (x --scale K), no X display needed;\n"
    "               no legend unless --legend on\n"
    "  Clouds with more than 2 points per panel pixel are thinned to the nearest point per pixel first.\n"
    "  Without --point-size, points are drawn as squares the size of a ToF pixel's footprint in the view\n"
    "  (about 4 px for a 176x144 frame in a 1024x768 camera), so surfaces look closed.\n"
    "  3-D views need X: without a usable DISPLAY the tool starts its own Xvfb and stops it at exit.\n";

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

int resolveCamera(const tricam::Rig& rig, const std::string& rig_path, const std::string& name) {
  int c = rig.findCamera(name);
  if (c < 0 && name == "left" && !rig.cameras.empty()) c = 0;
  if (c < 0 && name == "right" && rig.cameras.size() > 1) c = 1;
  if (c >= 0) return c;
  std::string names;
  for (const auto& cam : rig.cameras) names += (names.empty() ? "" : ", ") + cam.name;
  throw tricam::cli::UsageError("--view " + name + ": " + rig_path + " has no camera '" + name +
                                "' (cameras: " + names + ")");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tricam;
  using namespace tricam::view;
  return cli::run("tricam-view", kUsage, [&]() -> int {
    cli::Args args(argc, argv, {"help", "verbose"},
                   {"out", "mode", "view", "rig", "size", "point-size", "titles", "background", "scale", "range",
                    "legend"});
    if (args.has("help")) {
      std::cout << kUsage;
      return 0;
    }
    // ---- check every option before reading any file
    const std::vector<std::string>& files = args.positional();
    if (files.empty()) throw cli::UsageError("no input FILE.pcd given");
    if (!args.has("out")) throw cli::UsageError("--out IMAGE.png is required");
    const std::string out = args.get("out");
    const ModeSpec mode_opt = args.has("mode") ? parseMode(args.get("mode")) : ModeSpec{};
    const ViewSpec view = parseView(args.get("view", "tof"));
    const Rgb background = args.has("background") ? parseColour(args.get("background"), "background") : Rgb{0, 0, 0};
    double point_size = args.getDouble("point-size", 0.0);  // 0: from the cloud's footprint in the view
    if (args.has("point-size") && (point_size < 1 || point_size > 64))
      throw cli::UsageError("--point-size: expected 1..64");
    std::vector<std::string> titles;
    if (args.has("titles")) {
      titles = splitList(args.get("titles"));
      if (titles.size() != files.size())
        throw cli::UsageError("--titles: " + std::to_string(titles.size()) + " titles for " +
                              std::to_string(files.size()) + " files");
    }
    const bool grid = view.kind == ViewKind::kGrid;
    const int scale = args.getInt("scale", 1);
    if (scale < 1 || scale > 64) throw cli::UsageError("--scale: expected 1..64");
    if (args.has("scale") && !grid) throw cli::UsageError("--scale applies to --view grid only (use --size)");
    if (args.has("size") && grid) throw cli::UsageError("--size does not apply to --view grid (use --scale K)");
    int width = 0, height = 0;
    if (args.has("size")) parseSize(args.get("size"), "size", width, height);
    double range[2] = {0, 0};
    if (args.has("range")) {
      const auto parts = splitList(args.get("range"));
      char* e1 = nullptr;
      char* e2 = nullptr;
      if (parts.size() == 2) {
        range[0] = std::strtod(parts[0].c_str(), &e1);
        range[1] = std::strtod(parts[1].c_str(), &e2);
      }
      if (parts.size() != 2 || parts[0].empty() || parts[1].empty() || *e1 || *e2 || !(range[0] < range[1]))
        throw cli::UsageError("--range: expected MIN,MAX with MIN < MAX, got '" + args.get("range") + "'");
    }
    const std::string legend_opt = args.get("legend", grid ? "off" : "on");
    if (legend_opt != "on" && legend_opt != "off") throw cli::UsageError("--legend: expected on or off");
    const bool from_recording = isRecordingFrame(files.front());
    if (view.kind == ViewKind::kCamera && !args.has("rig") && !from_recording)
      throw cli::UsageError("--view " + view.camera + " needs --rig RIG.yaml (the camera's pose and intrinsics)");
    Rig rig;
    const bool have_rig = args.has("rig") || from_recording;  // a recording carries its rig
    if (args.has("rig")) rig = Rig::load(args.get("rig"));
    else if (from_recording) rig = recordingRig(files.front());
    const int camera = view.kind == ViewKind::kCamera ? resolveCamera(rig, args.has("rig") ? args.get("rig") : files.front(), view.camera) : -1;
    std::vector<std::string> camera_names;
    for (const auto& c : rig.cameras) camera_names.push_back(c.name);
    const bool verbose = args.has("verbose");

    // ---- load and colour (without --mode: rgb if the first file has a colour field, else depth)
    auto t0 = Clock::now();
    ModeSpec rgb_mode;
    rgb_mode.mode = Mode::kRgb;
    const ModeSpec mode = args.has("mode") ? mode_opt : (from_recording ? rgb_mode : defaultModeFor(files.front()));
    std::vector<Cloud> clouds;
    for (const auto& f : files) {
      if (isRecordingFrame(f)) {
        Rig rec_rig;
        clouds.push_back(loadRecordingFrame(f, FusionOptions(), rec_rig));
      } else {
        clouds.push_back(loadCloudForMode(f, mode));
      }
    }
    const ColourContext ctx = makeContext(clouds, mode, have_rig ? static_cast<int>(rig.cameras.size()) : 0,
                                          camera_names, args.has("range") ? range : nullptr);
    if (verbose) std::cerr << "loaded " << files.size() << " cloud(s) in " << seconds(t0) << " s\n";

    std::vector<cv::Mat> panels;
    if (grid) {
      for (const auto& c : clouds) panels.push_back(gridImage(c, colourise(c, mode, ctx), background, scale));
    } else {
      t0 = Clock::now();
      std::vector<PointSet> sets;
      for (auto& c : clouds) {
        sets.push_back(finitePoints(c, colourise(c, mode, ctx)));
        c = Cloud{};  // free the planar arrays early: large clouds
      }
      CameraSetup cam;
      if (view.kind == ViewKind::kOrbit) {
        std::array<double, 3> centre;
        double radius = 0;
        boundingSphere(sets, centre, radius);
        cam = orbitSetup(centre, radius, view.azimuth_deg, view.elevation_deg);
        if (!width) width = 800, height = 600;
      } else {
        const CameraModel model = camera >= 0 ? rig.cameras[camera].model : have_rig ? rig.tof : defaultTofModel();
        const Pose pose = camera >= 0 ? rig.cameras[camera].pose : Pose{};
        if (!width) defaultPanelSize(model, width, height);
        cam = pinholeSetup(model, pose, width, height);
      }
      if (point_size == 0.0) {
        point_size = footprintPointSize(sets, cam, height, have_rig ? rig.tof.fx : defaultTofModel().fx);
        if (verbose) std::cerr << "point size " << point_size << " px (the ToF pixels' footprint in the view)\n";
      }
      const double max_points = kThinningPointsPerPixel * width * height;
      for (auto& s : sets)
        if (s.size() > max_points) {
          const std::size_t before = s.size();
          s = nearestPerPixel(s, cam, width, height, static_cast<int>(point_size));
          if (verbose) std::cerr << "thinned " << before << " points to " << s.size() << " (nearest per pixel)\n";
        }
      if (verbose) std::cerr << "coloured in " << seconds(t0) << " s\n";
      t0 = Clock::now();
      const std::unique_ptr<XServer> xserver = XServer::ensureDisplay(std::cerr);
      if (verbose && xserver) std::cerr << "started Xvfb on " << xserver->display() << " in " << seconds(t0) << " s\n";
      t0 = Clock::now();
      OffscreenRenderer renderer(width, height, background, point_size);
      for (const auto& s : sets) panels.push_back(renderer.render(s, cam));
      if (verbose) std::cerr << "rendered in " << seconds(t0) << " s\n";
    }
    const Legend legend = legend_opt == "on" ? makeLegend(mode, ctx) : Legend{};
    const cv::Mat image = compose(panels, titles, legend, background);
    cli::ensureParentDirectory(out);
    bool written = false;
    try {
      written = cv::imwrite(out, image);
    } catch (const cv::Exception&) {
      written = false;
    }
    if (!written) throw std::runtime_error(out + ": cannot write the image (writable directory, .png extension?)");
    std::cout << "wrote " << out << " (" << image.cols << "x" << image.rows << ", " << files.size()
              << " panel(s), mode " << toString(mode) << ")\n";
    return 0;
  });
}
