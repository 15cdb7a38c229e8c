// tricam — the recognition experiment on the virtual rig (see experiment.h and recognition/README.md).
#include <tricam/recognition/experiment.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <tricam/cloud/cloud.h>
#include <tricam/core/fusion.h>
#include <tricam/sim/virtual_rig.h>

namespace tricam::recognition {

namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kLearnYawDeg = 60.f;  ///< learning yaws span ±60°
constexpr float kTestYawDeg = 48.f;   ///< test yaws span ±48° (the label faces the rig)
constexpr float kBaselineLeft = 0.1f; ///< the left CCD's offset from the ToF camera (rig: x = −0.10 m)
constexpr int kShapeKinds = 4;
/// Scene object indices of a test scene: 0 the table, then the occluder in each pair member's label colour
/// and in the set file's colour (colour 0, 1, 2), each twice: the one left of the band (hiding it from the left
/// CCD) and the one right of it (hiding it from the right CCD); then the object's parts.
int occluderIndex(int colour, int side) { return 1 + 2 * colour + side; }
constexpr int kGreyColour = 2;
constexpr int kFirstHousehold = 7;  ///< then each household occluder twice (left, right of the band), then the parts
const ShapeDescriptor kAllDescriptors[kShapeKinds] = {ShapeDescriptor::kVFH, ShapeDescriptor::kCVFH,
                                                      ShapeDescriptor::kOURCVFH, ShapeDescriptor::kESF};

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Pose of the object at a frame: a yaw about the vertical axis through the main part's centre, then a
/// shift on the table.
Eigen::Isometry3f objectMotion(const ObjectSpec& o, float yaw_deg, const Eigen::Vector3f& shift) {
  const Eigen::Vector3f c = o.parts[0].shape.pose.translation();
  Eigen::Isometry3f m = Eigen::Isometry3f::Identity();
  m.translate(c + shift);
  m.rotate(Eigen::AngleAxisf(yaw_deg * kPi / 180.f, Eigen::Vector3f::UnitY()));
  m.translate(-c);
  return m;
}

void keyframe(sim::SceneObject& obj, int frame, const Eigen::Isometry3f& pose) {
  obj.motion.type = sim::Motion::Type::kKeyframes;
  obj.motion.key_frames.push_back(frame);
  obj.motion.key_poses.push_back(pose);
}

/// Samples of the label patch on the main part, in the object frame, with their outward normals.
void patchSamples(const sim::SceneObject& part, std::vector<Eigen::Vector3f>& pts, std::vector<Eigen::Vector3f>& nrm) {
  const sim::Patch& p = part.material.patches.at(0);
  const Eigen::Vector3f s = part.shape.size;
  for (int i = 0; i <= 8; ++i)
    for (int j = 0; j <= 4; ++j) {
      const float u = p.uv_min.x() + (p.uv_max.x() - p.uv_min.x()) * i / 8.f;
      const float v = p.uv_min.y() + (p.uv_max.y() - p.uv_min.y()) * j / 4.f;
      if (part.shape.type == sim::ShapeType::kCylinder) {
        const float phi = (u - 0.5f) * 2.f * kPi;
        pts.emplace_back(s.x() * std::cos(phi), s.x() * std::sin(phi), (v - 0.5f) * s.z());
        nrm.emplace_back(std::cos(phi), std::sin(phi), 0.f);
      } else {  // box: face 5 (−z) maps x → u, y → v (raycast.h); other faces are not used by the set
        pts.emplace_back((u - 0.5f) * s.x(), (v - 0.5f) * s.y(), -0.5f * s.z());
        nrm.emplace_back(0.f, 0.f, -1.f);
      }
    }
}

/// Horizontal extent of the visible part of the patch as seen from the ToF camera, as x/z (tangent of the
/// azimuth), and its mean depth. False if no sample faces the camera.
bool patchExtent(const ObjectSpec& o, const Eigen::Isometry3f& motion, float& a_min, float& a_max, float& z_mean,
                 float* y_mean = nullptr) {
  std::vector<Eigen::Vector3f> pts, nrm;
  patchSamples(o.parts[0], pts, nrm);
  const Eigen::Isometry3f pose = motion * o.parts[0].shape.pose;
  a_min = 1e9f, a_max = -1e9f, z_mean = 0;
  int n = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3f p = pose * pts[i], q = pose.linear() * nrm[i];
    if (q.dot(-p) <= 0) continue;
    const float a = p.x() / p.z();
    a_min = std::min(a_min, a), a_max = std::max(a_max, a);
    z_mean += p.z();
    if (y_mean) *y_mean += p.y() / p.z();
    ++n;
  }
  if (n == 0) return false;
  z_mean /= n;
  if (y_mean) *y_mean /= n;  // the mean elevation y/z
  return true;
}

