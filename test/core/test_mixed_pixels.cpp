// The mixed-pixel detector: flying points between two surfaces are marked; planes (slanted ones included),
// steps' own edge points and noise within the amplitude's tolerance are not.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include <tricam/core/mixed_pixels.h>

namespace {

using namespace tricam;

constexpr int kW = 40, kH = 30;

std::vector<float> plane(float z0, float gx, float gy) {  // inverse depth linear in the image: a plane
  std::vector<float> z(kW * kH);
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < kW; ++c) z[r * kW + c] = 1.0f / (1.0f / z0 + gx * (c - kW / 2) + gy * (r - kH / 2));
  return z;
}

std::vector<std::uint8_t> detect(const std::vector<float>& z, const std::vector<std::uint16_t>* amp = nullptr,
                                 MixedPixelParams p = {}) {
  std::vector<std::uint8_t> m(z.size(), 7);
  detectMixedPixels(z.data(), amp ? amp->data() : nullptr, kW, kH, p, m.data());
  return m;
}

int count(const std::vector<std::uint8_t>& m) {
  int n = 0;
  for (auto v : m) n += v != 0;
  return n;
}

TEST(MixedPixels, FlatAndSlantedPlanesHaveNone) {
  EXPECT_EQ(count(detect(plane(1.5f, 0.0f, 0.0f))), 0);
  // Steep: 1/z changes by 0.01 per pixel, the depth by up to ~10 % per pixel at the far side.
  EXPECT_EQ(count(detect(plane(1.5f, 0.01f, 0.0f))), 0);
  EXPECT_EQ(count(detect(plane(1.2f, 0.004f, -0.012f))), 0);
}

TEST(MixedPixels, PointsBetweenTwoSurfacesAreMarkedAndTheSurfacesEdgesAreNot) {
  std::vector<float> z(kW * kH, 2.0f);
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < 20; ++c) z[r * kW + c] = 1.0f;  // near surface on the left
  for (int r = 5; r < 25; ++r) z[r * kW + 20] = 1.4f;  // a flying point between them on rows 5..24
  const auto m = detect(z);
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < kW; ++c) {
      const bool flying = c == 20 && r >= 5 && r < 25;
      EXPECT_EQ(m[r * kW + c], flying ? 1 : 0) << "row " << r << " column " << c;
    }
}

TEST(MixedPixels, InvalidNeighboursGiveNoEvidenceAndInvalidPointsAreNotMarked) {
  std::vector<float> z(kW * kH, 2.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int r = 0; r < kH; ++r) z[r * kW + 10] = nan;  // a column without depth
  for (int r = 0; r < kH; ++r) z[r * kW + 11] = 1.2f;  // a near strip right of the hole: its left side has no
                                                       // depth, only its right side is inconsistent
  EXPECT_EQ(count(detect(z)), 0);
  std::vector<float> far(kW * kH, 2.0f);
  far[7 * kW + 7] = 1.4f;  // isolated: inconsistent with all four sides
  const auto m = detect(far);
  EXPECT_EQ(m[7 * kW + 7], 1);
  EXPECT_EQ(count(m), 1);
}

TEST(MixedPixels, DarkPixelsGetTheirNoiseAsTolerance) {
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, 0.02f);  // 2 cm: what the SR4000 gives at a raw amplitude of ~400
  std::vector<float> z(kW * kH);
  for (auto& v : z) v = 2.5f + noise(rng);
  std::vector<std::uint16_t> dark(kW * kH, static_cast<std::uint16_t>(400 << 2));
  MixedPixelParams p;
  const int without_amplitude = count(detect(z, nullptr, p));
  const int with_amplitude = count(detect(z, &dark, p));
  EXPECT_GT(without_amplitude, 20);  // 5 mm + 1 % cannot tell 2 cm noise from flying points
  EXPECT_EQ(with_amplitude, 0);
}

TEST(MixedPixels, DisabledMarksNothingAndBadParametersAreRejected) {
  std::vector<float> z(kW * kH, 2.0f);
  z[7 * kW + 7] = 1.4f;
  MixedPixelParams off;
  off.enabled = false;
  EXPECT_EQ(count(detect(z, nullptr, off)), 0);
  MixedPixelParams bad;
  bad.depth_rel = -1.0f;
  EXPECT_THROW(validate(bad), std::invalid_argument);
  bad = MixedPixelParams{};
  bad.amplitude_ref = 0.0f;
  EXPECT_THROW(validate(bad), std::invalid_argument);
  EXPECT_EQ(parseMixedPolicy("drop"), MixedPolicy::kDrop);
  EXPECT_EQ(parseMixedPolicy("keep"), MixedPolicy::kKeep);
  EXPECT_STREQ(toString(parseMixedPolicy("uncolour")), "uncolour");
  EXPECT_THROW(parseMixedPolicy("hide"), std::invalid_argument);
}

}  // namespace

namespace {

// The detector class (candidates first, tabulated noise) gives the reference's marks on random frames: planes,
// steps, flying points, invalid points and random amplitudes.
TEST(MixedPixels, DetectorMatchesTheReference) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<float> z = plane(0.8f + 2.0f * unit(rng), 0.01f * (unit(rng) - 0.5f), 0.01f * (unit(rng) - 0.5f));
    for (auto& v : z) {
      const float u = unit(rng);
      if (u < 0.05f) v = std::numeric_limits<float>::quiet_NaN();
      else if (u < 0.07f) v = 0.0f;
      else if (u < 0.25f) v *= 0.5f + unit(rng);
      else v += 0.01f * (unit(rng) - 0.5f);
    }
    std::vector<std::uint16_t> amp(z.size());
    for (auto& a : amp) a = static_cast<std::uint16_t>(static_cast<int>(unit(rng) * 3000) << 2);
    MixedPixelParams p;
    p.noise_sigmas = trial % 3 == 0 ? 0.0f : 4.0f;
    std::vector<std::uint8_t> ref(z.size()), fast(z.size(), 9);
    detectMixedPixels(z.data(), amp.data(), kW, kH, p, ref.data());
    MixedPixelDetector det(kW, kH, p);
    det.detect(z.data(), trial % 2 ? amp.data() : nullptr, fast.data());
    if (trial % 2 == 0) detectMixedPixels(z.data(), nullptr, kW, kH, p, ref.data());
    ASSERT_EQ(fast, ref) << "trial " << trial;
    ASSERT_GT(count(ref), 0);
  }
}

}  // namespace
