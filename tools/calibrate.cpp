// tricam-calibrate: checkerboard calibration of the rig (intrinsics per camera, poses w.r.t. the reference).
#include <glob.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include <tricam/calibrate/calibration.h>
#include <tricam/cli/cli.h>
#include <tricam/devices/recording.h>

namespace {

const char* kUsage =
    "usage: tricam-calibrate --board COLSxROWS --square METRES --images NAME=GLOB --images NAME=GLOB [...]\n"
    "                        [--reference NAME] [--out rig.yaml] [--json] [--joint] [--k3 auto|free|zero]\n"
    "                        [--tangential auto|free|zero] [--tof-distance GLOB]\n"
    "       tricam-calibrate --board COLSxROWS --square METRES --recording DIR\n"
    "                        [--reference NAME] [--out rig.yaml] [--json] [--joint] [--k3 auto|free|zero]\n"
    "                        [--amplitude plain|conv] [--tof-offset]\n"
    "  Calibrates every camera from checkerboard images (COLSxROWS inner corners, e.g. 9x6 or 8x6), then each\n"
    "  camera's pose relative to the reference camera (default: the first named; it becomes the rig's ToF entry).\n"
    "  Images of the same index (sorted glob order) across cameras are simultaneous captures.\n"
    "  --recording     a tricam recording (tricam-grab --record): per frame set the ToF amplitude image and each\n"
    "                  colour camera's image; cameras are named as in the recording's rig, the ToF is the\n"
    "                  default reference\n"
    "  --amplitude     (recording) plain (default): the amplitude scaled by its 99th percentile; conv: amplitude\n"
    "                  x distance^2 first (the SR4000's AM_CONV_GRAY)\n"
    "  --tof-offset    (recording) fit a constant ToF distance offset from the recording's points\n"
    "  --joint         refine all intrinsics and poses together (bundle adjustment) after the pairwise step\n"
    "  --k3            auto (default): estimate k3 only where it lowers a camera's RMS by more than 2 %;\n"
    "                  free: always; zero: never\n"
    "  --detector      [NAME=]auto|classic|sb: corner detector for camera NAME (or all); auto: sector-based\n"
    "                  first on upsampled (small) images, classic + cornerSubPix first on the others\n"
    "  --tangential    p1, p2: free (default), zero, or auto (only where that lowers the RMS by > 2 %)\n"
    "  --tof-distance  distance images of the reference (ToF) camera, same order as its --images (32-bit float\n"
    "                  TIFF/EXR in metres or 16-bit PNG in millimetres): fits a constant distance offset\n"
    "  --out           write the rig file (Rig::save YAML) the grabber loads\n"
    "  --json          one JSON object on stdout (the report then goes to stderr)\n";

/// --detector [NAME=]auto|classic|sb: per camera (or, without NAME, for every camera).
std::map<std::string, tricam::calib::DetectionOptions::Method> g_detector;

tricam::calib::DetectionOptions detectionFor(const std::string& camera) {
  tricam::calib::DetectionOptions o;
  auto it = g_detector.find(camera);
  if (it == g_detector.end()) it = g_detector.find("");
  if (it != g_detector.end()) o.method = it->second;
  return o;
}

void parseDetectors(const tricam::cli::Args& args) {
  for (const std::string& spec : args.getAll("detector")) {
    const auto eq = spec.find('=');
    const std::string name = eq == std::string::npos ? "" : spec.substr(0, eq);
    const std::string m = eq == std::string::npos ? spec : spec.substr(eq + 1);
    using M = tricam::calib::DetectionOptions::Method;
    if (m == "auto") g_detector[name] = M::kAuto;
    else if (m == "classic") g_detector[name] = M::kClassic;
    else if (m == "sb") g_detector[name] = M::kSectorBased;
    else throw tricam::cli::UsageError("--detector: expected [NAME=]auto|classic|sb, got '" + spec + "'");
  }
}

struct CameraInput {
  std::string name, glob;
  std::vector<std::string> files;
};

std::vector<std::string> globFiles(const std::string& pattern) {
  glob_t g{};
  const int rc = ::glob(pattern.c_str(), 0, nullptr, &g);
  std::vector<std::string> out;
  if (rc == 0)
    for (std::size_t i = 0; i < g.gl_pathc; ++i) out.emplace_back(g.gl_pathv[i]);
  globfree(&g);
  return out;  // glob() sorts
}

tricam::calib::Board parseBoard(const tricam::cli::Args& args) {
  if (!args.has("board")) throw tricam::cli::UsageError("--board COLSxROWS is required (inner corners, e.g. 9x6)");
  if (!args.has("square")) throw tricam::cli::UsageError("--square METRES is required (side of one square)");
  const double square = args.getDouble("square", 0);
  if (!(square > 0)) throw tricam::cli::UsageError("--square: expected a positive size in metres");
  try {
    return tricam::calib::parseBoard(args.get("board"), square);
  } catch (const tricam::calib::CalibrationError& e) {
    throw tricam::cli::UsageError(std::string("--") + e.what());
  }
}

std::vector<CameraInput> parseImages(const tricam::cli::Args& args) {
  std::vector<CameraInput> cams;
  std::set<std::string> names;
  for (const std::string& spec : args.getAll("images")) {
    tricam::calib::ImageListSpec list;
    try {
      list = tricam::calib::parseImageListSpec(spec);
    } catch (const tricam::calib::CalibrationError& e) {
      throw tricam::cli::UsageError(std::string("--images: ") + e.what());
    }
    CameraInput c{list.name, list.glob, {}};
    if (!names.insert(c.name).second) throw tricam::cli::UsageError("--images: camera '" + c.name + "' named twice");
    c.files = globFiles(c.glob);
    if (c.files.empty()) throw std::runtime_error("--images " + spec + ": no file matches " + c.glob);
    cams.push_back(std::move(c));
  }
  if (cams.size() < 2) throw tricam::cli::UsageError("give at least two cameras, each as --images NAME=GLOB");
  for (const auto& c : cams)
    if (c.files.size() != cams[0].files.size())
      throw std::runtime_error("--images " + cams[0].name + "=" + cams[0].glob + " matches " +
                               std::to_string(cams[0].files.size()) + " files but --images " + c.name + "=" + c.glob +
                               " matches " + std::to_string(c.files.size()) +
                               "; images of the same index are simultaneous, so every camera needs as many");
  return cams;
}

/// A progress bar on stderr when it is a terminal.
class Progress {
 public:
  explicit Progress(std::size_t total) : total_(total), tty_(isatty(STDERR_FILENO) != 0) {}
  void step(const std::string& label) {
    ++done_;
    if (!tty_) return;
    const int width = 30, filled = static_cast<int>(width * done_ / total_);
    std::fprintf(stderr, "\rdetecting corners [%s%s] %zu/%zu %-40.40s", std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), done_, total_, label.c_str());
    if (done_ == total_) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  std::size_t total_, done_ = 0;
  bool tty_;
};

std::vector<tricam::calib::CameraViews> detectAll(const std::vector<CameraInput>& cams,
                                                  const tricam::calib::Board& board) {
  std::size_t total = 0;
  for (const auto& c : cams) total += c.files.size();
  Progress progress(total);
  std::vector<tricam::calib::CameraViews> out;
  for (const auto& c : cams) {
    tricam::calib::CameraViews v;
    v.name = c.name;
    for (const std::string& f : c.files) {
      const cv::Mat img = tricam::cli::readImage(f, cv::IMREAD_GRAYSCALE);
      v.labels.push_back(f);
      v.sizes.push_back(img.size());
      v.corners.push_back(tricam::calib::detectCorners(img, board, detectionFor(c.name)));
      progress.step(f);
    }
    v.imageSize();  // sizes must agree within a camera (throws naming the files)
    out.push_back(std::move(v));
  }
  return out;
}

/// What a recording gives the calibration: per camera (the ToF first, then the rig's colour cameras) its
/// views, and the ToF's radial distance per frame set (for --tof-offset).
struct RecordingInput {
  std::vector<tricam::calib::CameraViews> views;
  std::vector<cv::Mat> tof_distance;
};

std::string frameFile(const std::string& dir, std::uint64_t index, const std::string& what) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06llu_", static_cast<unsigned long long>(index));
  return dir + "/" + buf + what;
}