/// Horizontal extent (x/z) of the main part's bounding box as seen from the ToF camera.
void objectExtent(const ObjectSpec& o, const Eigen::Isometry3f& motion, float& a_min, float& a_max) {
  const sim::SceneObject& part = o.parts[0];
  const Eigen::Vector3f s = part.shape.type == sim::ShapeType::kCylinder
                                ? Eigen::Vector3f(2 * part.shape.size.x(), 2 * part.shape.size.x(), part.shape.size.z())
                                : part.shape.size;
  const Eigen::Isometry3f pose = motion * part.shape.pose;
  a_min = 1e9f, a_max = -1e9f;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3f p = pose * Eigen::Vector3f((c & 1 ? 0.5f : -0.5f) * s.x(), (c & 2 ? 0.5f : -0.5f) * s.y(),
                                                     (c & 4 ? 0.5f : -0.5f) * s.z());
    a_min = std::min(a_min, p.x() / p.z()), a_max = std::max(a_max, p.x() / p.z());
  }
}

float learnYaw(int i, int n) { return n == 1 ? 0.f : -kLearnYawDeg + 2.f * kLearnYawDeg * i / (n - 1); }

/// Test yaws are spread evenly over ±48°; one nearer than `min_gap` degrees to a learning yaw moves to the
/// midpoint between the two learning yaws around it (half a step from both, the largest gap there is).
float testYaw(int k, int m, int n_learn, float min_gap) {
  float yaw = -kTestYawDeg + 2.f * kTestYawDeg * (k + 0.5f) / m;
  const float step = n_learn > 1 ? 2.f * kLearnYawDeg / (n_learn - 1) : 360.f;
  const float rel = (yaw + kLearnYawDeg) / step;
  const float frac = rel - std::floor(rel);
  if (std::min(frac, 1.f - frac) * step < min_gap) yaw = -kLearnYawDeg + (std::floor(rel) + 0.5f) * step;
  return yaw;
}

/// Distance in degrees from `yaw` to the nearest of the n learning yaws.
float learnYawGap(float yaw, int n) {
  float gap = 1e9f;
  for (int i = 0; i < n; ++i) gap = std::min(gap, std::abs(yaw - learnYaw(i, n)));
  return gap;
}

/// Horizontal extent and depth of an upright occluder (a box, or a cylinder standing on its axis, or a sphere).
void occluderSize(const sim::SceneObject& occ, float& width, float& depth) {
  if (occ.shape.type == sim::ShapeType::kBox) {
    width = occ.shape.size.x(), depth = occ.shape.size.z();
  } else {
    width = depth = 2.f * occ.shape.size.x();
  }
}

struct TestPlan {
  Eigen::Isometry3f motion;
  Eigen::Isometry3f occluder[2];  ///< left of the band (hides it from the left CCD), right of it (from the right)
  bool used[2] = {true, false};
  Hide hide = Hide::kLeft;
  int colour = 0;  ///< which member's label colour the occluder has
  float yaw = 0, z_o = 0, planned = 0;
  BandMode mode = BandMode::kNone;
};

/** The test frame k of an object. Occluder (a bar) at depth z_o in front of the object, placed so that it hides
 * the band [a_e, a_e + h] (azimuth x/z as the ToF camera sees it) from the chosen CCD(s), h = min(w, the
 * occluder's angular width), w = b (1/z_o − 1/z) (b the CCDs' baseline, z the patch's depth; the cameras sit
 * symmetrically about the ToF camera). Every 4 frames:
 * twice the band covers the label (kFull), once its left half (kPartial), once the band falls on the object
 * beside the label (kNone: the bar just right of the label, or the band ending just left of it, whichever
 * side has more of the object; with a right-hand bar on the left side, the bar just left of the label and
 * the band beyond it). The occluder's colour alternates every 4 frames between the pair's two label colours. */
