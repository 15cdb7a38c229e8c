// Tests of the recognition module: segmentation, descriptors, the database file, the k-NN classifier, the
// statistics and a reduced run of the experiment.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include <tricam/cloud/cloud.h>
#include <tricam/core/fusion.h>
#include <tricam/recognition/experiment.h>
#include <tricam/sim/virtual_rig.h>

using namespace tricam;
using namespace tricam::recognition;

namespace {

const std::string kObjects = std::string(TRICAM_DATA_DIR) + "/objects/objects.yaml";

std::string tempPath(const std::string& name) { return ::testing::TempDir() + "/" + name; }

pcl::PointXYZRGBA point(float x, float y, float z, std::uint8_t r = 200, std::uint8_t g = 200, std::uint8_t b = 200,
                        std::uint8_t a = 255) {
  pcl::PointXYZRGBA p;
  p.x = x, p.y = y, p.z = z;
  p.r = r, p.g = g, p.b = b, p.a = a;
  return p;
}

/// A table (y = 0.2, the plane) with a vertical 0.1 × 0.2 m "object" face at z = 1.0 standing on it, points
/// every 5 mm; `gap` removes the object's points with |x| < gap (an occluder in front splits it in two).
Cloud tableScene(float gap = 0.f, bool object = true) {
  Cloud c;
  for (float z = 0.76f; z < 1.38f; z += 0.005f)
    for (float x = -0.3f; x < 0.3f; x += 0.005f) c.push_back(point(x, 0.2f, z, 120, 80, 40));
  if (object)
    for (float y = 0.0f; y < 0.19f; y += 0.005f)
      for (float x = -0.05f; x <= 0.05f; x += 0.005f)
        if (std::abs(x) >= gap) c.push_back(point(x, y, 1.0f, 220, 30, 20));
  return c;
}

/// Renders frame 0 of one object of the set (at yaw `yaw_deg`), optionally with the occluder at
/// `occluder_x`, and returns the fused cloud (compensated) and the ground-truth object of every pixel.
struct Rendered {
  Cloud cloud;
  std::vector<int> object;  ///< ground truth per ToF pixel: scene object index (−1 none)
  int first_part = 0;
};

Rendered render(const ObjectSet& set, int obj, bool with_occluder, float occluder_x = -0.03f) {
  sim::Scene s = set.base;
  s.frames = 1;
  s.objects = {set.table};
  if (with_occluder) {
    sim::SceneObject occ = set.occluder;
    occ.shape.pose.translation().x() = occluder_x;
    occ.material.color = Eigen::Vector3f(0.9f, 0.1f, 0.1f);
    s.objects.push_back(occ);
  }
  Rendered r;
  r.first_part = static_cast<int>(s.objects.size());
  for (const auto& p : set.objects[obj].parts) s.objects.push_back(p);
  sim::VirtualRig rig(s, 2);
  sim::FrameSet fs;
  sim::GroundTruth truth;
  rig.render(0, fs, &truth);
  Fuser fuser(rig.rig());
  FusedFrame fused;
  fuser.allocate(fused);
  fuser.fuse(fs.xyz(), fs.imageViews(), fused);
  toPointCloud(fs.xyz(), fused, r.cloud);
  r.object = truth.tof.object;
  return r;
}

int findObject(const ObjectSet& set, const std::string& name) {
  for (std::size_t i = 0; i < set.objects.size(); ++i)
    if (set.objects[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace

// ---- segmentation

TEST(Segmentation, FindsTheObjectStandingOnTheTable) {
  const Cloud c = tableScene();
  const std::vector<int> idx = segmentObject(c);
  // 21 × 38 object points; none of the table's (y = 0.2) survives the plane removal.
  EXPECT_NEAR(static_cast<double>(idx.size()), 21.0 * 38.0, 21.0 * 3);
  for (int i : idx) EXPECT_LT(c[i].y, 0.19f);
}

TEST(Segmentation, MergesAnObjectSplitByAnOccluderAndIgnoresADistractor) {
  Cloud c = tableScene(0.02f);
  // A distractor 0.25 m to the side: a cluster of its own, farther from the ROI centre, not merged.
  for (float y = 0.05f; y < 0.19f; y += 0.005f)
    for (float x = 0.25f; x <= 0.29f; x += 0.005f) c.push_back(point(x, y, 1.0f));
  const std::vector<int> idx = segmentObject(c);
  int left = 0, right = 0, distractor = 0;
  for (int i : idx) {
    if (c[i].x > 0.2f) ++distractor;
    else if (c[i].x < 0) ++left;
    else ++right;
  }
  EXPECT_GT(left, 100);
  EXPECT_GT(right, 100);
  EXPECT_EQ(distractor, 0);
}

TEST(Segmentation, NoObjectIsAClearError) {
  EXPECT_THROW(segmentObject(Cloud()), SegmentationError);
  EXPECT_THROW(segmentObject(tableScene(0.f, false)), SegmentationError);  // only the table
  Cloud far;
  for (int i = 0; i < 500; ++i) far.push_back(point(0.f, 0.f, 3.f + 0.001f * i));  // outside the ROI
  try {
    segmentObject(far);
    FAIL() << "no error";
  } catch (const SegmentationError& e) {
    EXPECT_NE(std::string(e.what()).find("region of interest"), std::string::npos) << e.what();
  }
}

TEST(Segmentation, IsolatesTheRenderedObjectBehindAnOccluder) {
  const ObjectSet set = ObjectSet::load(kObjects);
  const int obj = findObject(set, "cereal_a");
  ASSERT_GE(obj, 0);
  const Rendered r = render(set, obj, true);
  const std::vector<int> idx = segmentObject(r.cloud);
  int on_object = 0, truth_points = 0;
  for (int i : idx) on_object += r.object[i] >= r.first_part;
  for (int o : r.object) truth_points += o >= r.first_part;
  ASSERT_GT(truth_points, 200);
  EXPECT_GE(on_object, 0.97 * idx.size()) << "precision";       // not the occluder, not the table
  EXPECT_GE(on_object, 0.85 * truth_points) << "recall";        // the object's visible points, both sides
}

// ---- descriptors

TEST(Descriptors, IdenticalCloudsGiveIdenticalDescriptors) {
  const Cloud c = tableScene();
  const Cloud::Ptr a = extractObject(c), b = extractObject(Cloud(c));
  for (ShapeDescriptor d : {ShapeDescriptor::kVFH, ShapeDescriptor::kCVFH, ShapeDescriptor::kOURCVFH}) {
    const auto da = shapeDescriptor(*a, d), db = shapeDescriptor(*b, d);
    ASSERT_EQ(static_cast<int>(da.size()), descriptorSize(d)) << toString(d);
    EXPECT_EQ(da, db) << toString(d);
  }
  EXPECT_EQ(shapeDescriptor(*a, ShapeDescriptor::kESF).size(), 640u);
  EXPECT_EQ(colourHistogram(*a), colourHistogram(*b));
}

TEST(Descriptors, ColourHistogramUsesValidColoursOnly) {
  Cloud c;
  c.push_back(point(0, 0, 1, 255, 0, 0));        // red: hue bin 0, most saturated bin
  c.push_back(point(0, 0, 1, 0, 0, 255, 0));     // alpha 0: no colour, ignored
  c.push_back(point(0, 0, 1, 128, 128, 128));    // grey: value bin 2 of 4
  const auto h = colourHistogram(c);
  ASSERT_EQ(static_cast<int>(h.size()), kColourBins);
  EXPECT_FLOAT_EQ(h[kSatBins - 1], 0.5f);
  EXPECT_FLOAT_EQ(h[kHueBins * kSatBins + 2], 0.5f);
  Cloud none;
  none.push_back(point(0, 0, 1, 255, 0, 0, 0));
  for (float v : colourHistogram(none)) EXPECT_EQ(v, 0.f);
}

TEST(Descriptors, PairMembersDifferInColourNotInShape) {
  const ObjectSet set = ObjectSet::load(kObjects);
  const int a = findObject(set, "cereal_a"), b = findObject(set, "cereal_b"), other = findObject(set, "carton_a");
  const Cloud::Ptr oa = extractObject(render(set, a, false).cloud), ob = extractObject(render(set, b, false).cloud),
                   oc = extractObject(render(set, other, false).cloud);
  const auto sa = shapeDescriptor(*oa, ShapeDescriptor::kVFH), sb = shapeDescriptor(*ob, ShapeDescriptor::kVFH),
             sc = shapeDescriptor(*oc, ShapeDescriptor::kVFH);
  // Same geometry, same sensor noise seed: near-identical shape; another object's shape is far away.
  EXPECT_LT(l1Distance(sa, sb), 0.3f * l1Distance(sa, sc));
  const auto ha = colourHistogram(*oa), hb = colourHistogram(*ob);
  EXPECT_GT(chiSquareDistance(ha, hb), 0.05f);
  // The difference is the label: red (hue bin 0) on cereal_a, blue (linear 0.05, 0.15, 0.85, encoded with
  // gamma 2.2: hue ≈ 226°, bins 9–10 of 22.5°) on cereal_b.
  auto hueMass = [](const std::vector<float>& h, int hb) {
    float s = 0;
    for (int k = 0; k < kSatBins; ++k) s += h[hb * kSatBins + k];
    return s;
  };
  EXPECT_GT(hueMass(ha, 0) - hueMass(hb, 0), 0.04f);
  EXPECT_GT(hueMass(hb, 9) + hueMass(hb, 10) - hueMass(ha, 9) - hueMass(ha, 10), 0.04f);
}

// ---- database

namespace {
Database smallDatabase() {
  Database db;
  db.descriptor = ShapeDescriptor::kVFH;
  db.labels = {"one", "two"};
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int i = 0; i < 6; ++i) {
    View v;
    v.label = i % 2;
    v.shape.resize(308);
    v.colour.resize(kColourBins);
    for (float& x : v.shape) x = u(rng);
    for (float& x : v.colour) x = u(rng) / kColourBins;
    db.views.push_back(v);
  }
  db.computeScales();
  db.colour_weight = 0.35f;
  return db;
}

void writeFile(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

void expectLoadError(const std::string& path, const std::string& fragment) {
  try {
    Database::load(path);
    FAIL() << "no error for " << path;
  } catch (const DatabaseError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path), std::string::npos) << m;
    EXPECT_NE(m.find(fragment), std::string::npos) << m;
  }
}
}  // namespace

TEST(Database, SaveLoadRoundTrip) {
  const Database db = smallDatabase();
  const std::string path = tempPath("db_roundtrip.txt");
  db.save(path);
  const Database back = Database::load(path);
  EXPECT_EQ(back.labels, db.labels);
  EXPECT_EQ(back.descriptor, db.descriptor);
  EXPECT_FLOAT_EQ(back.colour_weight, db.colour_weight);
  EXPECT_FLOAT_EQ(back.shape_scale, db.shape_scale);
  EXPECT_FLOAT_EQ(back.colour_scale, db.colour_scale);
  ASSERT_EQ(back.views.size(), db.views.size());
  for (std::size_t i = 0; i < db.views.size(); ++i) {
    EXPECT_EQ(back.views[i].label, db.views[i].label);
    EXPECT_EQ(back.views[i].shape, db.views[i].shape);  // 9 significant digits: floats round-trip exactly
    EXPECT_EQ(back.views[i].colour, db.views[i].colour);
  }
}

TEST(Database, ErrorsNameTheFile) {
  expectLoadError("/nonexistent/db.txt", "cannot open");
  const std::string empty = tempPath("db_empty.txt");
  writeFile(empty, "");
  expectLoadError(empty, "empty file");
  const std::string other = tempPath("db_other.txt");
  writeFile(other, "ply\nformat ascii 1.0\n");
  expectLoadError(other, "not a tricam recognition database");
  const std::string version = tempPath("db_version.txt");
  writeFile(version, "tricam-recognition-db 99\n");
  expectLoadError(version, "version 99");
  const std::string noviews = tempPath("db_noviews.txt");
  writeFile(noviews, "tricam-recognition-db 1\ndescriptor vfh\nshape_scale 1\ncolour_scale 1\ncolour_weight 0.5\n"
                     "labels 1\nx\nviews 0 308 68\n");
  expectLoadError(noviews, "no views");
  // Truncated: a valid file cut in the middle of the views.
  const std::string full = tempPath("db_full.txt"), cut = tempPath("db_cut.txt");
  smallDatabase().save(full);
  std::ifstream in(full);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  writeFile(cut, text.substr(0, text.size() * 2 / 3));
  expectLoadError(cut, "truncated");
  EXPECT_THROW(smallDatabase().save("/nonexistent/dir/db.txt"), DatabaseError);
}

// ---- classifier

TEST(Classifier, MatchesABruteForceNearestNeighbourOracle) {
  const Database db = smallDatabase();
  const KnnClassifier knn(db, 1);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int t = 0; t < 50; ++t) {
    View q;
    q.shape.resize(308);
    q.colour.resize(kColourBins);
    for (float& x : q.shape) x = u(rng);
    for (float& x : q.colour) x = u(rng) / kColourBins;
    std::size_t best = 0;
    for (std::size_t i = 1; i < db.views.size(); ++i)
      if (db.distance(q, db.views[i]) < db.distance(q, db.views[best])) best = i;
    const Classification c = knn.classify(q);
    EXPECT_EQ(c.label, db.views[best].label);
    EXPECT_FLOAT_EQ(c.distance, db.distance(q, db.views[best]));
  }
}

TEST(Classifier, VotesAndWeights) {
  // Two labels; shape says label 0, colour says label 1: the colour weight decides.
  Database db;
  db.labels = {"a", "b"};
  auto view = [](int label, float s, float c) {
    View v;
    v.label = label;
    v.shape = {s, 0.f};
    v.colour = {c, 1.f - c};
    return v;
  };
  db.views = {view(0, 0.f, 1.f), view(0, 0.1f, 0.9f), view(1, 1.f, 0.f), view(1, 0.9f, 0.1f)};
  db.shape_scale = db.colour_scale = 1.f;
  const View q = view(-1, 0.f, 0.f);  // shape of "a", colour of "b"
  const KnnClassifier knn(db, 3);
  EXPECT_EQ(knn.classify(q, 0.f).label, 0);
  EXPECT_EQ(knn.classify(q, 1.f).label, 1);
  EXPECT_EQ(knn.classify(q, 0.f).neighbours.size(), 3u);
  View bad = q;
  bad.shape.push_back(0.f);
  EXPECT_THROW(knn.classify(bad), std::invalid_argument);
  EXPECT_THROW(KnnClassifier(Database{}), DatabaseError);
  // Leave-one-out: with the neighbour left out too, each view still has its own label's other view
  // 2 positions away for exclude = 0, but none left for exclude = 3 → every view is misclassified.
  EXPECT_DOUBLE_EQ(KnnClassifier(db, 1).leaveOneOut(0.f, 0), 1.0);
  EXPECT_DOUBLE_EQ(KnnClassifier(db, 1).leaveOneOut(0.f, 3), 0.0);
}

// ---- statistics

TEST(Statistics, WilsonAndMcNemar) {
  const Interval a = wilson(200, 400), b = wilson(370, 400);
  EXPECT_NEAR(a.lo, 0.451, 0.001);
  EXPECT_NEAR(a.hi, 0.549, 0.001);
  EXPECT_NEAR(b.lo, 0.895, 0.001);
  EXPECT_NEAR(b.hi, 0.947, 0.001);
  EXPECT_NEAR(std::log10(mcnemarExact(0, 70)), std::log10(1.69e-21), 0.01);
  EXPECT_DOUBLE_EQ(mcnemarExact(0, 0), 1.0);
  EXPECT_NEAR(mcnemarExact(3, 3), 1.0, 1e-12);
  EXPECT_NEAR(mcnemarExact(1, 5), 0.21875, 1e-9);  // 2 · (1 + 6) / 64
}

// ---- the object set and a reduced experiment

TEST(ObjectSet, LoadsTenObjectsInFivePairs) {
  const ObjectSet set = ObjectSet::load(kObjects);
  EXPECT_EQ(set.objects.size(), 10u);
  EXPECT_EQ(set.pairs.size(), 5u);
  EXPECT_EQ(set.household.size(), 5u);  // mug, bottle, box, blob, chair leg
  for (const auto& o : set.objects) EXPECT_FALSE(o.parts.empty()) << o.name;
  EXPECT_THROW(ObjectSet::load("/nonexistent/objects.yaml"), sim::SceneError);
}

TEST(Experiment, ReducedRunKeepsTheOrdering) {
  const ObjectSet set = ObjectSet::load(kObjects);
  ExperimentOptions opt;
  opt.learn = 16;
  opt.test = 8;
  opt.threads = 2;
  for (std::size_t i = 0; i < set.objects.size(); ++i)
    if (set.objects[i].pair < 2) opt.objects.push_back(static_cast<int>(i));  // 2 pairs, 4 objects
  opt.conditions = {OccluderCondition::kLabel};
  const ExperimentResult r = runExperiment(set, opt);
  ASSERT_EQ(r.tests.size(), 32u);
  const CaseStats s1 = caseStats(r, predictions(r, kNoDetection)), s2 = caseStats(r, predictions(r, kDetection)),
                  s3 = caseStats(r, predictions(r, kCompensation));
  EXPECT_LT(s1.accuracy, s2.accuracy);
  EXPECT_LT(s2.accuracy, s3.accuracy);
  EXPECT_GE(s3.accuracy, 0.9);
  EXPECT_GE(s3.pair_accuracy, 0.95);
  // Occlusion was really there: the left CCD misses part of the object in every frame where the band was
  // planned over the label, and in most of the others.
  int occluded = 0;
  for (const auto& t : r.tests) {
    occluded += t.left_occluded_points > 0;
    if (t.mode != BandMode::kNone) {
      EXPECT_GT(t.left_occluded_points, 0) << r.labels[t.object] << " frame " << t.frame;
    }
  }
  EXPECT_GE(occluded, 0.9 * r.tests.size());
}

TEST(Experiment, ConditionsShareThePosesAndSplitByBarColour) {
  const ObjectSet set = ObjectSet::load(kObjects);
  ExperimentOptions opt;
  opt.learn = 8;
  opt.test = 8;
  opt.threads = 2;
  for (std::size_t i = 0; i < set.objects.size(); ++i)
    if (set.objects[i].pair == 0) opt.objects.push_back(static_cast<int>(i));
  opt.conditions = {OccluderCondition::kLabel, OccluderCondition::kGrey};
  const ExperimentResult r = runExperiment(set, opt);
  ASSERT_EQ(r.tests.size(), 32u);
  ASSERT_EQ(r.condition_seconds.size(), 2u);
  int own = 0, partner = 0, grey = 0;
  for (std::size_t i = 0; i < 16; ++i) {
    const TestFrame &a = r.tests[i], &g = r.tests[16 + i];
    EXPECT_EQ(a.condition, OccluderCondition::kLabel);
    EXPECT_EQ(g.condition, OccluderCondition::kGrey);
    EXPECT_EQ(g.bar, BarColour::kGrey);
    EXPECT_EQ(a.object, g.object);
    EXPECT_EQ(a.frame, g.frame);
    EXPECT_FLOAT_EQ(a.yaw_deg, g.yaw_deg);  // same pose and bar placement in both conditions
    EXPECT_FLOAT_EQ(a.occluder_z, g.occluder_z);
    own += a.bar == BarColour::kOwn, partner += a.bar == BarColour::kPartner;
  }
  for (const auto& t : r.tests) grey += t.bar == BarColour::kGrey;
  EXPECT_EQ(own, 8);  // frames 0–3 and 4–7 alternate the colour; each member owns one of them
  EXPECT_EQ(partner, 8);
  EXPECT_EQ(grey, 16);
  const ExperimentResult s = subset(r, [](const TestFrame& t) { return t.bar == BarColour::kOwn; });
  EXPECT_EQ(s.tests.size(), 8u);
  EXPECT_EQ(caseStats(s, predictions(s, kNoDetection)).n, 8);
  // Every test yaw keeps the minimum gap from the learning yaws (capped at half a step: 120° / 7 / 2).
  EXPECT_GE(r.min_yaw_gap_deg, std::min(opt.min_yaw_gap_deg, 60.f / 7.f) - 1e-3f);
  EXPECT_THROW(parseOccluderCondition("wood"), std::invalid_argument);
}

TEST(Experiment, HideBothBlocksTheBandFromBothCcds) {
  const ObjectSet set = ObjectSet::load(kObjects);
  ExperimentOptions opt;
  opt.learn = 8;
  opt.test = 6;
  opt.threads = 2;
  opt.objects = {0};
  opt.conditions = {OccluderCondition::kGrey};
  opt.hide = Hide::kMixed;
  const ExperimentResult r = runExperiment(set, opt);
  ASSERT_EQ(r.tests.size(), 6u);
  for (const auto& t : r.tests) {
    EXPECT_EQ(static_cast<int>(t.hide), t.frame % 3);  // left, right, both in turn
    if (t.mode == BandMode::kNone) continue;
    // The planned band lies on the label: hidden from the CCD(s) the placement names. (A single occluder
    // also hides a band on its far side from the other CCD, so the other count is not checked.)
    if (t.hide != Hide::kRight) EXPECT_GT(t.left_occluded_points, 0) << "frame " << t.frame;
    if (t.hide != Hide::kLeft) EXPECT_GT(t.right_occluded_points, 0) << "frame " << t.frame;
  }
  EXPECT_THROW(parseHide("up"), std::invalid_argument);
}

TEST(Experiment, HouseholdOccludersHideTheBandFromTheNamedCcds) {
  const ObjectSet set = ObjectSet::load(kObjects);
  ExperimentOptions opt;
  opt.learn = 8;
  opt.test = 6;
  opt.threads = 2;
  opt.objects = {1};
  opt.conditions = {OccluderCondition::kHousehold};
  opt.hide = Hide::kMixed;
  const ExperimentResult r = runExperiment(set, opt);
  ASSERT_EQ(r.tests.size(), 6u);
  for (const auto& t : r.tests) {
    EXPECT_EQ(t.bar, BarColour::kHousehold);
    EXPECT_GE(t.occluder_z, 0.45f);
    EXPECT_LE(t.occluder_z, 0.70f);
    EXPECT_EQ(t.occluder.find('+') != std::string::npos, t.hide == Hide::kBoth) << t.occluder;
    EXPECT_GT(t.segmented_points, 0) << "frame " << t.frame;
    if (t.mode == BandMode::kNone) continue;
    if (t.hide != Hide::kRight) EXPECT_GT(t.left_occluded_points, 0) << t.occluder << " frame " << t.frame;
    if (t.hide != Hide::kLeft) EXPECT_GT(t.right_occluded_points, 0) << t.occluder << " frame " << t.frame;
  }
  ExperimentOptions none = opt;
  ObjectSet bare = set;
  bare.household.clear();
  EXPECT_THROW(runExperiment(bare, none), std::invalid_argument);
}
