// tricam-recognition: the paper's recognition experiment on the virtual rig (learn unoccluded views, test
// occluded views fused three ways), or classification of a saved cloud against a saved database.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <system_error>

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>

#include <tricam/cli/cli.h>
#include <tricam/recognition/experiment.h>

namespace {

const char* kUsage =
    "usage: tricam-recognition [--json] [--out DIR] [--threads T] [--learn N] [--test M] [--objects FILE]\n"
    "                          [--descriptor cvfh|vfh|ourcvfh|esf] [--k K] [--pairs P] [--compare-descriptors]\n"
    "                          [--save-db FILE] [--dump DIR] [--occluder label,grey,household]\n"
    "                          [--hide left|right|both|mixed]\n"
    "       tricam-recognition --db FILE --classify CLOUD.pcd [--json]\n"
    "  Runs the recognition experiment on the virtual rig: N learning frames per object (unoccluded, default\n"
    "  50), M occluded test frames per object (default 40), three cases on the same rendered test frames:\n"
    "  (1) occlusion not detected, (2) detected and the occluded colours removed, (3) compensated from the\n"
    "  other CCD. --pairs P uses the first P pairs of the object set only. --out DIR writes the bar chart\n"
    "  (recognition.png) and the per-frame table (frames.csv); --dump DIR the first test frames as PNGs.\n"
    "  --occluder: the test conditions, a comma-separated list (default label,grey): label = a bar in one of\n"
    "  the pair's label colours (own and partner alternating every 4 frames, reported by half), grey = a grey\n"
    "  bar, household = the object set's household occluders (household.NAME) in turn; every condition uses\n"
    "  the same object poses and planned bands. --hide: the CCD the occluder hides the\n"
    "  band from (default left; both = one occluder each side, the band seen by the ToF camera only; mixed =\n"
    "  left, right, both in turn, reported per placement).\n"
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

const int kCasePairs[3][2] = {{0, 1}, {1, 2}, {0, 2}};

void writeMcnemar(tricam::cli::Json& j, const tricam::recognition::ExperimentResult& r) {
  using namespace tricam::recognition;
  j.beginObject("mcnemar");
  for (const auto& p : kCasePairs) {
    const auto d = discordant(r, predictions(r, p[0]), predictions(r, p[1]));
    j.beginObject(std::string(caseKey(p[0])) + "_vs_" + caseKey(p[1]))
        .value("only_first", d.first)
        .value("only_second", d.second)
        .value("p", mcnemarExact(d.first, d.second))
        .endObject();
  }
  j.endObject();
}

tricam::recognition::ExperimentResult conditionSubset(const tricam::recognition::ExperimentResult& r,
                                                      tricam::recognition::OccluderCondition c) {
  return subset(r, [c](const tricam::recognition::TestFrame& t) { return t.condition == c; });
}

/// Cases with confusion matrices, baselines and McNemar counts of one condition's frames.
void writeConditionStats(tricam::cli::Json& j, const tricam::recognition::ExperimentResult& r) {
  using namespace tricam::recognition;
  j.value("test_frames", r.tests.size());
  j.beginObject("cases");
  for (int c = 0; c < kCases; ++c) writeStats(j, caseKey(c), caseStats(r, predictions(r, c)), true);
  j.endObject();
  j.beginObject("baselines");
  writeStats(j, "shape_only", caseStats(r, shapePredictions(r)), false);
  for (int c = 0; c < kCases; ++c)
    writeStats(j, std::string("colour_only_") + caseKey(c), caseStats(r, colourPredictions(r, c)), false);
  j.endObject();
  writeMcnemar(j, r);
}

int classifyCloud(const tricam::cli::Args& args) {
  using namespace tricam::recognition;
  const int k = args.getInt("k", 3);
  if (k < 1) throw tricam::cli::UsageError("--k must be at least 1");
  std::error_code ec;
  if (std::filesystem::is_directory(args.get("db"), ec))  // Database::load names a missing or unreadable file
    throw std::runtime_error(args.get("db") + ": a directory, not a database file");
  const Database db = Database::load(args.get("db"));
  const std::string path = args.get("classify");
  // The header first (a file whose data fits it): PCL's reader crashes on the data of a header without fields.
  pcl::PCLPointCloud2 blob = tricam::cli::checkPcdFile(path);
  pcl::PCDReader reader;
  auto has = [&](const char* name) {
    return std::any_of(blob.fields.begin(), blob.fields.end(), [&](const pcl::PCLPointField& f) { return f.name == name; });
  };
  for (const char* field : {"x", "y", "z"})
    if (!has(field)) throw std::runtime_error(path + ": no field '" + field + "' (needs x, y, z and rgb or rgba)");
  if (!has("rgba") && !has("rgb")) throw std::runtime_error(path + ": no field 'rgb' or 'rgba' (the colour histogram needs it)");
  if (static_cast<std::size_t>(blob.width) * blob.height == 0) throw std::runtime_error(path + ": the cloud is empty (0 points)");
  int rc = -1;
  try {
    rc = reader.read(path, blob);
  } catch (const std::exception&) {  // PCL's parser throws on some malformed lines (std::out_of_range)
    rc = -1;
  }
  if (rc < 0)
    throw std::runtime_error(path + ": cannot read it as a PCD file (the point data is truncated or damaged)");
  Cloud cloud;
  pcl::fromPCLPointCloud2(blob, cloud);
  View v;
  Cloud::Ptr obj;
  try {
    obj = extractObject(cloud);
    v.shape = shapeDescriptor(*obj, db.descriptor);
    v.colour = colourHistogram(*obj);
  } catch (const std::exception& e) {  // segmentation and descriptors name no file
    throw std::runtime_error(path + ": " + tricam::cli::errorMessage(e));
  }
  const Classification c = KnnClassifier(db, k).classify(v);
  if (args.has("json")) {
    tricam::cli::Json j(std::cout);
    j.beginObject().value("label", db.labels[c.label]).value("distance", c.distance).value("points", obj->size()).endObject();
    std::cout << "\n";
  } else {
    std::cout << db.labels[c.label] << " (distance " << c.distance << ", " << obj->size() << " points)\n";
  }
  return 0;
}

/// One row of the headline table: the test frames of one bar colour, or a whole condition.
struct Row {
  std::string key, label, hide;
  std::function<bool(const tricam::recognition::TestFrame&)> keep;
};

/// The design of a condition in words (the label of its one-number summary).
std::string design(tricam::recognition::OccluderCondition c) {
  using tricam::recognition::OccluderCondition;
  return c == OccluderCondition::kLabel ? "bar in a label colour of the pair, own and partner alternating every 4 frames"
         : c == OccluderCondition::kGrey
             ? "grey bar"
             : "household occluders (mug, bottle, box, blob, chair leg in turn; photo textures) at 0.45-0.70 m";
}

/// The rows: per condition (label: own-colour half, partner-colour half, both; grey), and per placement
/// (hidden from the left / right / both CCDs) when the frames mix placements.
std::vector<Row> headlineRows(const tricam::recognition::ExperimentResult& r) {
  using namespace tricam::recognition;
  std::vector<Hide> placements;
  for (const auto& t : r.tests)
    if (std::find(placements.begin(), placements.end(), t.hide) == placements.end()) placements.push_back(t.hide);
  std::sort(placements.begin(), placements.end());
  std::vector<Row> rows;
  for (const Hide h : placements) {
    const std::string prefix = placements.size() > 1 ? std::string(toString(h)) + ": " : std::string();
    const std::string key = placements.size() > 1 ? std::string(toString(h)) + "." : std::string();
    auto add = [&](const std::string& k, const std::string& label, std::function<bool(const TestFrame&)> keep) {
      rows.push_back({key + k, prefix + label, toString(h), [h, keep](const TestFrame& t) { return t.hide == h && keep(t); }});
    };
    for (const OccluderCondition c : r.conditions) {
      if (c == OccluderCondition::kLabel) {
        add("own_colour", "bar in the object's own label colour", [](const TestFrame& t) { return t.bar == BarColour::kOwn; });
        add("partner_colour", "bar in the partner's label colour",
            [](const TestFrame& t) { return t.bar == BarColour::kPartner; });
        add("label_summary", "summary: both halves together",
            [](const TestFrame& t) { return t.condition == OccluderCondition::kLabel; });
      } else if (c == OccluderCondition::kGrey) {
        add("grey", "grey bar", [](const TestFrame& t) { return t.bar == BarColour::kGrey; });
      } else {
        add("household", "household occluder", [](const TestFrame& t) { return t.bar == BarColour::kHousehold; });
      }
    }
  }
  return rows;
}

void printHeadline(std::ostream& out, const tricam::recognition::ExperimentResult& r, tricam::recognition::Hide hide) {
  using namespace tricam::recognition;
  char buf[320];
  out << "objects " << r.labels.size() << " (" << r.pairs.size() << " pairs), learning views " << r.learn_frames
      << ", test views " << r.test_frames << " (" << r.conditions.size() << " condition(s) on the same poses), descriptor "
      << toString(r.database.descriptor) << " + HS histogram\n";
  std::snprintf(buf, sizeof buf, "colour weight %.2f (leave-one-out on the learning views: %.3f), scales shape %.4g colour %.4g\n",
                r.database.colour_weight,
                r.weight_loo.empty() ? 0.0
                                     : r.weight_loo[static_cast<std::size_t>(std::lround(r.database.colour_weight * 20))],
                r.database.shape_scale, r.database.colour_scale);
  out << buf;
  std::snprintf(buf, sizeof buf, "minimum yaw gap between a test view and any learning view: %.2f deg\n", r.min_yaw_gap_deg);
  out << buf;
  static const char* kHideText[] = {"the left CCD", "the right CCD", "both CCDs (one occluder each side)",
                                    "the left, the right, both CCDs in turn"};
  out << "the occluder hides the planned band from " << kHideText[static_cast<int>(hide)] << "\n";
  out << "accuracy [95% Wilson] per case; exact McNemar p between the cases on the same frames\n";
  std::snprintf(buf, sizeof buf, "%-38s | %6s | %-22s | %-22s | %-22s | %-8s %-8s %-8s\n", "test frames", "frames",
                caseLabel(0), caseLabel(1), caseLabel(2), "(1)v(2)", "(2)v(3)", "(1)v(3)");
  out << buf;
  for (const Row& row : headlineRows(r)) {
    const ExperimentResult s = subset(r, row.keep);
    std::string line;
    std::snprintf(buf, sizeof buf, "%-38s | %6zu", row.label.c_str(), s.tests.size());
    line += buf;
    for (int c = 0; c < kCases; ++c) {
      const CaseStats st = caseStats(s, predictions(s, c));
      std::snprintf(buf, sizeof buf, " | %5.1f%% [%5.1f, %5.1f]  ", 100 * st.accuracy, 100 * st.ci.lo, 100 * st.ci.hi);
      line += buf;
    }
    line += " |";
    for (const auto& p : kCasePairs) {
      const auto d = discordant(s, predictions(s, p[0]), predictions(s, p[1]));
      std::snprintf(buf, sizeof buf, " %-8.2g", mcnemarExact(d.first, d.second));
      line += buf;
    }
    out << line << "\n";
  }
  for (std::size_t c = 0; c < r.conditions.size(); ++c) {
    std::snprintf(buf, sizeof buf, "condition %-5s: %.1f thread-s rendering/fusing/describing its test frames\n",
                  toString(r.conditions[c]), r.condition_seconds[c]);
    out << buf;
  }
  std::snprintf(buf, sizeof buf, "learning frames (shared by all conditions): %.1f thread-s\n", r.learn_seconds);
  out << buf;
}

/// The detailed statistics of one condition: baselines, McNemar counts, band placements, confusion.
void printTable(std::ostream& out, const tricam::recognition::ExperimentResult& r) {
  using namespace tricam::recognition;
  char buf[256];
  out << "case                   | accuracy          95% Wilson      | pair    | within pair | shape only | colour only\n";
  const CaseStats shape = caseStats(r, shapePredictions(r));
  for (int c = 0; c < kCases; ++c) {
    const CaseStats s = caseStats(r, predictions(r, c)), col = caseStats(r, colourPredictions(r, c));
    std::snprintf(buf, sizeof buf, "%-22s | %5.1f%% (%3d/%3d) [%5.1f, %5.1f] | %5.1f%% | %6.1f%%     | %5.1f%%     | %5.1f%%\n",
                  caseLabel(c), 100 * s.accuracy, s.correct, s.n, 100 * s.ci.lo, 100 * s.ci.hi, 100 * s.pair_accuracy,
                  100 * s.within_pair, 100 * shape.accuracy, 100 * col.accuracy);
    out << buf;
  }
  for (const auto& p : kCasePairs) {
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
    std::snprintf(buf, sizeof buf, "label %-7s in the planned band: %3d frames, correct %d / %d / %d\n",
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
  tricam::cli::ensureDirectory(dir);
  // One group per headline row, one bar per case (95 % Wilson whiskers).
  const unsigned colours[kCases] = {0xd62728, 0xff7f0e, 0x2ca02c};
  std::vector<BarSeries> series(kCases);
  for (int c = 0; c < kCases; ++c) series[c] = {caseLabel(c), {}, {}, {}, colours[c]};
  std::vector<std::string> groups;
  std::vector<double> reference;
  for (const Row& row : headlineRows(r)) {
    const ExperimentResult s = subset(r, row.keep);
    for (int c = 0; c < kCases; ++c) {
      const CaseStats st = caseStats(s, predictions(s, c));
      series[c].value.push_back(st.accuracy);
      series[c].lo.push_back(st.ci.lo);
      series[c].hi.push_back(st.ci.hi);
    }
    groups.push_back(row.key);
    reference.push_back(std::nan(""));
  }
  writeBarChart(dir + "/recognition.png", "Recognition of look-alike objects under occlusion, by occluder colour (virtual rig)",
                groups, series, reference, "");
  const std::string csv = dir + "/frames.csv";
  FILE* f = std::fopen(csv.c_str(), "w");
  if (!f) throw std::runtime_error(csv + ": cannot write");
  std::fprintf(f, "condition,bar,occluder,hide,object,frame,yaw_deg,occluder_z,band,planned_label_hidden,target_points,left_occluded,right_occluded,"
                  "segmented,"
                  "pred_no_detection,pred_detection,pred_compensation,pred_shape\n");
  for (const auto& t : r.tests)
    std::fprintf(f, "%s,%s,%s,%s,%s,%d,%.2f,%.3f,%s,%.2f,%d,%d,%d,%d,%s,%s,%s,%s\n", toString(t.condition), toString(t.bar),
                 t.occluder.c_str(), toString(t.hide),
                 r.labels[t.object].c_str(), t.frame, t.yaw_deg,
                 t.occluder_z, toString(t.mode), t.planned_patch_hidden, t.target_points, t.left_occluded_points,
                 t.right_occluded_points,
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
  opt.conditions.clear();
  std::stringstream occ(args.get("occluder", "label,grey"));
  for (std::string item; std::getline(occ, item, ',');) {
    OccluderCondition c;
    try {
      c = parseOccluderCondition(item);
    } catch (const std::invalid_argument& e) {
      throw cli::UsageError(std::string("--occluder: ") + e.what());
    }
    if (std::find(opt.conditions.begin(), opt.conditions.end(), c) != opt.conditions.end())
      throw cli::UsageError("--occluder: '" + item + "' given twice");
    opt.conditions.push_back(c);
  }
  if (opt.conditions.empty()) throw cli::UsageError("--occluder: no condition given");
  try {
    opt.hide = parseHide(args.get("hide", "left"));
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(std::string("--hide: ") + e.what());
  }
  const int pairs = args.getInt("pairs", static_cast<int>(set.pairs.size()));
  if (pairs < 1 || pairs > static_cast<int>(set.pairs.size()))
    throw cli::UsageError("--pairs must be between 1 and " + std::to_string(set.pairs.size()));
  for (std::size_t i = 0; i < set.objects.size(); ++i)
    if (set.objects[i].pair < pairs) opt.objects.push_back(static_cast<int>(i));
  // The outputs' directories before the experiment, so that one that cannot be created fails at once.
  if (args.has("dump")) {
    opt.dump_dir = args.get("dump");
    cli::ensureDirectory(opt.dump_dir);
  }
  if (args.has("out")) cli::ensureDirectory(args.get("out"));
  if (args.has("save-db")) cli::ensureParentDirectory(args.get("save-db"));
  Progress progress;
  opt.progress = [&](int d, int t) { progress(d, t); };
  const ExperimentResult r = runExperiment(set, opt);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double load1 = loadAverage();

  const bool json = args.has("json");
  std::ostream& out = json ? std::cerr : std::cout;
  printHeadline(out, r, opt.hide);
  for (const OccluderCondition c : r.conditions) {
    out << "\n-- condition " << toString(c) << " (" << design(c) << ")\n";
    printTable(out, conditionSubset(r, c));
  }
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
    j.value("min_yaw_gap_deg", r.min_yaw_gap_deg).value("hide", toString(opt.hide));
    // The one-number summary: the first condition, all its frames, with its design.
    const ExperimentResult first = conditionSubset(r, r.conditions[0]);
    j.beginObject("summary").value("condition", toString(r.conditions[0])).value("design", design(r.conditions[0]));
    writeConditionStats(j, first);
    j.endObject();
    j.beginArray("rows");
    for (const Row& row : headlineRows(r)) {
      const ExperimentResult s = subset(r, row.keep);
      j.beginObject().value("row", row.key).value("label", row.label).value("hide", row.hide).value("frames", s.tests.size());
      j.beginObject("cases");
      for (int c = 0; c < kCases; ++c) writeStats(j, caseKey(c), caseStats(s, predictions(s, c)), false);
      j.endObject();
      writeMcnemar(j, s);
      j.endObject();
    }
    j.endArray();
    j.beginArray("conditions");
    for (std::size_t c = 0; c < r.conditions.size(); ++c) {
      j.beginObject().value("condition", toString(r.conditions[c])).value("design", design(r.conditions[c]));
      j.value("thread_seconds", r.condition_seconds[c]);
      writeConditionStats(j, conditionSubset(r, r.conditions[c]));
      j.endObject();
    }
    j.endArray();
    j.value("learn_thread_seconds", r.learn_seconds);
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
  return cli::run("tricam-recognition", kUsage, [&]() -> int {
    const cli::Args args(argc, argv, {"json", "compare-descriptors", "help"},
                         {"out", "threads", "learn", "test", "objects", "descriptor", "k", "pairs", "save-db", "db",
                          "classify", "dump", "occluder", "hide"});
    if (args.has("help")) {
      std::cout << kUsage;
      return 0;
    }
    if (!args.positional().empty()) throw cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    if (args.has("classify") != args.has("db")) throw cli::UsageError("--classify and --db go together");
    if (args.has("classify")) return classifyCloud(args);
    return runExperimentCli(args);
  });
}