/// occ: the occluder left of the band and the one right of it (the same object for the bar). household:
/// depth 0.45–0.70 m and the occluder centred on the label's elevation; otherwise the bar at 0.50–0.59 m at
/// the set file's height.
TestPlan planTest(const ObjectSpec& o, const sim::SceneObject* const occ[2], int k, int m, int n_learn, int salt,
                  float min_gap, Hide hide, bool household) {
  const sim::SceneObject& occluder = *occ[0];
  TestPlan t;
  t.hide = hide == Hide::kMixed ? static_cast<Hide>(k % 3) : hide;
  t.used[0] = t.hide != Hide::kRight;
  t.used[1] = t.hide != Hide::kLeft;
  t.yaw = testYaw(k, m, n_learn, min_gap);
  const Eigen::Vector3f shift(0.035f * std::sin(1.7f * k + salt), 0.f, 0.04f * std::cos(1.3f * k + 0.5f * salt));
  t.motion = objectMotion(o, t.yaw, shift);
  t.z_o = household ? 0.45f + 0.025f * static_cast<float>((7 * k + salt) % 11)
                    : 0.50f + 0.01f * static_cast<float>((7 * k + salt) % 10);
  static const BandMode kModes[4] = {BandMode::kFull, BandMode::kFull, BandMode::kPartial, BandMode::kNone};
  t.mode = kModes[k % 4];
  t.colour = (k / 4) % 2;
  float a_min, a_max, z, elevation = 0;
  if (!patchExtent(o, t.motion, a_min, a_max, z, &elevation)) a_min = a_max = 0, z = 1.f;
  float widths[2], depths[2];
  for (int side = 0; side < 2; ++side) occluderSize(*occ[side], widths[side], depths[side]);
  // A round occluder's silhouette edge lies at its centre's depth, a box's at its front face.
  const float z_edge = t.z_o + (occluder.shape.type == sim::ShapeType::kBox ? 0.f : 0.5f * depths[0]);
  // A CCD's view of the object behind an occluder is the ToF view shifted by w (left CCD: to the right). An
  // occluder of angular width W therefore shadows, among the points the ToF camera sees, a band of width
  // h = min(w, W) next to it: [a_r + w − h, a_r + w] for the left CCD (a_r its right edge), [a_l − w, a_l − w + h]
  // for the right CCD (a_l its left edge). The band [a_e, a_e + h] is planned; both shadows start or end on it.
  const float w = kBaselineLeft * (1.f / z_edge - 1.f / z);
  const float ang[2] = {widths[0] / z_edge, widths[1] / z_edge};
  const float h = std::min({w, t.used[0] ? ang[0] : 1e9f, t.used[1] ? ang[1] : 1e9f});
  float a_e;
  switch (t.mode) {
    case BandMode::kFull: a_e = a_min - 0.5f * std::max(0.f, h - (a_max - a_min)) - 0.002f; break;
    case BandMode::kPartial: a_e = 0.5f * (a_min + a_max) - h; break;
    default: {  // the band beside the label, on the side where more of the object is
      float o_min, o_max;
      objectExtent(o, t.motion, o_min, o_max);
      if (o_max - a_max >= a_min - o_min)
        a_e = a_max + 0.005f + ang[0] + w - h;  // the left occluder just right of the label, the band beyond it
      else if (!t.used[1])
        a_e = a_min - 0.005f - h;  // the band ends just left of the label
      else
        a_e = a_min - 0.005f - ang[1] - w;  // the right occluder just left of the label, the band beyond it
      break;
    }
  }
  const float span = std::max(1e-6f, a_max - a_min);
  t.planned = std::clamp((std::min(a_max, a_e + h) - std::max(a_min, a_e)) / span, 0.f, 1.f);
  const float centre_x[2] = {(a_e + h - w) * z_edge - 0.5f * widths[0], (a_e + w) * z_edge + 0.5f * widths[1]};
  for (int side = 0; side < 2; ++side) {
    const float zc = t.z_o + 0.5f * depths[side];
    const float y = household ? elevation * zc : occ[side]->shape.pose.translation().y();
    t.occluder[side] = Eigen::Isometry3f::Identity();
    t.occluder[side].translate(Eigen::Vector3f(centre_x[side], y, zc));
    t.occluder[side].rotate(occ[side]->shape.pose.linear());
  }
  return t;
}

/// Output of one view, before the database exists.
struct ViewData {
  std::array<std::vector<float>, kShapeKinds> shape;  ///< by descriptor (only the used ones filled)
  std::array<std::vector<float>, kCases> colour;
  std::array<double, kShapeKinds> ms{{0, 0, 0, 0}};
  std::array<int, kCases> coloured{{0, 0, 0}};
  int points = 0;
  bool ok = false;
  std::string error;
};

int shapeIndex(ShapeDescriptor d) {
  for (int i = 0; i < kShapeKinds; ++i)
    if (kAllDescriptors[i] == d) return i;
  return 0;
}

/// Segments one fused view (per-case colour clouds share the geometry) and computes its descriptors.
void describe(const std::vector<Cloud>& clouds, const ExperimentOptions& opt, ViewData& out) {
  try {
    const std::vector<int> idx = segmentObject(clouds[0], opt.segmentation);
    out.points = static_cast<int>(idx.size());
    Cloud obj;
    obj.reserve(idx.size());
    for (int i : idx) obj.push_back(clouds[0][i]);
    for (int d = 0; d < kShapeKinds; ++d) {
      if (!opt.compare_descriptors && kAllDescriptors[d] != opt.descriptor) continue;
      const auto t0 = Clock::now();
      out.shape[d] = shapeDescriptor(obj, kAllDescriptors[d], opt.shape);
      out.ms[d] = 1e3 * since(t0);
    }
    for (std::size_t c = 0; c < clouds.size(); ++c) {
      out.colour[c] = colourHistogram(clouds[c], idx);
      int n = 0;
      for (int i : idx) n += clouds[c][i].a == 255;
      out.coloured[c] = n;
    }
    out.ok = true;
  } catch (const SegmentationError& e) {
    out.error = e.what();
  }
}

struct Job {
  int object = 0;
  bool test = false;
};

class Runner {
 public:
  Runner(const ObjectSet& set, const ExperimentOptions& opt, const std::vector<int>& objects)
      : set_(set), opt_(opt), objects_(objects) {
    const bool household =
        std::find(opt.conditions.begin(), opt.conditions.end(), OccluderCondition::kHousehold) != opt.conditions.end();
    first_part_ = kFirstHousehold + (household ? 2 * static_cast<int>(set.household.size()) : 0);
    learn_.resize(objects.size(), std::vector<ViewData>(opt.learn));
    const std::size_t nt = opt.test * opt.conditions.size();
    test_.assign(objects.size(), std::vector<ViewData>(nt));
    tests_.resize(objects.size(), std::vector<TestFrame>(nt));
    condition_seconds_.assign(opt.conditions.size(), 0.0);
    total_ = static_cast<int>(objects.size() * (opt.learn + nt));
  }

