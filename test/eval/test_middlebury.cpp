// Middlebury acceptance: the default detector against real ground truth, through the same visibility kernel
// the fused pipeline runs.
#include <gtest/gtest.h>

#include <string>

#include <tricam/eval/eval.h>

namespace {

struct Scene {
  const char* name;
  double scale;
  double min_f1;  // lower bound of the default detector's F1 (docs/occlusion.md)
};

class MiddleburyTest : public ::testing::TestWithParam<Scene> {};

tricam::MiddleburyScene load(const Scene& s) {
  return tricam::loadMiddlebury(std::string(TRICAM_DATA_DIR) + "/middlebury/" + s.name, s.scale);
}

/// The default detector's occlusion F1 on `scores` (a member of MiddleburyResult), checked against paper mode
/// at every alpha (strictly better) and the point and mesh z-buffers at their best single setting over the 13
/// Middlebury scenes, parallax tolerance 1 colour pixel and a footprint of one ToF pixel (at least as good: on
/// tsukuba's whole-pixel disparities all three find the same pixels); returns it.
double expectDefaultBeatsPaperAndZBuffer(const tricam::MiddleburyScene& scene,
                                         tricam::Scores tricam::MiddleburyResult::*scores) {
  const double f1 = (tricam::evaluateMiddlebury(scene, tricam::OcclusionParams{}).*scores).f1();
  tricam::OcclusionParams paper;
  paper.method = tricam::OcclusionMethod::kPaper;
  for (int k = 0; k <= 10; ++k) {
    paper.alpha = k / 10.0f;
    EXPECT_GT(f1, (tricam::evaluateMiddlebury(scene, paper).*scores).f1()) << "alpha " << paper.alpha;
  }
  for (const auto m : {tricam::OcclusionMethod::kZBuffer, tricam::OcclusionMethod::kMesh}) {
    tricam::OcclusionParams zbuf;
    zbuf.method = m;
    EXPECT_GE(f1, (tricam::evaluateMiddlebury(scene, zbuf).*scores).f1()) << tricam::toString(m);
  }
  return f1;
}

TEST_P(MiddleburyTest, DefaultBeatsPaperAtEveryAlphaAndZBuffer) {
  const double f1 = expectDefaultBeatsPaperAndZBuffer(load(GetParam()), &tricam::MiddleburyResult::occlusion);
  EXPECT_GE(f1, GetParam().min_f1);
}

TEST_P(MiddleburyTest, OffImageMatchesAreFlaggedOutside) {
  const auto scene = load(GetParam());
  const auto r = tricam::evaluateMiddlebury(scene, tricam::OcclusionParams{});
  // Every pixel whose match falls off the image is flagged outside (not occluded).
  EXPECT_EQ(r.off_image.fn, 0u);
}

TEST_P(MiddleburyTest, GuardKeepsOutliersFromFlaggingRuns) {
  auto scene = load(GetParam());
  const double clean = tricam::evaluateMiddlebury(scene, tricam::OcclusionParams{}).occlusion.f1();
  ASSERT_GT(tricam::injectNearOutliers(scene, 0.003, 1), 0u);
  tricam::OcclusionParams unguarded;
  unguarded.visibility_guard = false;
  const double guarded = tricam::evaluateMiddlebury(scene, tricam::OcclusionParams{}).occlusion.f1();
  const double without = tricam::evaluateMiddlebury(scene, unguarded).occlusion.f1();
  EXPECT_GT(guarded, without + 0.01);
  EXPECT_GT(guarded, clean - 0.01);
}

// What the tie rule rests on: where a scene has ties (venus, teddy: disparities in steps of 1/8 and 1/4 px),
// the ground truth calls most of them occluded and almost none of the other occluder-edge pixels, although
// both are the nearest surface at their column.
TEST_P(MiddleburyTest, GroundTruthCallsEdgeTiesOccludedAndOtherEdgesVisible) {
  const auto scene = load(GetParam());
  tricam::EdgeTieStats st;
  const auto tie = tricam::occluderEdgeTies(scene, &st);
  (void)tie;
  ASSERT_GT(st.others, 100u);
  EXPECT_LT(double(st.others_occluded) / double(st.others), 0.1);
  if (GetParam().scale >= 16) {  // tsukuba: whole-pixel disparities, no ties
    EXPECT_EQ(st.ties, 0u);
  } else {
    ASSERT_GT(st.ties, 100u);
    EXPECT_GT(double(st.ties_occluded) / double(st.ties), 0.7);
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, MiddleburyTest,
                         ::testing::Values(Scene{"tsukuba", 16, 0.99}, Scene{"venus", 8, 0.94},
                                           Scene{"teddy", 4, 0.925}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Middlebury, MissingDirectoryNamesTheFile) {
  try {
    tricam::loadMiddlebury("/nonexistent/scene", 4);
    FAIL() << "expected an error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scene/disparity_left.png"), std::string::npos) << e.what();
  }
}

TEST(Middlebury, BadScaleIsRejected) { EXPECT_THROW(tricam::loadMiddlebury("x", 0), std::invalid_argument); }

}  // namespace
