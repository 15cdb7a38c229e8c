// tricam-recognition: the paper's recognition experiment on the virtual rig (learn unoccluded views, test
// occluded views fused three ways), or classification of a saved cloud against a saved database.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <sys/stat.h>

#include <pcl/io/pcd_io.h>

#include <tricam/cli/cli.h>
#include <tricam/recognition/experiment.h>

namespace {

const char* kUsage =
    "usage: tricam-recognition [--json] [--out DIR] [--threads T] [--learn N] [--test M] [--objects FILE]\n"
    "                          [--descriptor cvfh|vfh|ourcvfh|esf] [--k K] [--pairs P] [--compare-descriptors]\n"
    "                          [--save-db FILE] [--dump DIR] [--occluder label|grey]\n"
    "       tricam-recognition --db FILE --classify CLOUD.pcd [--json]\n"
    "  Runs the recognition experiment on the virtual rig: N learning frames per object (unoccluded, default\n"
    "  50), M occluded test frames per object (default 40), three cases on the same rendered test frames:\n"
    "  (1) occlusion not detected, (2) detected and the occluded colours removed, (3) compensated from the\n"
    "  other CCD. --pairs P uses the first P pairs of the object set only. --out DIR writes the bar chart\n"
    "  (recognition.png) and the per-frame table (frames.csv); --dump DIR the first test frames as PNGs.\n"
    "  --occluder grey: a grey bar instead of one in the pair's label colours (a sensitivity check).\n"
    "  With --json one JSON object goes to stdout.\n"
    "  --classify: segments a PointXYZRGBA cloud (PCD) and classifies it against a saved database.\n";

std::string defaultObjects() {
  if (const char* d = std::getenv("TRICAM_DATA_DIR")) return std::string(d) + "/objects/objects.yaml";
  return std::string(TRICAM_DATA_DIR) + "/objects/objects.yaml";
}

class Progress {
 public:
  void operator()(int done, int total) {
    const auto now = std::chrono::steady_clock::now();
    if (done != total && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    const int width = 40, filled = total ? width * done / total : width;
    std::fprintf(stderr, "\r[%s%s] %d/%d frame sets", std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), done, total);
    if (done == total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  std::chrono::steady_clock::time_point last_{};
};

double loadAverage() {
  double l = -1;
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &l) != 1) l = -1;
    std::fclose(f);
  }
  return l;
}

void writeStats(tricam::cli::Json& j, const std::string& key, const tricam::recognition::CaseStats& s, bool confusion) {
  j.beginObject(key)
      .value("accuracy", s.accuracy)
      .value("correct", s.correct)
      .value("n", s.n)
      .value("ci_low", s.ci.lo)
      .value("ci_high", s.ci.hi)
      .value("pair_accuracy", s.pair_accuracy)
      .value("within_pair_accuracy", s.within_pair);
  if (confusion) {
    j.beginArray("confusion");
    for (const auto& row : s.confusion) {
      j.beginArray();
      for (int v : row) j.value("", v);
      j.endArray();
    }
    j.endArray();
  }
  j.endObject();
}

int classifyCloud(const tricam::cli::Args& args) {
  using namespace tricam::recognition;
  const Database db = Database::load(args.get("db"));
  Cloud cloud;
  const std::string path = args.get("classify");
  if (pcl::io::loadPCDFile(path, cloud) < 0) throw std::runtime_error(path + ": cannot read the cloud");
  const Cloud::Ptr obj = extractObject(cloud);
  View v;
  v.shape = shapeDescriptor(*obj, db.descriptor);
  v.colour = colourHistogram(*obj);
  const Classification c = KnnClassifier(db, args.getInt("k", 3)).classify(v);
  if (args.has("json")) {
    tricam::cli::Json j(std::cout);
    j.beginObject().value("label", db.labels[c.label]).value("distance", c.distance).value("points", obj->size()).endObject();
    std::cout << "\n";
  } else {
    std::cout << db.labels[c.label] << " (distance " << c.distance << ", " << obj->size() << " points)\n";
  }
  return 0;
}

