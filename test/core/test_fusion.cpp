// The fused pipeline on the synthetic two-camera rig (see synthetic_scene.h).
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <string>
#include <vector>

#include <tricam/core/fusion.h>

#include "synthetic_scene.h"

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace {

using namespace tricam;
using tricam_test::Scene;

const std::uint32_t kRed = packRgba(255, 0, 0);
const std::uint32_t kBlue = packRgba(0, 0, 255);

/// `frames` fused frames of `xyz` and `images` through one Fuser (the last frame's result).
FusedFrame fuseFrames(const Rig& rig, const FusionOptions& opt, const XyzView& xyz, const std::vector<ImageView>& images,
                      int frames = 1) {
  Fuser fuser(rig, opt);
  FusedFrame out;
  fuser.allocate(out);
  fuser.checkInputs(xyz, images);
  for (int f = 0; f < frames; ++f) fuser.fuse(xyz, images, out);
  return out;
}

/// Point i of `xyz` projected into colour camera c of `rig` (the reference, point by point).
void projectionOf(const Rig& rig, int c, const XyzView& xyz, std::size_t i, float& u, float& v) {
  const Projector pj(rig.cameras[c].model, rig.cameras[c].pose);
  const std::ptrdiff_t k = static_cast<std::ptrdiff_t>(i) * xyz.stride;
  float zc;
  pj.projectPoint(xyz.x[k], xyz.y[k], xyz.z[k], u, v, zc);
}

class FusionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { scene_ = new Scene(tricam_test::makeScene()); }
  static void TearDownTestSuite() {
    delete scene_;
    scene_ = nullptr;
  }

  FusedFrame run(const FusionOptions& opt) { return fuseFrames(scene_->rig, opt, scene_->view(), scene_->imageViews()); }

  static Scene* scene_;
};

Scene* FusionTest::scene_ = nullptr;

TEST_F(FusionTest, SceneGroundTruthIsAsDesigned) {
  const Scene& s = *scene_;
  // The left camera's shadow is the wall right of the box: columns 103..109 in the box rows; the right
  // camera's is columns 66..72.
  for (int r = 0; r < s.height; ++r)
    for (int c = 0; c < s.width; ++c) {
      const std::size_t i = s.index(r, c);
      const bool box_rows = r >= tricam_test::kBoxRow0 && r <= tricam_test::kBoxRow1;
      ASSERT_EQ(s.on_box[i] != 0, box_rows && c >= tricam_test::kBoxCol0 && c <= tricam_test::kBoxCol1) << r << "," << c;
      if (!s.valid[i]) continue;
      ASSERT_EQ(s.gt_occluded[0][i] != 0, box_rows && c >= 103 && c <= 109) << r << "," << c;
      ASSERT_EQ(s.gt_occluded[1][i] != 0, box_rows && c >= 66 && c <= 72) << r << "," << c;
    }
}

TEST_F(FusionTest, CompensationColoursLeftOccludedPointsFromRight) {
  const Scene& s = *scene_;
  const FusedFrame out = run(FusionOptions{});
  int checked = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.gt_occluded[0][i]) continue;
    ASSERT_TRUE(out.occluded[i] & 1u) << i;
    ASSERT_FALSE(out.visible[i] & 1u) << i;
    ASSERT_TRUE(out.visible[i] & 2u) << i;
    ASSERT_EQ(out.source[i], 2) << i;
    ASSERT_EQ(out.rgba[i], kBlue) << i;
    ++checked;
  }
  EXPECT_EQ(checked, 7 * (tricam_test::kBoxRow1 - tricam_test::kBoxRow0 + 1));
  // Symmetrically, the right camera's shadow is occluded there and seen by the left: primary colours it.
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.gt_occluded[1][i]) continue;
    ASSERT_TRUE(out.occluded[i] & 2u) << i;
    ASSERT_EQ(out.source[i], 1) << i;
    ASSERT_EQ(out.rgba[i], kRed) << i;
  }
}

TEST_F(FusionTest, WithoutCompensationOccludedPointsHaveNoColour) {
  const Scene& s = *scene_;
  FusionOptions opt;
  opt.compensate = false;
  const FusedFrame out = run(opt);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.valid[i]) continue;
    if (s.gt_occluded[0][i]) {
      ASSERT_TRUE(out.occluded[i] & 1u) << i;
      ASSERT_EQ(out.source[i], 0) << i;
      ASSERT_EQ(out.rgba[i] >> 24, 0u) << i;
      ASSERT_EQ(out.rgba[i], 0u) << i;
    } else {
      ASSERT_EQ(out.source[i], 1) << i;  // everything else comes from the primary (left) camera
      ASSERT_EQ(out.rgba[i], kRed) << i;
    }
  }
}