RecordingInput detectRecording(const std::string& dir, const tricam::calib::Board& board, bool am_conv) {
  const tricam::RecordingReader reader(dir);
  const tricam::Rig& rig = reader.rig();
  if (reader.frames() == 0)
    throw std::runtime_error("--recording " + dir + ": the recording holds no complete frame set" +
                             (reader.damage().empty() ? std::string() : " (" + reader.damage() + ")"));
  if (!reader.damage().empty()) std::cerr << "tricam-calibrate: warning: " << reader.damage() << "\n";
  RecordingInput in;
  in.views.resize(1 + rig.cameras.size());
  in.views[0].name = rig.tof_name;
  for (std::size_t c = 0; c < rig.cameras.size(); ++c) in.views[c + 1].name = rig.cameras[c].name;
  Progress progress(reader.frames() * in.views.size());
  for (std::size_t k = 0; k < reader.frames(); ++k) {
    const tricam::RawFrameSet::ConstPtr set = reader.read(k);
    // ToF: the amplitude image (radial distance |xyz| for AM_CONV_GRAY and the offset fit).
    const tricam::TofImage& tof = *set->tof;
    cv::Mat dist(tof.height, tof.width, CV_32F);
    for (std::size_t i = 0; i < tof.size(); ++i) {
      const float x = tof.x[i], y = tof.y[i], z = tof.z[i];
      const float d = std::sqrt(x * x + y * y + z * z);
      dist.at<float>(static_cast<int>(i)) = std::isfinite(d) && d > 0 ? d : 0.f;
    }
    const cv::Mat raw(tof.height, tof.width, CV_16UC1, const_cast<std::uint16_t*>(tof.amplitude.data()));
    const cv::Mat amp = tricam::calib::tofAmplitudeImage(raw, am_conv ? dist : cv::Mat());
    const std::string tof_file = frameFile(dir, set->index, "amplitude.png");
    in.views[0].labels.push_back(tof_file);
    in.views[0].sizes.push_back(amp.size());
    in.views[0].corners.push_back(tricam::calib::detectCorners(amp, board, detectionFor(rig.tof_name)));
    in.tof_distance.push_back(dist);
    progress.step(tof_file);
    for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
      auto& v = in.views[c + 1];
      const std::string file = frameFile(dir, set->index, rig.cameras[c].name + ".png");
      const auto& img = c < set->images.size() ? set->images[c] : nullptr;
      if (img && !img->empty()) {
        v.labels.push_back(file);
        v.sizes.push_back(img->size());
        v.corners.push_back(tricam::calib::detectCorners(*img, board, detectionFor(v.name)));
      } else {  // no image in this set: a view that camera cannot contribute
        v.labels.push_back(file + " (no image in frame set " + std::to_string(set->index) + ")");
        v.sizes.push_back(cv::Size(rig.cameras[c].model.width, rig.cameras[c].model.height));
        v.corners.push_back(std::nullopt);
      }
      progress.step(file);
    }
  }
  for (const auto& v : in.views) v.imageSize();
  return in;
}

