// Category, colour and option parsing logic of tricam-view (pure functions).
#include <cmath>
#include <set>
#include <tuple>

#include <gtest/gtest.h>

#include <tricam/cli/cli.h>
#include <tricam/view/categories.h>
#include <tricam/view/options.h>

namespace tricam::view {
namespace {

// Two cameras: bit 0 = left, bit 1 = right; source c + 1 = coloured by camera c.
TEST(Classify, EachCategoryOfATwoCameraRig) {
  EXPECT_EQ(classify(3u, 0u, 1u, 2), Category::kSeenByAll);      // both see it, left colours it
  EXPECT_EQ(classify(1u, 0u, 1u, 2), Category::kSeenBySome);     // outside the right image
  EXPECT_EQ(classify(0u, 1u, 0u, 2), Category::kOccludedFirst);  // occluded in left, not compensated
  EXPECT_EQ(classify(1u, 2u, 1u, 2), Category::kOccludedOther);  // occluded in right, left colours it
  EXPECT_EQ(classify(2u, 1u, 2u, 2), Category::kCompensated);    // occluded in left, right colours it
  EXPECT_EQ(classify(0u, 0u, 0u, 2), Category::kNoColour);       // outside both images
}

TEST(Classify, Precedence) {
  // Occluded in both: left comes first.
  EXPECT_EQ(classify(0u, 3u, 0u, 2), Category::kOccludedFirst);
  // Compensated beats the occluded bits: first camera (0) occluded, camera 1 coloured it.
  EXPECT_EQ(classify(2u, 1u, 2u, 2), Category::kCompensated);
  // Only in the right image (outside the left): right is its first camera, so right colouring it is not
  // compensation.
  EXPECT_EQ(classify(2u, 0u, 2u, 2), Category::kSeenBySome);
  // Most-direct policy: both see it and the right one coloured it — not compensated (left is not occluded).
  EXPECT_EQ(classify(3u, 0u, 2u, 2), Category::kSeenByAll);
  // Three cameras, first (0) occluded, camera 2 colours: compensated.
  EXPECT_EQ(classify(4u, 3u, 3u, 3), Category::kCompensated);
  // Occluded in the right and in camera 2 but left colours it: kOccludedOther.
  EXPECT_EQ(classify(1u, 6u, 1u, 3), Category::kOccludedOther);
  // Inconsistent input (source = first camera, yet occluded there): the occlusion is shown.
  EXPECT_EQ(classify(0u, 1u, 1u, 2), Category::kOccludedFirst);
}

TEST(Classify, CameraCountDefinesEvery) {
  EXPECT_EQ(classify(3u, 0u, 1u, 3), Category::kSeenBySome);
  EXPECT_EQ(classify(7u, 0u, 1u, 3), Category::kSeenByAll);
  EXPECT_EQ(classify(1u, 0u, 1u, 1), Category::kSeenByAll);
}

TEST(Classify, FloatMasksNaNIsZero) {
  const float nan = std::nanf("");
  EXPECT_EQ(classify(3.0f, 0.0f, 1.0f, 2), Category::kSeenByAll);
  EXPECT_EQ(classify(nan, nan, nan, 2), Category::kNoColour);
  EXPECT_EQ(classify(2.0f, 1.0f, 2.0f, 2), Category::kCompensated);
  EXPECT_EQ(classify(-1.0f, 1.0f, 0.0f, 2), Category::kOccludedFirst);
}

TEST(Colours, CategoriesDistinctAndNotBlack) {
  std::set<std::tuple<int, int, int>> seen;
  for (int k = 0; k < kCategoryCount; ++k) {
    const Rgb c = categoryColour(static_cast<Category>(k));
    EXPECT_NE(c, (Rgb{0, 0, 0}));
    seen.insert({c.r, c.g, c.b});
  }
  EXPECT_EQ(seen.size(), static_cast<std::size_t>(kCategoryCount));
  EXPECT_EQ(categoryColour(Category::kNoColour), kNoColour);
}

TEST(Colours, Labels) {
  EXPECT_EQ(categoryLabel(Category::kOccludedFirst), "occluded in left");
  EXPECT_EQ(categoryLabel(Category::kOccludedOther), "occluded in right");
  EXPECT_EQ(categoryLabel(Category::kOccludedFirst, {"ccd0", "ccd1"}), "occluded in ccd0");
  EXPECT_EQ(categoryLabel(Category::kOccludedOther, {"a", "b", "c"}), "occluded in another camera");
  EXPECT_EQ(categoryLabel(Category::kSeenByAll), "seen by every camera");
}

TEST(Colours, Source) {
  EXPECT_EQ(sourceColour(0), kNoColour);
  EXPECT_NE(sourceColour(1), sourceColour(2));
  EXPECT_NE(sourceColour(1), kNoColour);
  EXPECT_EQ(sourceColour(9), sourceColour(1));  // cycles after 8 cameras
}

TEST(Colours, ColormapStops) {
  EXPECT_EQ(colormap(0.0), (Rgb{0, 0, 255}));
  EXPECT_EQ(colormap(0.25), (Rgb{0, 255, 255}));
  EXPECT_EQ(colormap(0.5), (Rgb{0, 255, 0}));
  EXPECT_EQ(colormap(0.75), (Rgb{255, 255, 0}));
  EXPECT_EQ(colormap(1.0), (Rgb{255, 0, 0}));
  EXPECT_EQ(colormap(0.125), (Rgb{0, 128, 255}));  // 127.5 rounds up
  EXPECT_EQ(colormap(-3.0), colormap(0.0));
  EXPECT_EQ(colormap(7.0), colormap(1.0));
  EXPECT_EQ(colormap(std::nan("")), colormap(0.0));
}

TEST(Colours, Blend) {
  EXPECT_EQ(blend({200, 30, 30}, {230, 25, 75}, 0.5), (Rgb{215, 28, 53}));  // 27.5 → 28, 52.5 → 53
  EXPECT_EQ(blend({10, 20, 30}, {0, 0, 0}, 0.0), (Rgb{10, 20, 30}));
  EXPECT_EQ(blend({10, 20, 30}, {1, 2, 3}, 1.0), (Rgb{1, 2, 3}));
}

TEST(Colours, FromPacked) { EXPECT_EQ(fromPacked(0xff102030u), (Rgb{0x10, 0x20, 0x30})); }

TEST(Options, Modes) {
  EXPECT_EQ(parseMode("rgb").mode, Mode::kRgb);
  EXPECT_EQ(parseMode("validity").mode, Mode::kValidity);
  EXPECT_EQ(parseMode("overlay").mode, Mode::kOverlay);
  EXPECT_EQ(parseMode("depth").field, "z");
  EXPECT_EQ(parseMode("amplitude").field, "amplitude");
  const ModeSpec f = parseMode("field:confidence");
  EXPECT_EQ(f.mode, Mode::kField);
  EXPECT_EQ(f.field, "confidence");
  EXPECT_EQ(toString(f), "field:confidence");
  EXPECT_THROW(parseMode("field:"), cli::UsageError);
  try {
    parseMode("colour");
    FAIL();
  } catch (const cli::UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("--mode: unknown mode 'colour'"), std::string::npos);
  }
}

TEST(Options, Views) {
  EXPECT_EQ(parseView("tof").kind, ViewKind::kTof);
  EXPECT_EQ(parseView("grid").kind, ViewKind::kGrid);
  const ViewSpec o = parseView("orbit:30,-20.5");
  EXPECT_EQ(o.kind, ViewKind::kOrbit);
  EXPECT_DOUBLE_EQ(o.azimuth_deg, 30);
  EXPECT_DOUBLE_EQ(o.elevation_deg, -20.5);
  const ViewSpec l = parseView("left");
  EXPECT_EQ(l.kind, ViewKind::kCamera);
  EXPECT_EQ(l.camera, "left");
  EXPECT_THROW(parseView("orbit:30"), cli::UsageError);
  EXPECT_THROW(parseView("orbit:a,b"), cli::UsageError);
  EXPECT_THROW(parseView("top:1"), cli::UsageError);
  EXPECT_THROW(parseView(""), cli::UsageError);
}

TEST(Options, SizeColourList) {
  int w = 0, h = 0;
  parseSize("640x480", "size", w, h);
  EXPECT_EQ(w, 640);
  EXPECT_EQ(h, 480);
  EXPECT_THROW(parseSize("640", "size", w, h), cli::UsageError);
  EXPECT_THROW(parseSize("0x10", "size", w, h), cli::UsageError);
  EXPECT_THROW(parseSize("10x-1", "size", w, h), cli::UsageError);
  EXPECT_EQ(parseColour("1,2,255", "background"), (Rgb{1, 2, 255}));
  EXPECT_THROW(parseColour("1,2", "background"), cli::UsageError);
  EXPECT_THROW(parseColour("1,2,256", "background"), cli::UsageError);
  EXPECT_EQ(splitList("a,,b"), (std::vector<std::string>{"a", "", "b"}));
  EXPECT_EQ(splitList("a,"), (std::vector<std::string>{"a", ""}));
}

}  // namespace
}  // namespace tricam::view

namespace {

TEST(Categories, MixedPixelsComeFirst) {
  using namespace tricam::view;
  EXPECT_EQ(classify(3.0f, 0.0f, 1.0f, 2, 1.0f), Category::kMixed);
  EXPECT_EQ(classify(2.0f, 1.0f, 2.0f, 2, 1.0f), Category::kMixed);  // before compensated
  EXPECT_EQ(classify(3.0f, 0.0f, 1.0f, 2, 0.0f), Category::kSeenByAll);
  EXPECT_EQ(classify(3.0f, 0.0f, 1.0f, 2), Category::kSeenByAll);  // clouds without the field
  EXPECT_EQ(categoryLabel(Category::kMixed), "mixed (flying) pixel");
}

}  // namespace