TEST_F(FusionTest, MethodNoneGivesGhostColours) {
  const Scene& s = *scene_;
  FusionOptions opt;
  opt.occlusion.method = OcclusionMethod::kNone;
  const FusedFrame out = run(opt);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.valid[i]) continue;
    ASSERT_EQ(out.occluded[i], 0) << i;
    ASSERT_EQ(out.visible[i], 3) << i;
    ASSERT_EQ(out.source[i], 1) << i;
    ASSERT_EQ(out.rgba[i], kRed) << i;  // the left camera's colour, also where it sees the box instead
  }
}

TEST_F(FusionTest, PointsSeenByBothArePrimaryColoured) {
  const Scene& s = *scene_;
  const FusedFrame out = run(FusionOptions{});
  int both = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.valid[i] || s.gt_occluded[0][i] || s.gt_occluded[1][i]) continue;
    ASSERT_EQ(out.visible[i], 3) << i;
    ASSERT_EQ(out.occluded[i], 0) << i;
    ASSERT_EQ(out.source[i], 1) << i;
    ASSERT_EQ(out.rgba[i], kRed) << i;
    ++both;
  }
  EXPECT_GT(both, 20000);
  // With the priority reversed, the right camera colours them.
  FusionOptions opt;
  opt.priority = {1, 0};
  const FusedFrame rev = run(opt);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.valid[i]) continue;
    if (s.gt_occluded[1][i]) {
      ASSERT_EQ(rev.source[i], 1) << i;
    } else {
      ASSERT_EQ(rev.source[i], 2) << i;
      ASSERT_EQ(rev.rgba[i], kBlue) << i;
    }
  }
}

TEST_F(FusionTest, MostDirectPicksACameraThatSeesThePoint) {
  const Scene& s = *scene_;
  FusionOptions opt;
  opt.policy = CompensationPolicy::kMostDirect;
  const FusedFrame out = run(opt);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.valid[i]) continue;
    ASSERT_NE(out.source[i], 0) << i;  // every valid point is seen by at least one camera here
    ASSERT_TRUE(out.visible[i] & (1u << (out.source[i] - 1))) << i;
    ASSERT_EQ(out.rgba[i], out.source[i] == 1 ? kRed : kBlue) << i;
  }
  // On the fronto-parallel wall the camera on the point's side looks more nearly along the normal: wall
  // interior points left of the box go to the left camera, right of it to the right one.
  for (int r = 1; r + 1 < s.height; ++r)
    for (int c = 1; c + 1 < s.width; ++c) {
      const std::size_t i = s.index(r, c);
      if (!s.valid[i] || (r >= 49 && r <= 51 && c >= 19 && c <= 23) || (r >= 99 && r <= 101 && c >= 149 && c <= 151))
        continue;  // no normal next to an invalid pixel
      if (c <= 60) {
        EXPECT_EQ(out.source[i], 1) << r << "," << c;
      }
      if (c >= 115) {
        EXPECT_EQ(out.source[i], 2) << r << "," << c;
      }
    }
}

TEST_F(FusionTest, InvalidDepthGetsNoColour) {
  const Scene& s = *scene_;
  for (const auto method : {OcclusionMethod::kNone, OcclusionMethod::kPaper, OcclusionMethod::kImproved,
                            OcclusionMethod::kZBuffer}) {
    FusionOptions opt;
    opt.occlusion.method = method;
    const FusedFrame out = run(opt);
    int invalid = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (s.valid[i]) continue;
      EXPECT_EQ(out.rgba[i], 0u) << i;
      EXPECT_EQ(out.source[i], 0) << i;
      EXPECT_EQ(out.visible[i], 0) << i;
      EXPECT_EQ(out.occluded[i], 0) << i;
      ++invalid;
    }
    EXPECT_EQ(invalid, 5);
  }
}