void printTable(std::ostream& out, const tricam::recognition::ExperimentResult& r) {
  using namespace tricam::recognition;
  char buf[256];
  out << "objects " << r.labels.size() << " (" << r.pairs.size() << " pairs), learning views " << r.learn_frames
      << ", test views " << r.test_frames << ", descriptor " << toString(r.database.descriptor) << " + HS histogram\n";
  std::snprintf(buf, sizeof buf, "colour weight %.2f (leave-one-out on the learning views: %.3f), scales shape %.4g colour %.4g\n",
                r.database.colour_weight,
                r.weight_loo.empty() ? 0.0
                                     : r.weight_loo[static_cast<std::size_t>(std::lround(r.database.colour_weight * 20))],
                r.database.shape_scale, r.database.colour_scale);
  out << buf;
  out << "case                   | accuracy          95% Wilson      | pair    | within pair | shape only | colour only\n";
  const CaseStats shape = caseStats(r, shapePredictions(r));
  for (int c = 0; c < kCases; ++c) {
    const CaseStats s = caseStats(r, predictions(r, c)), col = caseStats(r, colourPredictions(r, c));
    std::snprintf(buf, sizeof buf, "%-22s | %5.1f%% (%3d/%3d) [%5.1f, %5.1f] | %5.1f%% | %6.1f%%     | %5.1f%%     | %5.1f%%\n",
                  caseLabel(c), 100 * s.accuracy, s.correct, s.n, 100 * s.ci.lo, 100 * s.ci.hi, 100 * s.pair_accuracy,
                  100 * s.within_pair, 100 * shape.accuracy, 100 * col.accuracy);
    out << buf;
  }
  const int pairs[3][2] = {{0, 1}, {1, 2}, {0, 2}};
  for (const auto& p : pairs) {
    const auto d = discordant(r, predictions(r, p[0]), predictions(r, p[1]));
    std::snprintf(buf, sizeof buf, "McNemar (%d) vs (%d): only (%d) right %d, only (%d) right %d, exact p = %.3g\n", p[0] + 1,
                  p[1] + 1, p[0] + 1, d.first, p[1] + 1, d.second, mcnemarExact(d.first, d.second));
    out << buf;
  }
  // Stratified by where the hidden band was planned relative to the label.
  for (int m = 0; m < 3; ++m) {
    int n = 0;
    int ok[kCases] = {0, 0, 0};
    for (const auto& t : r.tests) {
      if (static_cast<int>(t.mode) != m) continue;
      ++n;
      for (int c = 0; c < kCases; ++c) ok[c] += t.predicted[c] == t.object;
    }
    std::snprintf(buf, sizeof buf, "label %-7s hidden from the left CCD: %3d frames, correct %d / %d / %d\n",
                  toString(static_cast<BandMode>(m)), n, ok[0], ok[1], ok[2]);
    out << buf;
  }
  if (!r.comparison.empty()) {
    out << "descriptor | ms/view | learn LOO pair (shape) | learn LOO combined | weight | test pair (shape) | test (1) (2) (3)\n";
    for (const auto& s : r.comparison) {
      std::snprintf(buf, sizeof buf, "%-10s | %7.2f | %22.3f | %18.3f | %6.2f | %17.3f | %.3f %.3f %.3f\n", toString(s.descriptor),
                    s.ms_per_view, s.learn_loo_pair_shape, s.learn_loo_combined, s.colour_weight, s.test_pair_shape,
                    s.test_accuracy[0], s.test_accuracy[1], s.test_accuracy[2]);
      out << buf;
    }
  }
}