std::vector<cv::Mat> loadDistances(const std::string& pattern, std::size_t expected, const std::string& ref) {
  const std::vector<std::string> files = globFiles(pattern);
  if (files.size() != expected)
    throw std::runtime_error("--tof-distance " + pattern + " matches " + std::to_string(files.size()) +
                             " files but camera '" + ref + "' has " + std::to_string(expected) + " images");
  std::vector<cv::Mat> out;
  for (const std::string& f : files) {
    cv::Mat d = tricam::cli::readImage(f, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
    if (d.depth() == CV_16U) d.convertTo(d, CV_32F, 1e-3);  // millimetres
    else if (d.depth() == CV_32F) d = d.reshape(1);
    else throw std::runtime_error(f + ": expected a 32-bit float (metres) or 16-bit (millimetres) distance image");
    out.push_back(d);
  }
  return out;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

double rotationDeg(const tricam::Pose& p) {
  const auto r = p.rvec();
  return std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]) * 180.0 / M_PI;
}

struct Report {
  const tricam::calib::RigCalibration& cal;
  const std::vector<tricam::calib::CameraViews>& views;
  const std::vector<tricam::calib::PairCalibration>& fixed_pairs;  // before the joint refinement
  const std::optional<tricam::calib::DistanceOffsetFit>& offset;
  const tricam::calib::Board& board;
};