TEST_F(FusionTest, CheckInputsNamesTheCamera) {
  const Scene& s = *scene_;
  Fuser fuser(s.rig);
  auto images = s.imageViews();
  EXPECT_NO_THROW(fuser.checkInputs(s.view(), images));
  images[1].width = 1023;
  try {
    fuser.checkInputs(s.view(), images);
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'right'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("1024x768"), std::string::npos) << msg;
  }
  images = s.imageViews();
  images[0].height = 700;
  try {
    fuser.checkInputs(s.view(), images);
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'left'"), std::string::npos) << e.what();
  }
  // An absent camera is not checked.
  images[0].data = nullptr;
  EXPECT_NO_THROW(fuser.checkInputs(s.view(), images));
}

TEST_F(FusionTest, ImprovedDetectorF1OnAnalyticScene) {
  const Scene& s = *scene_;
  // The improved detector must reach 0.95; the z-buffer (which also takes the tie column 110/65 described in
  // synthetic_scene.h) and the paper's steps must reach 0.9.
  const std::pair<OcclusionMethod, double> cases[] = {
      {OcclusionMethod::kImproved, 0.95}, {OcclusionMethod::kZBuffer, 0.9}, {OcclusionMethod::kPaper, 0.9}};
  for (const auto& [method, min_f1] : cases) {
    FusionOptions opt;
    opt.occlusion.method = method;
    const FusedFrame out = run(opt);
    for (int cam = 0; cam < 2; ++cam) {
      std::vector<std::uint8_t> pred(s.size());
      for (std::size_t i = 0; i < s.size(); ++i) pred[i] = (out.occluded[i] >> cam) & 1u;
      const auto f = tricam_test::scoreOcclusion(pred, s.gt_occluded[cam], s.valid);
      EXPECT_GE(f.f1(), min_f1) << toString(method) << " camera " << cam << ": tp " << f.tp << " fp " << f.fp
                              << " fn " << f.fn;
    }
  }
}

TEST_F(FusionTest, AbsentCameraIsNotUsed) {
  const Scene& s = *scene_;
  Fuser fuser(s.rig);
  FusedFrame out;
  fuser.allocate(out);
  auto images = s.imageViews();
  images[0].data = nullptr;
  fuser.fuse(s.view(), images, out);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.valid[i]) continue;
    ASSERT_EQ(out.visible[i] & 1u, 0u);
    ASSERT_EQ(out.occluded[i] & 1u, 0u);
    ASSERT_EQ(out.source[i], s.gt_occluded[1][i] ? 0 : 2) << i;
  }
}

// The colour passes (vectorized source selection; an AVX-512 gather sampler where the CPU has it — set
// TRICAM_SIMD=sse2 or avx2 to test the other paths) give exactly sampleBilinear of the chosen camera at the
// point's projection, and the chosen camera is the first one in priority order that sees the point.
TEST_F(FusionTest, ColoursAreBilinearSamplesOfTheChosenCamera) {
  const Scene& s = *scene_;
  std::mt19937 rng(9);
  for (int channels : {3, 4, 1})
    for (int pad : {0, 5}) {
      const int w = 1024, h = 768;
      const std::size_t step = static_cast<std::size_t>(w) * channels + pad;
      std::vector<std::uint8_t> pixels[2];
      std::vector<ImageView> views(2);
      for (int c = 0; c < 2; ++c) {
        pixels[c].resize(step * h);  // exact size: a read past the last pixel would leave the buffer
        for (auto& b : pixels[c]) b = static_cast<std::uint8_t>(rng());
        views[c].data = pixels[c].data();
        views[c].width = w;
        views[c].height = h;
        views[c].channels = channels;
        views[c].step = step;
      }
      for (const std::vector<int>& priority : {std::vector<int>{}, std::vector<int>{1, 0}, std::vector<int>{1}})
        for (bool compensate : {true, false}) {
          FusionOptions opt;
          opt.priority = priority;
          opt.compensate = compensate;
          const FusedFrame out = fuseFrames(s.rig, opt, s.view(), views);
          const std::vector<int> order = priority.empty() ? std::vector<int>{0, 1} : priority;
          int coloured = 0;
          for (std::size_t i = 0; i < s.size(); ++i) {
            int chosen = -1;
            if (compensate) {
              for (int c : order)
                if (out.visible[i] & (1u << c)) {
                  chosen = c;
                  break;
                }
            } else if (out.visible[i] & (1u << order[0])) {
              chosen = order[0];
            }
            ASSERT_EQ(out.source[i], chosen + 1) << i;
            if (chosen < 0) {
              ASSERT_EQ(out.rgba[i], 0u) << i;
              continue;
            }
            float u, v;
            projectionOf(s.rig, chosen, s.view(), i, u, v);
            ASSERT_EQ(out.rgba[i], sampleBilinear(views[chosen], u, v))
                << "channels " << channels << " point " << i << " camera " << chosen << " at " << u << ", " << v;
            ++coloured;
          }
          EXPECT_GT(coloured, 20000);
        }
    }
}