  void run() {
    std::vector<Job> jobs;
    for (std::size_t i = 0; i < objects_.size(); ++i) {
      jobs.push_back({static_cast<int>(i), true});  // test jobs are the heavier ones: start them first
      jobs.push_back({static_cast<int>(i), false});
    }
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
      for (std::size_t j; (j = next++) < jobs.size();) jobs[j].test ? runTest(jobs[j].object) : runLearn(jobs[j].object);
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < std::max(1, opt_.threads); ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
  }

  std::vector<std::vector<ViewData>> learn_, test_;
  std::vector<std::vector<TestFrame>> tests_;  ///< [object][condition · test + frame]
  std::vector<double> condition_seconds_;
  double learn_seconds_ = 0;

 private:
  sim::Scene sceneFor(const ObjectSpec& o, int frames, bool test) const {
    sim::Scene s = set_.base;
    s.frames = frames;
    s.objects.clear();
    s.objects.push_back(set_.table);
    if (test) {
      // Copies of the occluder in each pair member's label colour and as the set file has it, each twice
      // (left and right of the band; occluderIndex); each frame places the ones it uses and parks the rest.
      for (int c = 0; c < 3; ++c)
        for (int side = 0; side < 2; ++side) {
          sim::SceneObject occ = set_.occluder;
          occ.name = std::string(c == 0 ? "occluder.a" : c == 1 ? "occluder.b" : "occluder.grey") +
                     (side == 0 ? ".left" : ".right");
          if (c < kGreyColour) {
            occ.material.color = labelOfMember(o, c);
            occ.material.texture = cv::Mat();
          }
          s.objects.push_back(occ);
        }
      for (int h = 0; kFirstHousehold + 2 * h < first_part_; ++h)
        for (int side = 0; side < 2; ++side) {
          sim::SceneObject occ = set_.household[h];
          occ.name += side == 0 ? ".left" : ".right";
          s.objects.push_back(occ);
        }
    } else {
      s.rig.cameras.resize(1);  // learning needs only the primary (left) CCD: the right one is not rendered
    }
    for (const auto& p : o.parts) s.objects.push_back(p);
    return s;
  }

  /// Which member of its pair (0 or 1, in the set file's order) the object is.
  int memberIndex(const ObjectSpec& o) const {
    int seen = 0;
    for (const auto& x : set_.objects) {
      if (&x == &o) return seen;
      seen += x.pair == o.pair;
    }
    return 0;
  }

  void addSeconds(double& slot, double s) {
    std::lock_guard<std::mutex> lock(mutex_);
    slot += s;
  }

  Eigen::Vector3f labelOfMember(const ObjectSpec& o, int member) const {
    int seen = 0;
    for (const auto& x : set_.objects)
      if (x.pair == o.pair && seen++ == member) return x.label_rgb;
    return o.label_rgb;
  }

  void tick() {
    std::lock_guard<std::mutex> lock(mutex_);
    ++done_;
    if (opt_.progress) opt_.progress(done_, total_);
  }

  void runLearn(int oi) {
    const auto t0 = Clock::now();
    const ObjectSpec& o = set_.objects[objects_[oi]];
    sim::Scene s = sceneFor(o, opt_.learn, false);
    for (int i = 0; i < opt_.learn; ++i) {
      const Eigen::Isometry3f m = objectMotion(o, learnYaw(i, opt_.learn), Eigen::Vector3f::Zero());
      for (std::size_t p = 0; p < o.parts.size(); ++p) keyframe(s.objects[1 + p], i, m * o.parts[p].shape.pose);
    }
    sim::VirtualRig rig(s, 1);
    Fuser fuser(rig.rig(), FusionOptions{});
    FusedFrame fused;
    fuser.allocate(fused);
    sim::FrameSet fs;
    std::vector<Cloud> clouds(1);
    for (int i = 0; i < opt_.learn; ++i) {
      rig.render(i, fs, nullptr);
      const XyzView xyz = fs.xyz();
      fuser.fuse(xyz, fs.imageViews(), fused);
      toPointCloud(xyz, fused, clouds[0]);
      describe(clouds, opt_, learn_[oi][i]);
      tick();
    }
    addSeconds(learn_seconds_, since(t0));
  }