void printText(std::ostream& out, const Report& r) {
  const auto& cal = r.cal;
  out << "board " << r.board.corners.width << "x" << r.board.corners.height << ", square " << r.board.square
      << " m; reference camera '" << cal.cameras[cal.reference].name << "'\n";
  for (std::size_t c = 0; c < cal.cameras.size(); ++c) {
    const auto& cc = cal.cameras[c];
    const auto& m = cc.model;
    out << "camera '" << cc.name << "' (" << m.width << "x" << m.height << "): RMS " << fmt("%.4f", cc.rms)
        << " px over " << cc.views.size() << " of " << r.views[c].size() << " views; k3 "
        << (cc.k3_free ? "estimated" : "fixed at 0") << " (RMS with k3 = 0: " << fmt("%.4f", cc.rms_k3_zero)
        << " px); p1 p2 " << (cc.tangential_free ? "estimated" : "fixed at 0") << " (RMS with p1 = p2 = k3 = 0: "
        << fmt("%.4f", cc.rms_tangential_zero) << " px)\n";
    out << "  fx " << fmt("%.3f", m.fx) << "  fy " << fmt("%.3f", m.fy) << "  cx " << fmt("%.3f", m.cx) << "  cy "
        << fmt("%.3f", m.cy) << "  k1 " << fmt("%.5f", m.dist[0]) << "  k2 " << fmt("%.5f", m.dist[1]) << "  p1 "
        << fmt("%.5f", m.dist[2]) << "  p2 " << fmt("%.5f", m.dist[3]) << "  k3 " << fmt("%.5f", m.dist[4])
        << (cal.joint ? "  (after joint refinement)" : "") << "\n";
    for (std::size_t k = 0; k < cc.views.size(); ++k)
      out << "    view " << cc.views[k] << "  " << fmt("%.4f", cc.view_rms[k]) << " px  " << r.views[c].labels[cc.views[k]]
          << "\n";
    for (const auto& d : cc.dropped)
      out << "    dropped view " << d.view << "  " << r.views[c].labels[d.view] << ": " << d.reason << "\n";
    if (!cc.half_turned.empty()) {
      out << "    corner order reversed (half-turn-symmetric board) to agree with '" << cal.cameras[cal.reference].name
          << "' in view(s)";
      for (std::size_t v : cc.half_turned) out << " " << v;
      out << "\n";
    }
  }
  auto printPair = [&](const tricam::calib::PairCalibration& p, const char* what) {
    out << "pair '" << p.reference << "' -> '" << p.camera << "' (" << what << "): stereo RMS " << fmt("%.4f", p.rms)
        << " px, epipolar error " << fmt("%.4f", p.epipolar_error) << " px (one-way "
        << fmt("%.4f", 0.5 * p.epipolar_error) << " px) over " << p.views.size() << " views\n";
    out << "  t [" << fmt("%.5f", p.pose.t[0]) << ", " << fmt("%.5f", p.pose.t[1]) << ", " << fmt("%.5f", p.pose.t[2])
        << "] m (baseline " << fmt("%.5f", std::hypot(p.pose.t[0], p.pose.t[1], p.pose.t[2])) << " m), rotation "
        << fmt("%.3f", rotationDeg(p.pose)) << " deg\n";
  };
  for (std::size_t k = 0; k < cal.pairs.size(); ++k) {
    const auto& p = cal.pairs[k];
    if (cal.joint) printPair(r.fixed_pairs[k], "intrinsics fixed");
    printPair(p, cal.joint ? "joint refinement" : "intrinsics fixed");
    for (std::size_t i = 0; i < p.views.size(); ++i)
      out << "    view " << p.views[i] << "  " << fmt("%.4f", p.view_rms[i]) << " px\n";
    for (const auto& s : p.skipped) out << "    skipped view " << s.view << ": " << s.reason << "\n";
  }
  if (cal.joint) {
    out << "joint refinement: RMS " << fmt("%.4f", cal.joint_rms) << " px over all cameras (";
    for (std::size_t c = 0; c < cal.cameras.size(); ++c)
      out << (c ? ", " : "") << cal.cameras[c].name << " " << fmt("%.4f", cal.camera_joint_rms[c]);
    out << ")\n";
  }
  if (r.offset)
    out << "ToF distance offset " << fmt("%.5f", r.offset->offset) << " m (measured - true, residual RMS "
        << fmt("%.5f", r.offset->residual_rms) << " m, " << r.offset->pixels
        << " pixels); the rig file has no field for it: subtract it from the distances\n";
}