void writeOutputs(const std::string& dir, const tricam::recognition::ExperimentResult& r, std::ostream& log) {
  using namespace tricam::recognition;
  ::mkdir(dir.c_str(), 0755);
  std::vector<BarSeries> series(2);
  series[0] = {"object accuracy (95% Wilson)", {}, {}, {}, 0x1f77b4};
  series[1] = {"pair accuracy", {}, {}, {}, 0xaec7e8};
  std::vector<std::string> groups;
  for (int c = 0; c < kCases; ++c) {
    const CaseStats s = caseStats(r, predictions(r, c));
    series[0].value.push_back(s.accuracy);
    series[0].lo.push_back(s.ci.lo);
    series[0].hi.push_back(s.ci.hi);
    series[1].value.push_back(s.pair_accuracy);
    groups.push_back(caseLabel(c));
  }
  writeBarChart(dir + "/recognition.png", "Recognition rate of look-alike objects under occlusion (virtual rig)", groups,
                series, {0.5, 0.75, 0.925}, "paper: 50 / 75 / 92.5%");
  const std::string csv = dir + "/frames.csv";
  FILE* f = std::fopen(csv.c_str(), "w");
  if (!f) throw std::runtime_error(csv + ": cannot write");
  std::fprintf(f, "object,frame,yaw_deg,occluder_z,band,planned_label_hidden,target_points,left_occluded,segmented,"
                  "pred_no_detection,pred_detection,pred_compensation,pred_shape\n");
  for (const auto& t : r.tests)
    std::fprintf(f, "%s,%d,%.2f,%.3f,%s,%.2f,%d,%d,%d,%s,%s,%s,%s\n", r.labels[t.object].c_str(), t.frame, t.yaw_deg,
                 t.occluder_z, toString(t.mode), t.planned_patch_hidden, t.target_points, t.left_occluded_points,
                 t.segmented_points, t.predicted[0] < 0 ? "-" : r.labels[t.predicted[0]].c_str(),
                 t.predicted[1] < 0 ? "-" : r.labels[t.predicted[1]].c_str(),
                 t.predicted[2] < 0 ? "-" : r.labels[t.predicted[2]].c_str(),
                 t.predicted_shape < 0 ? "-" : r.labels[t.predicted_shape].c_str());
  std::fclose(f);
  log << "wrote " << dir << "/recognition.png and " << csv << "\n";
}