TEST_F(FusionTest, BandsGiveTheWholeFrameResult) {
  // Fuser::fuse runs row scans band by band; every band height (1 row, uneven bands whose last one is
  // short, the default, the whole frame) must give the whole frame's bytes, for every detector and policy.
  const Scene& s = *scene_;
  std::mt19937 rng(11);
  const int w = 1024, h = 768;
  std::vector<std::uint8_t> pixels[2];
  std::vector<ImageView> views(2);
  for (int c = 0; c < 2; ++c) {
    pixels[c].resize(static_cast<std::size_t>(w) * h * 3);
    for (auto& b : pixels[c]) b = static_cast<std::uint8_t>(rng());
    views[c] = ImageView{pixels[c].data(), w, h, 3, static_cast<std::size_t>(w) * 3};
  }
  for (OcclusionMethod method : {OcclusionMethod::kImproved, OcclusionMethod::kPaper, OcclusionMethod::kNone})
    for (CompensationPolicy policy : {CompensationPolicy::kPrimary, CompensationPolicy::kMostDirect}) {
      FusedFrame whole;
      for (int band : {s.height, 1, 7, 0}) {
        FusionOptions opt;
        opt.occlusion.method = method;
        opt.policy = policy;
        opt.band_rows = band;
        const FusedFrame out = fuseFrames(s.rig, opt, s.view(), views, 2);  // 2: the second through the same workspaces
        if (band == s.height) {
          whole = out;
          long occluded = 0;
          for (std::uint8_t o : out.occluded) occluded += o != 0;
          if (method != OcclusionMethod::kNone) {
            EXPECT_GT(occluded, 100) << toString(method);
          }
          continue;
        }
        const std::string what = std::string(toString(method)) + " " + toString(policy) + " band " + std::to_string(band);
        EXPECT_EQ(out.rgba, whole.rgba) << what;
        EXPECT_EQ(out.visible, whole.visible) << what;
        EXPECT_EQ(out.occluded, whole.occluded) << what;
        EXPECT_EQ(out.source, whole.source) << what;
      }
    }
  FusionOptions bad;
  bad.band_rows = -1;
  EXPECT_THROW(Fuser(s.rig, bad), std::invalid_argument);
}

}  // namespace

