// tricam — the paper's recognition experiment on the virtual rig: the object set (data/objects/), learning
// views without occlusion, occluded test views fused three ways (occlusion not detected / detected and the
// colours removed / detected and compensated from the other CCD), and the statistics of the report.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include <tricam/recognition/recognition.h>
#include <tricam/sim/scene.h>

namespace tricam::recognition {

/// One object of the set: its parts (the main part first; composite objects name parts OBJECT.PART) and
/// the colour of its label patch (the main part's first patch).
struct ObjectSpec {
  std::string name;
  int pair = -1;  ///< index into ObjectSet::pairs; the pair's name is the object name without "_a"/"_b"
  std::vector<sim::SceneObject> parts;
  Eigen::Vector3f label_rgb = Eigen::Vector3f::Zero();
};

/** \brief The object set: a scene file (data/objects/objects.yaml) with a `table`, an `occluder` (the bar),
 * optional household occluders (objects named `household.NAME`, boxes, cylinders or spheres) and the
 * objects. Throws sim::SceneError naming the file for a missing table, occluder, label patch, a household
 * occluder of another shape, or a pair that does not have exactly two members. */
struct ObjectSet {
  sim::Scene base;  ///< rig, light, sensor models, seed; objects cleared
  sim::SceneObject table, occluder;
  std::vector<sim::SceneObject> household;  ///< in the file's order; used by OccluderCondition::kHousehold
  std::vector<ObjectSpec> objects;
  std::vector<std::string> pairs;
  static ObjectSet load(const std::string& path);
};

/// The three fusion cases of the paper, in its order.
enum Case { kNoDetection = 0, kDetection = 1, kCompensation = 2 };
constexpr int kCases = 3;
const char* caseKey(int c);    ///< "no_detection", "detection", "compensation"
const char* caseLabel(int c);  ///< "(1) not detected", …

/** \brief What stands in front of the object in a test condition. Every condition renders the same test
 * poses and the same bar placements; only the occluder's colour differs.
 * - kLabel: the bar takes one of the pair's two label colours, alternating every 4 frames, so half the
 *   frames have a bar in the object's own label colour (a missed occlusion paints the right label) and half
 *   in the partner's (a missed occlusion paints a plausible wrong label).
 * - kGrey: the set file's occluder colour (grey): a missed occlusion paints no label colour at all.
 * - kHousehold: the set file's household occluders (textured with its photo textures) in turn, placed
 *   0.45–0.70 m from the ToF camera at the label's height, hiding the planned band as the bar does. */
enum class OccluderCondition { kLabel = 0, kGrey = 1, kHousehold = 2 };
const char* toString(OccluderCondition c);  ///< "label", "grey", "household"
/// Parses "label", "grey" or "household"; throws std::invalid_argument naming the accepted values.
OccluderCondition parseOccluderCondition(const std::string& s);

/** \brief Which colour camera the occluder hides the planned band from. kLeft: one occluder left of the band
 * hides it from the left CCD, the right CCD sees it (compensation can recover it). kRight: one occluder right
 * of the band hides it from the right CCD; the left (primary) CCD still colours it. kBoth: one occluder on
 * each side, the band between them seen by the ToF camera only, so nothing can compensate. kMixed (an
 * option only): left, right, both in turn, frame by frame. */
enum class Hide { kLeft = 0, kRight = 1, kBoth = 2, kMixed = 3 };
const char* toString(Hide h);  ///< "left", "right", "both", "mixed"
/// Parses left|right|both|mixed; throws std::invalid_argument naming the accepted values.
Hide parseHide(const std::string& s);

/// The occluder's colour in one test frame.
enum class BarColour { kOwn = 0, kPartner = 1, kGrey = 2, kHousehold = 3 };
const char* toString(BarColour b);  ///< "own", "partner", "grey", "household"

struct ExperimentOptions {
  int learn = 50;   ///< learning frames per object (unoccluded, yaw −60° … 60°)
  int test = 40;    ///< test frames per object (occluded, yaw between the learning yaws)
  int threads = 2;  ///< worker threads, each rendering and processing whole objects
  int k = 3;        ///< k of the k-NN vote
  /// CVFH: the best leave-one-out pair accuracy (shape only) on the learning views together with ESF, and
  /// deterministic (PCL's ESF seeds rand() with the clock); see recognition/README.md for the comparison.
  ShapeDescriptor descriptor = ShapeDescriptor::kCVFH;
  std::vector<int> objects;           ///< subset of the set (indices), empty = all
  bool compare_descriptors = false;   ///< also compute VFH, CVFH, OUR-CVFH and ESF on every view
  /// The test conditions, each with `test` frames per object on the same poses (see OccluderCondition).
  std::vector<OccluderCondition> conditions{OccluderCondition::kLabel, OccluderCondition::kGrey};
  /// Every test yaw is at least this far from every learning yaw (capped at half a learning step, where the
  /// test yaw sits at the midpoint between two learning yaws).
  float min_yaw_gap_deg = 1.2f;
  Hide hide = Hide::kLeft;  ///< which CCD the occluder hides the band from
  SegmentationParams segmentation;
  ShapeParams shape;
  std::function<void(int done, int total)> progress;  ///< called after every frame set (any thread, serialised)
  /// If set: the first `dump_frames` test frames of every object are written there as PNGs (the left CCD
  /// image, and the fused colour of the three cases as ToF-sized images, the segmented object outlined).
  std::string dump_dir;
  int dump_frames = 4;
};

/// Where the hidden band was planned relative to the label patch in a test frame.
enum class BandMode { kFull = 0, kPartial = 1, kNone = 2 };
const char* toString(BandMode m);

struct TestFrame {
  int object = -1, frame = -1;
  OccluderCondition condition = OccluderCondition::kLabel;
  BarColour bar = BarColour::kGrey;
  Hide hide = Hide::kLeft;  ///< left, right or both in this frame (never kMixed)
  float yaw_deg = 0, occluder_z = 0;
  std::string occluder;  ///< the household occluder(s) in front ("mug", "mug+box"); "bar" otherwise
  BandMode mode = BandMode::kNone;
  float planned_patch_hidden = 0;  ///< planned fraction of the patch's width inside the band hidden from the left CCD
  int target_points = 0;           ///< ToF points on the object (ground truth)
  int left_occluded_points = 0;    ///< of those, hidden from the left CCD (ground truth)
  int right_occluded_points = 0;   ///< of those, hidden from the right CCD (ground truth)
  int segmented_points = 0;
  std::array<int, kCases> predicted{{-1, -1, -1}};
  int predicted_shape = -1;                          ///< shape-only baseline (same in every case)
  std::array<int, kCases> predicted_colour{{-1, -1, -1}};  ///< colour-only baseline
  std::array<int, kCases> coloured_points{{0, 0, 0}};     ///< segmented points with a valid colour
};

/// Per-descriptor scores of the comparison (ExperimentOptions::compare_descriptors).
struct DescriptorScore {
  ShapeDescriptor descriptor;
  double ms_per_view = 0;        ///< mean descriptor time (shape only, one thread)
  double learn_loo_pair_shape = 0;   ///< leave-one-out pair accuracy on the learning views, shape only
  double learn_loo_combined = 0;     ///< leave-one-out object accuracy, combined with the weight it chooses
  float colour_weight = 0;
  double test_pair_shape = 0;    ///< pair accuracy on the test views (first condition), shape only
  std::array<double, kCases> test_accuracy{{0, 0, 0}};
};

struct ExperimentResult {
  std::vector<std::string> labels;  ///< object names (database labels)
  std::vector<int> pair_of;         ///< label → pair index
  std::vector<std::string> pairs;
  Database database;
  std::vector<float> weight_candidates;
  std::vector<double> weight_loo;  ///< leave-one-out accuracy of each candidate (learning views only)
  int loo_exclude = 2;             ///< neighbouring views of the same object left out with the held-out one
  std::vector<TestFrame> tests;
  std::vector<DescriptorScore> comparison;
  int learn_frames = 0, test_frames = 0;  ///< test_frames: over all conditions
  std::vector<OccluderCondition> conditions;
  /// Thread-seconds spent rendering, fusing and describing the test frames of each condition (same order as
  /// `conditions`); the learning frames are shared by all conditions and counted in `learn_seconds`.
  std::vector<double> condition_seconds;
  double learn_seconds = 0;
  float min_yaw_gap_deg = 0;  ///< the smallest distance of any test yaw from any learning yaw (measured)
  double seconds = 0;  ///< wall time of runExperiment (rendering included)
};

/// A copy of `r` with only the test frames for which `keep` is true (statistics of one half or condition).
ExperimentResult subset(const ExperimentResult& r, const std::function<bool(const TestFrame&)>& keep);

/** \brief Runs the experiment: renders every learning and test frame set once, segments and describes
 * each view, builds the database (scales and colour weight from the learning views only: leave-one-out,
 * ExperimentResult::loo_exclude), and classifies every test view in the three cases. */
ExperimentResult runExperiment(const ObjectSet& set, const ExperimentOptions& options);

// ---- statistics

struct Interval {
  double lo = 0, hi = 0;
};
/// Wilson score interval for k successes out of n (z = 1.96: 95 %).
Interval wilson(int k, int n, double z = 1.959964);
/// Exact two-sided McNemar test (binomial on the discordant pairs b, c).
double mcnemarExact(int b, int c);

struct CaseStats {
  int n = 0, correct = 0, pair_correct = 0;
  double accuracy = 0, pair_accuracy = 0, within_pair = 0;
  Interval ci;
  std::vector<std::vector<int>> confusion;  ///< [true][predicted]
};
/// Statistics of predictions (one per test frame) against the frames' objects.
CaseStats caseStats(const ExperimentResult& r, const std::vector<int>& predicted);
std::vector<int> predictions(const ExperimentResult& r, int c);        ///< combined, case c
std::vector<int> shapePredictions(const ExperimentResult& r);
std::vector<int> colourPredictions(const ExperimentResult& r, int c);
/// Discordant counts between two prediction sets: b = only `a` right, c = only `b` right.
std::pair<int, int> discordant(const ExperimentResult& r, const std::vector<int>& a, const std::vector<int>& b);

/// A grouped bar chart PNG (OpenCV drawing): groups × series values in [0, 1], optional interval whiskers
/// (lo/hi per value, empty = none) and horizontal reference marks per group (NaN = none). Throws
/// std::runtime_error naming the file on failure.
struct BarSeries {
  std::string label;
  std::vector<double> value, lo, hi;
  unsigned rgb = 0x1f77b4;
};
void writeBarChart(const std::string& path, const std::string& title, const std::vector<std::string>& groups,
                   const std::vector<BarSeries>& series, const std::vector<double>& reference,
                   const std::string& reference_label);

}  // namespace tricam::recognition