  void runTest(int oi) {
    const ObjectSpec& o = set_.objects[objects_[oi]];
    const int nc = static_cast<int>(opt_.conditions.size()), member = memberIndex(o);
    // Scene frame f = condition · test + k: the same pose and bar placement k in every condition.
    sim::Scene s = sceneFor(o, opt_.test * nc, true);
    std::vector<TestPlan> plans;
    const Eigen::Isometry3f parked = Eigen::Isometry3f(Eigen::Translation3f(0.f, 10.f, -5.f));
    std::vector<TestPlan> house_plans;
    std::vector<std::array<int, 2>> house_kinds;  // which household occluder left and right of the band
    const sim::SceneObject* const bar[2] = {&set_.occluder, &set_.occluder};
    const int nh = static_cast<int>(set_.household.size());
    for (int k = 0; k < opt_.test; ++k) {
      plans.push_back(planTest(o, bar, k, opt_.test, opt_.learn, objects_[oi], opt_.min_yaw_gap_deg, opt_.hide, false));
      if (first_part_ > kFirstHousehold) {  // the occluders in turn, shifted per object; the right one 2 further on
        const std::array<int, 2> kinds{{(k + objects_[oi]) % nh, (k + objects_[oi] + 2) % nh}};
        const sim::SceneObject* const occ[2] = {&set_.household[kinds[0]], &set_.household[kinds[1]]};
        house_kinds.push_back(kinds);
        house_plans.push_back(
            planTest(o, occ, k, opt_.test, opt_.learn, objects_[oi], opt_.min_yaw_gap_deg, opt_.hide, true));
      }
    }
    for (int ci = 0; ci < nc; ++ci)
      for (int k = 0; k < opt_.test; ++k) {
        const bool house = opt_.conditions[ci] == OccluderCondition::kHousehold;
        const TestPlan& t = house ? house_plans[k] : plans[k];
        const int f = ci * opt_.test + k;
        const int colour = house ? -1 : opt_.conditions[ci] == OccluderCondition::kLabel ? t.colour : kGreyColour;
        for (int c = 0; c < 3; ++c)
          for (int side = 0; side < 2; ++side)
            keyframe(s.objects[occluderIndex(c, side)], f, c == colour && t.used[side] ? t.occluder[side] : parked);
        for (int h = 0; kFirstHousehold + 2 * h < first_part_; ++h)
          for (int side = 0; side < 2; ++side)
            keyframe(s.objects[kFirstHousehold + 2 * h + side], f,
                     house && t.used[side] && house_kinds[k][side] == h ? t.occluder[side] : parked);
        for (std::size_t p = 0; p < o.parts.size(); ++p)
          keyframe(s.objects[first_part_ + p], f, t.motion * o.parts[p].shape.pose);
      }
    sim::VirtualRig rig(s, 1);
    std::vector<Fuser> fusers;
    for (int c = 0; c < kCases; ++c) {
      FusionOptions fo;
      fo.occlusion.method = c == kNoDetection ? OcclusionMethod::kNone : OcclusionMethod::kImproved;
      fo.compensate = c == kCompensation;
      fusers.emplace_back(rig.rig(), fo);
    }
    FusedFrame fused;
    fusers[0].allocate(fused);
    sim::FrameSet fs;
    sim::GroundTruth truth;
    std::vector<Cloud> clouds(kCases);
    for (int f = 0; f < opt_.test * nc; ++f) {
      const auto t0 = Clock::now();
      const int ci = f / opt_.test, k = f % opt_.test;
      rig.render(f, fs, &truth);  // rendered once, fused three times
      const XyzView xyz = fs.xyz();
      const auto images = fs.imageViews();
      for (int c = 0; c < kCases; ++c) {
        fusers[c].fuse(xyz, images, fused);
        toPointCloud(xyz, fused, clouds[c]);
      }
      describe(clouds, opt_, test_[oi][f]);
      TestFrame& tf = tests_[oi][f];
      tf.object = oi;
      tf.frame = k;
      tf.condition = opt_.conditions[ci];
      const bool house = tf.condition == OccluderCondition::kHousehold;
      const TestPlan& plan = house ? house_plans[k] : plans[k];
      tf.bar = house                                     ? BarColour::kHousehold
               : tf.condition == OccluderCondition::kGrey ? BarColour::kGrey
               : plan.colour == member                    ? BarColour::kOwn
                                                          : BarColour::kPartner;
      tf.occluder = "bar";
      if (house) {
        auto name = [&](int side) { return set_.household[house_kinds[k][side]].name.substr(10); };
        tf.occluder = plan.hide == Hide::kLeft    ? name(0)
                      : plan.hide == Hide::kRight ? name(1)
                                                  : name(0) + "+" + name(1);
      }
      tf.yaw_deg = plan.yaw;
      tf.occluder_z = plan.z_o;
      tf.mode = plan.mode;
      tf.hide = plan.hide;
      tf.planned_patch_hidden = plan.planned;
      for (std::size_t i = 0; i < truth.tof.object.size(); ++i)
        if (truth.tof.object[i] >= first_part_) {
          ++tf.target_points;
          tf.left_occluded_points += truth.status[0][i] == kOccluded;
          tf.right_occluded_points += truth.status[1][i] == kOccluded;
        }
      tf.segmented_points = test_[oi][f].points;
      if (!opt_.dump_dir.empty() && k < opt_.dump_frames)
        dump(o.name + (ci > 0 ? std::string("_") + toString(opt_.conditions[ci]) : std::string()), k, fs, clouds);
      tf.coloured_points = test_[oi][f].coloured;
      addSeconds(condition_seconds_[ci], since(t0));
      tick();
    }
  }