void printJson(std::ostream& os, const Report& r, const std::string& out_path) {
  const auto& cal = r.cal;
  tricam::cli::Json j(os);
  j.beginObject();
  j.beginObject("board").value("cols", r.board.corners.width).value("rows", r.board.corners.height);
  j.value("square", r.board.square).endObject();
  j.value("reference", cal.cameras[cal.reference].name).value("joint", cal.joint);
  j.beginObject("cameras");
  for (std::size_t c = 0; c < cal.cameras.size(); ++c) {
    const auto& cc = cal.cameras[c];
    const auto& m = cc.model;
    j.beginObject(cc.name).value("rms", cc.rms).value("width", m.width).value("height", m.height);
    j.value("fx", m.fx).value("fy", m.fy).value("cx", m.cx).value("cy", m.cy);
    j.beginArray("distortion");
    for (double d : m.dist) j.value("", d);
    j.endArray();
    j.value("k3_free", cc.k3_free).value("rms_k3_zero", cc.rms_k3_zero);
    j.value("tangential_free", cc.tangential_free).value("rms_tangential_zero", cc.rms_tangential_zero);
    if (cal.joint) j.value("joint_rms", cal.camera_joint_rms[c]);
    j.beginArray("views");
    for (std::size_t k = 0; k < cc.views.size(); ++k)
      j.beginObject().value("index", cc.views[k]).value("file", r.views[c].labels[cc.views[k]]).value("rms", cc.view_rms[k]).endObject();
    j.endArray().beginArray("dropped");
    for (const auto& d : cc.dropped)
      j.beginObject().value("index", d.view).value("file", r.views[c].labels[d.view]).value("reason", d.reason).endObject();
    j.endArray().beginArray("half_turned");
    for (std::size_t v : cc.half_turned) j.value("", v);
    j.endArray().endObject();
  }
  j.endObject();
  j.beginObject("pairs");
  for (std::size_t k = 0; k < cal.pairs.size(); ++k) {
    const auto& p = cal.pairs[k];
    j.beginObject(p.camera).value("reference", p.reference).value("rms", p.rms);
    j.value("epipolar_error", p.epipolar_error).value("epipolar_error_one_way", 0.5 * p.epipolar_error);
    if (cal.joint)
      j.value("rms_fixed_intrinsics", r.fixed_pairs[k].rms)
          .value("epipolar_error_fixed_intrinsics", r.fixed_pairs[k].epipolar_error);
    j.beginArray("t");
    for (double t : p.pose.t) j.value("", t);
    j.endArray().beginArray("rvec");
    for (double v : p.pose.rvec()) j.value("", v);
    j.endArray().beginArray("views");
    for (std::size_t i = 0; i < p.views.size(); ++i)
      j.beginObject().value("index", p.views[i]).value("rms", p.view_rms[i]).endObject();
    j.endArray().beginArray("skipped");
    for (const auto& s : p.skipped) j.beginObject().value("index", s.view).value("reason", s.reason).endObject();
    j.endArray().endObject();
  }
  j.endObject();
  if (cal.joint) j.value("joint_rms", cal.joint_rms);
  if (r.offset)
    j.beginObject("tof_distance_offset")
        .value("offset", r.offset->offset)
        .value("residual_rms", r.offset->residual_rms)
        .value("pixels", r.offset->pixels)
        .endObject();
  if (!out_path.empty()) j.value("out", out_path);
  j.endObject();
  os << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tricam;
  return cli::run("tricam-calibrate", kUsage, [&]() -> int {
    cli::Args args(argc, argv, {"json", "joint", "help", "tof-offset"},
                   {"board", "square", "images", "reference", "out", "recording", "tof-distance", "k3", "amplitude", "tangential", "detector"});
    if (args.has("help")) {
      std::cout << kUsage;
      return 0;
    }
    if (!args.positional().empty()) throw cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    const bool from_recording = args.has("recording");
    if (from_recording && args.has("images"))
      throw cli::UsageError("give either --recording DIR or --images NAME=GLOB, not both");
    if (from_recording && args.has("tof-distance"))
      throw cli::UsageError("--tof-distance is for --images; with --recording use --tof-offset");
    if (!from_recording && (args.has("tof-offset") || args.has("amplitude")))
      throw cli::UsageError("--tof-offset and --amplitude need --recording DIR");
    const std::string amplitude = args.get("amplitude", "plain");
    if (amplitude != "plain" && amplitude != "conv")
      throw cli::UsageError("--amplitude: expected plain or conv, got '" + amplitude + "'");
    const calib::Board board = parseBoard(args);
    parseDetectors(args);
    calib::RigOptions opts;
    const std::string k3 = args.get("k3", "auto");
    const std::string tangential = args.get("tangential", "free");
    if (tangential == "free") opts.intrinsics.tangential = calib::IntrinsicsOptions::Tangential::kFree;
    else if (tangential == "zero") opts.intrinsics.tangential = calib::IntrinsicsOptions::Tangential::kZero;
    else if (tangential != "auto")
      throw cli::UsageError("--tangential: expected auto, free or zero, got '" + tangential + "'");
    if (k3 == "free") opts.intrinsics.k3 = calib::IntrinsicsOptions::K3::kFree;
    else if (k3 == "zero") opts.intrinsics.k3 = calib::IntrinsicsOptions::K3::kZero;
    else if (k3 != "auto") throw cli::UsageError("--k3: expected auto, free or zero, got '" + k3 + "'");
    if (args.has("out")) cli::ensureParentDirectory(args.get("out"));  // fails before the detection, not after
    std::vector<calib::CameraViews> views;
    std::vector<cv::Mat> recorded_distance;
    if (from_recording) {
      RecordingInput rec = detectRecording(args.get("recording"), board, amplitude == "conv");
      views = std::move(rec.views);
      recorded_distance = std::move(rec.tof_distance);
    } else {
      views = detectAll(parseImages(args), board);
    }
    std::size_t reference = 0;
    if (args.has("reference")) {
      while (reference < views.size() && views[reference].name != args.get("reference")) ++reference;
      if (reference == views.size())
        throw cli::UsageError("--reference " + args.get("reference") + ": no camera of that name among " +
                              (from_recording ? "the recording's cameras" : "--images"));
    }

    calib::RigCalibration cal = calib::calibrateRig(views, reference, board, opts);
    const std::vector<calib::PairCalibration> fixed_pairs = cal.pairs;
    if (args.has("joint")) {
      calib::refineJointly(cal, views, board);
      cal.rig.validate("calibration result");
    }
    std::optional<calib::DistanceOffsetFit> offset;
    if (args.has("tof-offset") && reference != 0)
      throw cli::UsageError("--tof-offset needs the ToF ('" + views[0].name + "') as the reference camera");
    if (args.has("tof-distance") || args.has("tof-offset")) {
      const auto& ref = cal.cameras[reference];
      const std::vector<cv::Mat> dist = args.has("tof-offset") ? recorded_distance
                                        : loadDistances(args.get("tof-distance"), views[reference].size(), ref.name);
      std::vector<const Pose*> poses;
      for (std::size_t v = 0; v < dist.size(); ++v) poses.push_back(ref.boardPose(v));
      offset = calib::fitTofDistanceOffset(ref.model, board, dist, poses);
    }
    const std::string out_path = args.get("out");
    if (!out_path.empty()) cal.rig.save(out_path);

    const bool json = args.has("json");
    std::ostream& text = json ? std::cerr : std::cout;
    const Report report{cal, views, fixed_pairs, offset, board};
    printText(text, report);
    text << (out_path.empty() ? std::string("rig not written (no --out)") : "rig written to " + out_path) << "\n";
    if (json) printJson(std::cout, report, out_path);
    return 0;
  });
}