int runExperimentCli(const tricam::cli::Args& args) {
  using namespace tricam;
  using namespace tricam::recognition;
  const auto t0 = std::chrono::steady_clock::now();
  const double load0 = loadAverage();
  const ObjectSet set = ObjectSet::load(args.get("objects", defaultObjects()));
  ExperimentOptions opt;
  opt.learn = args.getInt("learn", 50);
  opt.test = args.getInt("test", 40);
  opt.threads = args.getInt("threads", 2);
  opt.k = args.getInt("k", 3);
  if (opt.learn < 2) throw cli::UsageError("--learn must be at least 2");
  if (opt.test < 1) throw cli::UsageError("--test must be at least 1");
  if (opt.threads < 1) throw cli::UsageError("--threads must be at least 1");
  if (opt.k < 1) throw cli::UsageError("--k must be at least 1");
  try {
    opt.descriptor = parseShapeDescriptor(args.get("descriptor", "cvfh"));
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(std::string("--descriptor: ") + e.what());
  }
  opt.compare_descriptors = args.has("compare-descriptors");
  const std::string occ = args.get("occluder", "label");
  if (occ != "label" && occ != "grey") throw cli::UsageError("--occluder: expected label or grey, got '" + occ + "'");
  opt.label_coloured_occluder = occ == "label";
  if (args.has("dump")) {
    opt.dump_dir = args.get("dump");
    ::mkdir(opt.dump_dir.c_str(), 0755);
  }
  const int pairs = args.getInt("pairs", static_cast<int>(set.pairs.size()));
  if (pairs < 1 || pairs > static_cast<int>(set.pairs.size()))
    throw cli::UsageError("--pairs must be between 1 and " + std::to_string(set.pairs.size()));
  for (std::size_t i = 0; i < set.objects.size(); ++i)
    if (set.objects[i].pair < pairs) opt.objects.push_back(static_cast<int>(i));
  Progress progress;
  opt.progress = [&](int d, int t) { progress(d, t); };
  const ExperimentResult r = runExperiment(set, opt);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double load1 = loadAverage();

  const bool json = args.has("json");
  std::ostream& out = json ? std::cerr : std::cout;
  printTable(out, r);
  char buf[160];
  std::snprintf(buf, sizeof buf, "wall time %.1f s (experiment %.1f s), %d threads, load average %.2f -> %.2f\n", wall,
                r.seconds, opt.threads, load0, load1);
  out << buf;
  if (args.has("save-db")) {
    r.database.save(args.get("save-db"));
    out << "database saved to " << args.get("save-db") << "\n";
  }
  if (args.has("out")) writeOutputs(args.get("out"), r, out);
  if (json) {
    cli::Json j(std::cout);
    j.beginObject();
    j.value("objects", r.labels.size()).value("learn_frames", r.learn_frames).value("test_frames", r.test_frames);
    j.value("descriptor", toString(r.database.descriptor)).value("colour_weight", r.database.colour_weight).value("k", opt.k);
    j.beginObject("cases");
    for (int c = 0; c < kCases; ++c) writeStats(j, caseKey(c), caseStats(r, predictions(r, c)), true);
    j.endObject();
    j.beginObject("baselines");
    writeStats(j, "shape_only", caseStats(r, shapePredictions(r)), false);
    for (int c = 0; c < kCases; ++c)
      writeStats(j, std::string("colour_only_") + caseKey(c), caseStats(r, colourPredictions(r, c)), false);
    j.endObject();
    j.beginObject("mcnemar");
    const int pr[3][2] = {{0, 1}, {1, 2}, {0, 2}};
    for (const auto& p : pr) {
      const auto d = discordant(r, predictions(r, p[0]), predictions(r, p[1]));
      j.beginObject(std::string(caseKey(p[0])) + "_vs_" + caseKey(p[1]))
          .value("only_first", d.first)
          .value("only_second", d.second)
          .value("p", mcnemarExact(d.first, d.second))
          .endObject();
    }
    j.endObject();
    j.beginArray("labels");
    for (const auto& l : r.labels) j.value("", l);
    j.endArray();
    if (!r.comparison.empty()) {
      j.beginArray("descriptor_comparison");
      for (const auto& s : r.comparison)
        j.beginObject()
            .value("descriptor", toString(s.descriptor))
            .value("ms_per_view", s.ms_per_view)
            .value("learn_loo_pair_shape", s.learn_loo_pair_shape)
            .value("learn_loo_combined", s.learn_loo_combined)
            .value("colour_weight", s.colour_weight)
            .value("test_pair_shape", s.test_pair_shape)
            .value("test_no_detection", s.test_accuracy[0])
            .value("test_detection", s.test_accuracy[1])
            .value("test_compensation", s.test_accuracy[2])
            .endObject();
      j.endArray();
    }
    j.value("wall_seconds", wall).value("threads", opt.threads).value("load_average_start", load0).value("load_average_end", load1);
    j.endObject();
    std::cout << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tricam;
  try {
    const cli::Args args(argc, argv, {"json", "compare-descriptors", "help"},
                         {"out", "threads", "learn", "test", "objects", "descriptor", "k", "pairs", "save-db", "db",
                          "classify", "dump", "occluder"});
    if (args.has("help")) {
      std::cout << kUsage;
      return 0;
    }
    if (!args.positional().empty()) throw cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    if (args.has("classify") != args.has("db")) throw cli::UsageError("--classify and --db go together");
    if (args.has("classify")) return classifyCloud(args);
    return runExperimentCli(args);
  } catch (const cli::UsageError& e) {
    std::cerr << "tricam-recognition: " << cli::errorMessage(e) << "\n" << kUsage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "tricam-recognition: " << cli::errorMessage(e) << "\n";
    return 1;
  }
}