  /// The object's neighbourhood in the left CCD image | the three cases' fused colours (ToF pixels × 4;
  /// no colour = black). Crops assume the object near x = 0, z = 1 m (the set's workspace).
  void dump(const std::string& name, int k, const sim::FrameSet& fs, const std::vector<Cloud>& clouds) const {
    constexpr int kScale = 4, kSide = 80;
    const cv::Mat& l = fs.images[0];
    const cv::Rect lr = cv::Rect(l.cols / 2 - 110, l.rows / 2 - 110, 360, 360) & cv::Rect(0, 0, l.cols, l.rows);
    cv::Mat left;
    cv::resize(l(lr), left, cv::Size(kSide * kScale, kSide * kScale), 0, 0, cv::INTER_AREA);
    std::vector<cv::Mat> tiles{left};
    for (const Cloud& c : clouds) {
      cv::Mat img(kSide, kSide, CV_8UC3, cv::Scalar(0, 0, 0));
      const int c0 = static_cast<int>(c.width) / 2 - kSide / 2, r0 = static_cast<int>(c.height) / 2 - 20;
      for (int r = 0; r < kSide; ++r)
        for (int q = 0; q < kSide; ++q) {
          if (r0 + r < 0 || r0 + r >= static_cast<int>(c.height) || c0 + q < 0 || c0 + q >= static_cast<int>(c.width)) continue;
          const auto& p = c.at(c0 + q, r0 + r);
          if (p.a == 255) img.at<cv::Vec3b>(r, q) = cv::Vec3b(p.b, p.g, p.r);
        }
      cv::resize(img, img, cv::Size(), kScale, kScale, cv::INTER_NEAREST);
      tiles.push_back(img);
    }
    cv::Mat out;
    cv::hconcat(tiles, out);
    cv::imwrite(opt_.dump_dir + "/" + name + "_" + std::to_string(k) + ".png", out);
  }

  const ObjectSet& set_;
  const ExperimentOptions& opt_;
  std::vector<int> objects_;
  std::mutex mutex_;
  int done_ = 0, total_ = 0;
  int first_part_ = kFirstHousehold;  ///< scene index of the object's first part in a test scene
};

Database buildDatabase(const std::vector<std::vector<ViewData>>& learn, const std::vector<std::string>& labels,
                       int shape_kind, ShapeDescriptor d, const std::vector<int>& relabel = {}) {
  Database db;
  db.descriptor = d;
  db.labels = labels;
  for (std::size_t o = 0; o < learn.size(); ++o)
    for (const ViewData& v : learn[o]) {
      if (!v.ok) continue;
      View view;
      view.label = relabel.empty() ? static_cast<int>(o) : relabel[o];
      view.shape = v.shape[shape_kind];
      view.colour = v.colour[0];
      db.views.push_back(std::move(view));
    }
  if (db.views.empty()) throw DatabaseError("experiment: no learning view could be segmented");
  db.computeScales();
  return db;
}

View testView(const ViewData& v, int shape_kind, int c) {
  View q;
  q.shape = v.shape[shape_kind];
  q.colour = v.colour[c];
  return q;
}

}  // namespace

const char* caseKey(int c) {
  static const char* k[] = {"no_detection", "detection", "compensation"};
  return k[c];
}
const char* caseLabel(int c) {
  static const char* k[] = {"(1) not detected", "(2) detected, removed", "(3) compensated"};
  return k[c];
}
const char* toString(OccluderCondition c) {
  static const char* k[] = {"label", "grey", "household"};
  return k[static_cast<int>(c)];
}
OccluderCondition parseOccluderCondition(const std::string& s) {
  for (int i = 0; i < 3; ++i)
    if (s == toString(static_cast<OccluderCondition>(i))) return static_cast<OccluderCondition>(i);
  throw std::invalid_argument("expected label, grey or household, got '" + s + "'");
}
const char* toString(Hide h) {
  static const char* k[] = {"left", "right", "both", "mixed"};
  return k[static_cast<int>(h)];
}
Hide parseHide(const std::string& s) {
  for (int i = 0; i < 4; ++i)
    if (s == toString(static_cast<Hide>(i))) return static_cast<Hide>(i);
  throw std::invalid_argument("expected left, right, both or mixed, got '" + s + "'");
}
const char* toString(BarColour b) {
  static const char* k[] = {"own", "partner", "grey", "household"};
  return k[static_cast<int>(b)];
}
const char* toString(BandMode m) {
  static const char* k[] = {"full", "partial", "none"};
  return k[static_cast<int>(m)];
}