#if defined(__linux__)
namespace {

/// An image buffer between two inaccessible pages, flush against one of them: a read before its first byte
/// (at_end false) or past its last byte (at_end true) faults.
class GuardedBuffer {
 public:
  GuardedBuffer(std::size_t size, bool at_end) {
    const std::size_t page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
    const std::size_t body = (size + page - 1) / page * page;
    total_ = body + 2 * page;
    void* m = mmap(nullptr, total_, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    base_ = static_cast<std::uint8_t*>(m);
    mprotect(base_ + page, body, PROT_READ | PROT_WRITE);
    data_ = at_end ? base_ + page + body - size : base_ + page;
  }
  ~GuardedBuffer() { munmap(base_, total_); }
  GuardedBuffer(const GuardedBuffer&) = delete;
  GuardedBuffer& operator=(const GuardedBuffer&) = delete;
  std::uint8_t* data() const { return data_; }

 private:
  std::uint8_t* base_ = nullptr;
  std::uint8_t* data_ = nullptr;
  std::size_t total_ = 0;
};

// Small colour cameras (narrower than the ToF) that the ToF view overfills, so that many points sample the images' last (and first)
// pixels; each image is flush against an inaccessible page, so that a read outside it crashes the test. Also
// rigs whose cameras have different channel counts or row steps (the AVX-512 sampler has a path for identical
// cameras and one for any).
TEST_F(FusionTest, SamplingNeverReadsOutsideTheImage) {
  const Scene& s = *scene_;
  Rig rig = s.rig;
  const int w = 40, h = 30;
  for (ColorCamera& cam : rig.cameras) {
    cam.model.width = w;
    cam.model.height = h;
    cam.model.fx = cam.model.fy = 80;
    cam.model.cx = 19.5;
    cam.model.cy = 14.5;
  }
  std::mt19937 rng(3);
  const int pairs[][2] = {{3, 3}, {4, 4}, {3, 4}, {4, 3}, {1, 3}, {3, 1}};
  for (const auto& ch : pairs)
    for (int pad : {0, 1, 5, -1})  // -1: pads 1 and 0, so that the cameras' row steps differ
      for (bool at_end : {true, false}) {
        std::vector<std::unique_ptr<GuardedBuffer>> bufs;
        std::vector<ImageView> views(2);
        for (int c = 0; c < 2; ++c) {
          const std::size_t step = static_cast<std::size_t>(w) * ch[c] + (pad >= 0 ? pad : 1 - c);
          const std::size_t size = step * (h - 1) + static_cast<std::size_t>(w) * ch[c];  // no padding after the last row
          bufs.push_back(std::make_unique<GuardedBuffer>(size, at_end));
          for (std::size_t b = 0; b < size; ++b) bufs.back()->data()[b] = static_cast<std::uint8_t>(rng());
          views[c].data = bufs.back()->data();
          views[c].width = w;
          views[c].height = h;
          views[c].channels = ch[c];
          views[c].step = step;
        }
        const FusedFrame out = fuseFrames(rig, FusionOptions{}, s.view(), views);
        int coloured = 0, corner = 0;
        for (std::size_t i = 0; i < s.size(); ++i) {
          if (out.source[i] == 0) {
            ASSERT_EQ(out.rgba[i], 0u) << i;
            continue;
          }
          const int c = out.source[i] - 1;
          float u, v;
          projectionOf(rig, c, s.view(), i, u, v);
          ASSERT_EQ(out.rgba[i], sampleBilinear(views[c], u, v))
              << "channels " << ch[0] << "/" << ch[1] << " pad " << pad << " point " << i << " camera " << c;
          ++coloured;
          corner += u >= w - 2 && v >= h - 2;
        }
        EXPECT_GT(coloured, 10000);
        EXPECT_GT(corner, 0);
      }
}
}  // namespace
#endif

namespace {

// A flying point: one wall point moved halfway towards the box (between the two surfaces, on neither).
TEST_F(FusionTest, MixedPointsFollowThePolicy) {
  Scene s = *scene_;
  std::size_t flying = s.size();
  for (std::size_t i = s.width * 70; i < s.size() && flying == s.size(); ++i)  // a wall point right of the box
    if (s.valid[i] && !s.on_box[i] && i > 0 && s.valid[i - 1] && s.on_box[i - 1]) flying = i;
  ASSERT_LT(flying, s.size());
  const float scale = 0.5f * (1.0f + s.z[flying - 1] / s.z[flying]);  // halfway in depth, along the ray
  s.x[flying] *= scale;
  s.y[flying] *= scale;
  s.z[flying] *= scale;
  FusionOptions opt;
  const FusedFrame uncoloured = fuseFrames(s.rig, opt, s.view(), s.imageViews());
  EXPECT_EQ(uncoloured.mixed[flying], 1);
  EXPECT_EQ(uncoloured.source[flying], 0);
  EXPECT_EQ(uncoloured.rgba[flying] >> 24, 0u);
  std::size_t marked = 0;
  for (auto m : uncoloured.mixed) marked += m;
  EXPECT_EQ(marked, 1u) << "the box's and the wall's own edge points are not mixed";
  opt.mixed_policy = MixedPolicy::kKeep;
  const FusedFrame kept = fuseFrames(s.rig, opt, s.view(), s.imageViews());
  EXPECT_EQ(kept.mixed[flying], 1);
  EXPECT_NE(kept.source[flying], 0);
  opt.mixed.enabled = false;
  const FusedFrame off = fuseFrames(s.rig, opt, s.view(), s.imageViews());
  EXPECT_EQ(off.mixed[flying], 0);
  opt.mixed_policy = MixedPolicy::kDrop;
  opt.mixed.enabled = true;
  const FusedFrame dropped = fuseFrames(s.rig, opt, s.view(), s.imageViews());
  EXPECT_EQ(dropped.mixed_policy, MixedPolicy::kDrop);
  EXPECT_EQ(dropped.source[flying], 0);
}

}  // namespace