ObjectSet ObjectSet::load(const std::string& path) {
  sim::Scene scene = sim::Scene::load(path);
  ObjectSet set;
  bool table = false, occluder = false;
  for (const auto& obj : scene.objects) {
    if (obj.name == "table") {
      set.table = obj, table = true;
      continue;
    }
    if (obj.name == "occluder") {
      set.occluder = obj, occluder = true;
      continue;
    }
    if (obj.name.rfind("household.", 0) == 0) {
      if (obj.shape.type != sim::ShapeType::kBox && obj.shape.type != sim::ShapeType::kCylinder &&
          obj.shape.type != sim::ShapeType::kSphere)
        throw sim::SceneError(path + ": household occluder '" + obj.name + "' must be a box, a cylinder or a sphere");
      set.household.push_back(obj);
      continue;
    }
    const std::string group = obj.name.substr(0, obj.name.find('.'));
    auto it = std::find_if(set.objects.begin(), set.objects.end(), [&](const ObjectSpec& o) { return o.name == group; });
    if (it == set.objects.end()) {
      if (group != obj.name)
        throw sim::SceneError(path + ": part '" + obj.name + "' comes before its object '" + group + "'");
      if (obj.material.patches.empty())
        throw sim::SceneError(path + ": object '" + obj.name + "' has no label patch");
      if (obj.shape.type != sim::ShapeType::kBox && obj.shape.type != sim::ShapeType::kCylinder)
        throw sim::SceneError(path + ": object '" + obj.name + "': the main part must be a box or a cylinder");
      if (obj.shape.type == sim::ShapeType::kBox && obj.material.patches[0].face != 5)
        throw sim::SceneError(path + ": object '" + obj.name + "': a box's label must be on face 5 (−z)");
      ObjectSpec o;
      o.name = obj.name;
      o.label_rgb = obj.material.patches[0].color;
      o.parts.push_back(obj);
      const auto us = obj.name.rfind('_');
      const std::string pair = us == std::string::npos ? obj.name : obj.name.substr(0, us);
      auto p = std::find(set.pairs.begin(), set.pairs.end(), pair);
      o.pair = static_cast<int>(p - set.pairs.begin());
      if (p == set.pairs.end()) set.pairs.push_back(pair);
      set.objects.push_back(std::move(o));
    } else {
      it->parts.push_back(obj);
    }
  }
  if (!table) throw sim::SceneError(path + ": no object named 'table'");
  if (!occluder) throw sim::SceneError(path + ": no object named 'occluder'");
  for (std::size_t p = 0; p < set.pairs.size(); ++p) {
    const auto n = std::count_if(set.objects.begin(), set.objects.end(), [&](const ObjectSpec& o) { return o.pair == int(p); });
    if (n != 2)
      throw sim::SceneError(path + ": pair '" + set.pairs[p] + "' has " + std::to_string(n) + " members, expected 2");
  }
  scene.objects.clear();
  set.base = scene;
  return set;
}

ExperimentResult runExperiment(const ObjectSet& set, const ExperimentOptions& opt) {
  const auto t0 = Clock::now();
  if (opt.learn < 2 || opt.test < 1) throw std::invalid_argument("experiment: need at least 2 learning and 1 test frame");
  if (opt.conditions.empty()) throw std::invalid_argument("experiment: no test condition");
  if (set.household.empty() &&
      std::find(opt.conditions.begin(), opt.conditions.end(), OccluderCondition::kHousehold) != opt.conditions.end())
    throw std::invalid_argument("experiment: the object set names no household occluders (household.NAME)");
  std::vector<int> objects = opt.objects;
  if (objects.empty())
    for (std::size_t i = 0; i < set.objects.size(); ++i) objects.push_back(static_cast<int>(i));
  for (int o : objects)
    if (o < 0 || o >= static_cast<int>(set.objects.size()))
      throw std::invalid_argument("experiment: no object " + std::to_string(o));

  ExperimentResult r;
  std::vector<int> pair_index;  // pairs renumbered over the subset
  for (int o : objects) {
    r.labels.push_back(set.objects[o].name);
    const std::string& pn = set.pairs[set.objects[o].pair];
    auto it = std::find(r.pairs.begin(), r.pairs.end(), pn);
    r.pair_of.push_back(static_cast<int>(it - r.pairs.begin()));
    if (it == r.pairs.end()) r.pairs.push_back(pn);
  }
  Runner runner(set, opt, objects);
  runner.run();
  r.learn_frames = static_cast<int>(objects.size()) * opt.learn;
  r.test_frames = static_cast<int>(objects.size() * opt.test * opt.conditions.size());
  r.conditions = opt.conditions;
  r.condition_seconds = runner.condition_seconds_;
  r.learn_seconds = runner.learn_seconds_;

  for (int i = 0; i <= 20; ++i) r.weight_candidates.push_back(i / 20.f);
  const int used = shapeIndex(opt.descriptor);
  r.database = buildDatabase(runner.learn_, r.labels, used, opt.descriptor);
  r.database.colour_weight = chooseColourWeight(r.database, opt.k, r.weight_candidates, r.loo_exclude, &r.weight_loo);
  const KnnClassifier knn(r.database, opt.k);
  // Tests ordered by condition, then object, then frame.
  r.min_yaw_gap_deg = 1e9f;
  for (int ci = 0; ci < static_cast<int>(opt.conditions.size()); ++ci)
    for (std::size_t o = 0; o < objects.size(); ++o)
      for (int k = ci * opt.test; k < (ci + 1) * opt.test; ++k) {
        TestFrame tf = runner.tests_[o][k];
        r.min_yaw_gap_deg = std::min(r.min_yaw_gap_deg, learnYawGap(tf.yaw_deg, opt.learn));
        const ViewData& v = runner.test_[o][k];
        if (v.ok) {
          for (int c = 0; c < kCases; ++c) {
            tf.predicted[c] = knn.classify(testView(v, used, c)).label;
            tf.predicted_colour[c] = knn.classify(testView(v, used, c), 1.f).label;
          }
          tf.predicted_shape = knn.classify(testView(v, used, kCompensation), 0.f).label;
        }
        r.tests.push_back(tf);
      }

  if (opt.compare_descriptors) {
    for (int d = 0; d < kShapeKinds; ++d) {
      DescriptorScore s;
      s.descriptor = kAllDescriptors[d];
      Database db = buildDatabase(runner.learn_, r.labels, d, s.descriptor);
      s.colour_weight = chooseColourWeight(db, opt.k, r.weight_candidates, r.loo_exclude);
      db.colour_weight = s.colour_weight;
      s.learn_loo_combined = KnnClassifier(db, opt.k).leaveOneOut(s.colour_weight, r.loo_exclude);
      Database pairs = buildDatabase(runner.learn_, r.pairs, d, s.descriptor, r.pair_of);
      s.learn_loo_pair_shape = KnnClassifier(pairs, opt.k).leaveOneOut(0.f, r.loo_exclude);
      const KnnClassifier kd(db, opt.k);
      int n = 0, pair_ok = 0;
      std::array<int, kCases> ok{{0, 0, 0}};
      double ms = 0;
      int nms = 0;
      for (std::size_t o = 0; o < objects.size(); ++o) {
        for (const ViewData& v : runner.learn_[o]) ms += v.ms[d], nms += v.ok;
        for (int k = 0; k < opt.test; ++k) {  // the first condition's test frames
          const ViewData& v = runner.test_[o][k];
          ++n;
          if (!v.ok) continue;
          ms += v.ms[d], ++nms;
          for (int c = 0; c < kCases; ++c) ok[c] += kd.classify(testView(v, d, c)).label == static_cast<int>(o);
          pair_ok += r.pair_of[kd.classify(testView(v, d, kCompensation), 0.f).label] == r.pair_of[o];
        }
      }
      for (int c = 0; c < kCases; ++c) s.test_accuracy[c] = n ? static_cast<double>(ok[c]) / n : 0;
      s.test_pair_shape = n ? static_cast<double>(pair_ok) / n : 0;
      s.ms_per_view = nms ? ms / nms : 0;
      r.comparison.push_back(s);
    }
  }
  r.seconds = since(t0);
  return r;
}

ExperimentResult subset(const ExperimentResult& r, const std::function<bool(const TestFrame&)>& keep) {
  ExperimentResult s = r;
  s.tests.clear();
  for (const auto& t : r.tests)
    if (keep(t)) s.tests.push_back(t);
  s.test_frames = static_cast<int>(s.tests.size());
  return s;
}

// ---- statistics

Interval wilson(int k, int n, double z) {
  if (n <= 0) return {0, 1};
  const double p = static_cast<double>(k) / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double mcnemarExact(int b, int c) {
  const int n = b + c;
  if (n == 0) return 1.0;
  const int m = std::min(b, c);
  double sum = 0;
  for (int i = 0; i <= m; ++i)
    sum += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) - n * std::log(2.0));
  return std::min(1.0, 2 * sum);
}

CaseStats caseStats(const ExperimentResult& r, const std::vector<int>& pred) {
  CaseStats s;
  const std::size_t L = r.labels.size();
  s.confusion.assign(L, std::vector<int>(L, 0));
  for (std::size_t i = 0; i < r.tests.size(); ++i) {
    const int t = r.tests[i].object, p = pred[i];
    ++s.n;
    if (p < 0) continue;  // not segmented: counts as wrong
    ++s.confusion[t][p];
    s.correct += p == t;
    s.pair_correct += r.pair_of[p] == r.pair_of[t];
  }
  s.accuracy = s.n ? static_cast<double>(s.correct) / s.n : 0;
  s.pair_accuracy = s.n ? static_cast<double>(s.pair_correct) / s.n : 0;
  s.within_pair = s.pair_correct ? static_cast<double>(s.correct) / s.pair_correct : 0;
  s.ci = wilson(s.correct, s.n);
  return s;
}

std::vector<int> predictions(const ExperimentResult& r, int c) {
  std::vector<int> p;
  for (const auto& t : r.tests) p.push_back(t.predicted[c]);
  return p;
}
std::vector<int> shapePredictions(const ExperimentResult& r) {
  std::vector<int> p;
  for (const auto& t : r.tests) p.push_back(t.predicted_shape);
  return p;
}
std::vector<int> colourPredictions(const ExperimentResult& r, int c) {
  std::vector<int> p;
  for (const auto& t : r.tests) p.push_back(t.predicted_colour[c]);
  return p;
}

std::pair<int, int> discordant(const ExperimentResult& r, const std::vector<int>& a, const std::vector<int>& b) {
  int only_a = 0, only_b = 0;
  for (std::size_t i = 0; i < r.tests.size(); ++i) {
    const bool ra = a[i] == r.tests[i].object, rb = b[i] == r.tests[i].object;
    only_a += ra && !rb;
    only_b += rb && !ra;
  }
  return {only_a, only_b};
}

}  // namespace tricam::recognition
