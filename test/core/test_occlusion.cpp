// Occlusion kernels: the paper's order-constraint steps, the improved scan, the z-buffer detector.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include <tricam/core/occlusion.h>

namespace {

using namespace tricam;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

OcclusionParams paper(float alpha) {
  OcclusionParams p;
  p.method = OcclusionMethod::kPaper;
  p.alpha = alpha;
  return p;
}

OcclusionParams improved(float alpha = 0.0f, int dilation = 0, float guard = 0.0f) {
  OcclusionParams p;
  p.method = OcclusionMethod::kImproved;
  p.alpha = alpha;
  p.dilation = dilation;
  p.outlier_guard = guard;
  return p;
}

// Runs one forward line with every point kVisible; returns the indices that became kOccluded.
std::vector<int> occludedIndices(const std::vector<float>& key, const OcclusionParams& p,
                                 const std::vector<float>* depth = nullptr) {
  std::vector<std::uint8_t> st(key.size(), kVisible);
  detectOcclusionLine(key.data(), 1.0f, depth ? depth->data() : nullptr, st.data(), 0, 1,
                      static_cast<int>(key.size()), p);
  std::vector<int> out;
  for (std::size_t i = 0; i < st.size(); ++i) {
    if (st[i] == kOccluded) out.push_back(static_cast<int>(i));
    else EXPECT_EQ(st[i], kVisible);
  }
  return out;
}

std::vector<int> range(int a, int b) {  // a..b inclusive
  std::vector<int> r;
  for (int i = a; i <= b; ++i) r.push_back(i);
  return r;
}

std::vector<int> cat(std::vector<int> a, const std::vector<int>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// ---------------------------------------------------------------------------------------------------------
// Paper mode. Rules: a run starts at i where U[i] < U[i-1]; k = the largest count with U[i-1+j] <= U[i-1] for
// all j = 1..k; it is marked from i to i-1+floor(k(1+alpha)+0.5) (clamped to the row); scanning resumes after
// the marked span (so the next comparison is between the element after the span and the last marked one);
// a run that reaches the end of the row is occluded to the end.

// Row A: U = {0, 1, 2, 3, 1.5, 1.8, 2.5, 4, 5, 6, 7, 8}  (n = 12)
//   i = 1..3: increasing, no run. i = 4: 1.5 < 3 → run, ref U[3] = 3.
//   k: U[4] = 1.5 ≤ 3 (1), U[5] = 1.8 ≤ 3 (2), U[6] = 2.5 ≤ 3 (3), U[7] = 4 > 3 → k = 3, not at the end.
//   α = 0:   last = 3 + floor(3·1.0 + 0.5) = 3 + 3 = 6 → marks 4..6. Resume at 7: 4 < U[6] = 2.5? no; 5, 6, 7, 8
//            increasing → no more runs.
//   α = 0.5: last = 3 + floor(4.5 + 0.5) = 8 → marks 4..8. Resume at 9: 6 < U[8] = 5? no; 10, 11 no.
//   α = 1:   last = 3 + floor(6 + 0.5) = 9 → marks 4..9. Resume at 10: 7 < 6? no; 11 no.
const std::vector<float> kRowA = {0, 1, 2, 3, 1.5f, 1.8f, 2.5f, 4, 5, 6, 7, 8};

TEST(PaperOcclusion, RowASingleRun) {
  EXPECT_EQ(occludedIndices(kRowA, paper(0.0f)), range(4, 6));
  EXPECT_EQ(occludedIndices(kRowA, paper(0.5f)), range(4, 8));
  EXPECT_EQ(occludedIndices(kRowA, paper(1.0f)), range(4, 9));
}

// Row B (run reaches the end): U = {0, 1, 2, 5, 6, 3, 6, 4, 5.5, 2}  (n = 10)
//   i = 1..4 increasing. i = 5: 3 < 6 → run, ref U[4] = 6.
//   k: 3 ≤ 6 (1), U[6] = 6 ≤ 6 (2, equality extends), 4 (3), 5.5 (4), 2 (5); i + k = 10 = n → the run
//   reaches the end of the row ⇒ 5..9 occluded whatever α.
const std::vector<float> kRowB = {0, 1, 2, 5, 6, 3, 6, 4, 5.5f, 2};

TEST(PaperOcclusion, RowBRunReachesRowEnd) {
  EXPECT_EQ(occludedIndices(kRowB, paper(0.0f)), range(5, 9));
  EXPECT_EQ(occludedIndices(kRowB, paper(0.5f)), range(5, 9));
  EXPECT_EQ(occludedIndices(kRowB, paper(1.0f)), range(5, 9));
}

// Row C (two runs; the second one's widening is clamped at the row end): U = {0, 2, 4, 3, 5, 6, 8, 7, 6.5, 9}
//   Run 1: i = 3: 3 < 4, ref 4; k: 3 ≤ 4 (1), U[4] = 5 > 4 → k = 1.
//   Run 2: starts at 7 (7 < 8), ref 8; k: 7 (1), 6.5 (2), U[9] = 9 > 8 → k = 2.
//   α = 0:   run 1: last = 2 + floor(1 + 0.5) = 3 → {3}. Resume at 4: 5 < U[3] = 3? no; 6 < 5 no; 8 < 6 no;
//            i = 7: 7 < 8 → run 2: last = 6 + floor(2 + 0.5) = 8 → {7, 8}. Resume at 9: 9 < 6.5? no.
//            ⇒ {3, 7, 8}
//   α = 0.5: run 1: last = 2 + floor(1.5 + 0.5) = 4 → {3, 4}. Resume at 5: 6 < U[4] = 5? no; 8 < 6 no;
//            i = 7: run 2 (k = 2): last = 6 + floor(3 + 0.5) = 9 → {7, 8, 9}. ⇒ {3, 4, 7, 8, 9}
//   α = 1:   run 1: last = 2 + floor(2 + 0.5) = 4 → {3, 4}. Resume at 5 as above; run 2: last =
//            6 + floor(4 + 0.5) = 10 > n − 1 = 9 → clamped to 9 → {7, 8, 9}. ⇒ {3, 4, 7, 8, 9}
const std::vector<float> kRowC = {0, 2, 4, 3, 5, 6, 8, 7, 6.5f, 9};

TEST(PaperOcclusion, RowCTwoRunsAndClampAtRowEnd) {
  EXPECT_EQ(occludedIndices(kRowC, paper(0.0f)), (std::vector<int>{3, 7, 8}));
  EXPECT_EQ(occludedIndices(kRowC, paper(0.5f)), (std::vector<int>{3, 4, 7, 8, 9}));
  EXPECT_EQ(occludedIndices(kRowC, paper(1.0f)), (std::vector<int>{3, 4, 7, 8, 9}));
}

// Row D (step 4: the comparison after a span is with the last marked element):
//   U = {0, 1, 2, 3, 1.5, 1.8, 2.5, 4, 5, 4.8, 7, 8}  (n = 12). Run 1 as in row A: i = 4, ref 3, k = 3.
//   α = 0:   marks 4..6. Resume at 7: 4 < 2.5 no; 5 < 4 no; i = 9: 4.8 < 5 → run 2, ref U[8] = 5,
//            k: 4.8 (1), U[10] = 7 > 5 → k = 1; last = 8 + floor(1.5) = 9 → {9}. Resume 10: 7 < 4.8 no;
//            11 no. ⇒ {4, 5, 6, 9}
//   α = 0.5: marks 4..8. Resume at 9: compares U[9] = 4.8 with the last marked U[8] = 5 → run 2, k = 1;
//            last = 8 + floor(1.5 + 0.5) = 10 → {9, 10}. Resume at 11: 8 < 7 no. ⇒ 4..10
//   α = 1:   marks 4..9 (swallows run 2). Resume at 10: 7 < U[9] = 4.8? no; 11: 8 < 7 no. ⇒ 4..9
const std::vector<float> kRowD = {0, 1, 2, 3, 1.5f, 1.8f, 2.5f, 4, 5, 4.8f, 7, 8};

TEST(PaperOcclusion, RowDResumeComparesWithLastMarked) {
  EXPECT_EQ(occludedIndices(kRowD, paper(0.0f)), cat(range(4, 6), {9}));
  EXPECT_EQ(occludedIndices(kRowD, paper(0.5f)), range(4, 10));
  EXPECT_EQ(occludedIndices(kRowD, paper(1.0f)), range(4, 9));
}

TEST(PaperOcclusion, MonotonicRowHasNoOcclusion) {
  EXPECT_TRUE(occludedIndices({0, 1, 1, 2, 3, 3, 3, 4}, paper(1.0f)).empty());  // equal keys are in order
}

TEST(PaperOcclusion, OnlyVisiblePointsBecomeOccluded) {
  std::vector<std::uint8_t> st(kRowA.size(), kVisible);
  st[5] = kOutside;
  st[6] = kNoDepth;
  st[8] = kOccluded;
  detectOcclusionLine(kRowA.data(), 1.0f, nullptr, st.data(), 0, 1, static_cast<int>(kRowA.size()), paper(0.5f));
  // α = 0.5 marks 4..8 (row A).
  const std::vector<std::uint8_t> expected = {kVisible, kVisible, kVisible,  kVisible,  kOccluded, kOutside,
                                              kNoDepth, kOccluded, kOccluded, kVisible, kVisible,  kVisible};
  EXPECT_EQ(st, expected);
}

TEST(PaperOcclusion, SignAndReversedStrideScanRightToLeft) {
  // Lay row C out physically reversed with negated keys: scanning it from the right with sign −1 is the
  // forward scan of row C.
  for (float alpha : {0.0f, 0.5f, 1.0f}) {
    const int n = static_cast<int>(kRowC.size());
    std::vector<float> phys(n);
    for (int m = 0; m < n; ++m) phys[m] = -kRowC[n - 1 - m];
    std::vector<std::uint8_t> st(n, kVisible);
    detectOcclusionLine(phys.data(), -1.0f, nullptr, st.data(), n - 1, -1, n, paper(alpha));
    std::vector<int> got;
    for (int m = n - 1; m >= 0; --m)
      if (st[m] == kOccluded) got.push_back(n - 1 - m);
    EXPECT_EQ(got, occludedIndices(kRowC, paper(alpha))) << "alpha " << alpha;
  }
  // Also inside a larger buffer with an offset start and stride 2 (a column-like layout).
  std::vector<float> buf(2 * kRowA.size() + 3, 100.0f);
  const int n = static_cast<int>(kRowA.size());
  for (int j = 0; j < n; ++j) buf[3 + 2 * (n - 1 - j)] = -kRowA[j];
  std::vector<std::uint8_t> st(buf.size(), kVisible);
  detectOcclusionLine(buf.data(), -1.0f, nullptr, st.data(), 3 + 2 * (n - 1), -2, n, paper(0.0f));
  std::vector<int> got;
  for (int j = 0; j < n; ++j)
    if (st[3 + 2 * (n - 1 - j)] == kOccluded) got.push_back(j);
  EXPECT_EQ(got, range(4, 6));
  for (std::size_t i = 0; i < buf.size(); ++i)
    if (i < 3 || (i - 3) % 2 == 1) {
      EXPECT_EQ(st[i], kVisible) << "touched a point outside the line: " << i;
    }
}

// A 12 × 5 grid of keys (rows of "u", columns of "v") with runs in both directions.
struct Grid {
  int w = 12, h = 5;
  std::vector<float> u, v, depth;
  Grid() {
    std::mt19937 rng(42);
    std::uniform_real_distribution<float> jump(-3.0f, 4.0f);
    u.resize(w * h);
    v.resize(w * h);
    depth.assign(w * h, 2.0f);
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) {
        u[r * w + c] = c * 1.0f + jump(rng);
        v[r * w + c] = r * 1.0f + jump(rng);
      }
  }
};

TEST(OcclusionScan, ReversePlanEqualsManualReversedLines) {
  const Grid g;
  for (const OcclusionParams& p : {paper(0.0f), paper(0.5f), improved(0.0f, 1, 0.0f), improved(0.5f, 0, 0.1f)}) {
    // Rows, reverse.
    std::vector<std::uint8_t> a(g.w * g.h, kVisible), b(g.w * g.h, kVisible);
    detectOcclusionScan(g.u.data(), g.v.data(), g.depth.data(), a.data(), g.w, g.h, ScanPlan{true, true}, p);
    for (int r = 0; r < g.h; ++r)
      detectOcclusionLine(g.u.data(), -1.0f, g.depth.data(), b.data(), r * g.w + g.w - 1, -1, g.w, p);
    EXPECT_EQ(a, b);
    int occluded = 0;
    for (auto s : a) occluded += s == kOccluded;
    EXPECT_GT(occluded, 0) << "the grid should exercise some runs";
    // Rows, forward.
    std::fill(a.begin(), a.end(), kVisible);
    std::fill(b.begin(), b.end(), kVisible);
    detectOcclusionScan(g.u.data(), g.v.data(), g.depth.data(), a.data(), g.w, g.h, ScanPlan{true, false}, p);
    for (int r = 0; r < g.h; ++r) detectOcclusionLine(g.u.data(), 1.0f, g.depth.data(), b.data(), r * g.w, 1, g.w, p);
    EXPECT_EQ(a, b);
    // Columns, reverse.
    std::fill(a.begin(), a.end(), kVisible);
    std::fill(b.begin(), b.end(), kVisible);
    detectOcclusionScan(g.u.data(), g.v.data(), g.depth.data(), a.data(), g.w, g.h, ScanPlan{false, true}, p);
    for (int c = 0; c < g.w; ++c)
      detectOcclusionLine(g.v.data(), -1.0f, g.depth.data(), b.data(), (g.h - 1) * g.w + c, -g.w, g.h, p);
    EXPECT_EQ(a, b);
    // Columns, forward.
    std::fill(a.begin(), a.end(), kVisible);
    std::fill(b.begin(), b.end(), kVisible);
    detectOcclusionScan(g.u.data(), g.v.data(), g.depth.data(), a.data(), g.w, g.h, ScanPlan{false, false}, p);
    for (int c = 0; c < g.w; ++c) detectOcclusionLine(g.v.data(), 1.0f, g.depth.data(), b.data(), c, g.w, g.h, p);
    EXPECT_EQ(a, b);
  }
}

TEST(OcclusionScan, ReversedRowOfGridMatchesHandResult) {
  // Row C physically reversed and negated in row 1 of a 10 × 2 grid; a reverse row plan must find row C's
  // α = 0 result {3, 7, 8} (counted from the right).
  const int w = 10, h = 2;
  std::vector<float> u(w * h), v(w * h, 0.0f);
  for (int c = 0; c < w; ++c) {
    u[c] = static_cast<float>(c);  // row 0: u grows to the right, in order for a right-to-left scan of −u
    u[w + c] = -kRowC[w - 1 - c];
  }
  std::vector<std::uint8_t> st(w * h, kVisible);
  detectOcclusionScan(u.data(), v.data(), nullptr, st.data(), w, h, ScanPlan{true, true}, paper(0.0f));
  for (int c = 0; c < w; ++c) EXPECT_EQ(st[c], kVisible);
  std::vector<int> got;
  for (int c = w - 1; c >= 0; --c)
    if (st[w + c] == kOccluded) got.push_back(w - 1 - c);
  EXPECT_EQ(got, (std::vector<int>{3, 7, 8}));
}

// ---------------------------------------------------------------------------------------------------------
// Improved mode (surface segments with a parallax test). With footprint 1, a surface with disparity d puts
// line point i at key i + d, so "par" = key − i is its disparity. Defaults: margin 0.5, min_parallax 1,
// connect 2, tolerance 0.05; the helper sets alpha, dilation and the outlier guard.
//
// Base row: background (disparity 0) at 0..2 and 6..13, foreground (disparity 3) at 3..5:
//   i    0 1 2 3 4 5 6 7 8 9 10 11 12 13
//   key  0 1 2 6 7 8 6 7 8 9 10 11 12 13
// Segments: [0, 2] (par 0) and, after the jump of 4 > connect, [6, 8] (par 3). Points 6, 7, 8 have keys inside
// (6 − 0.5, 8 + 0.5) and parallax 0, 3 below the foreground's ⇒ hidden (k = 3). Key 9 is past 8.5 ⇒ visible.
std::vector<float> baseRow() { return {0, 1, 2, 6, 7, 8, 6, 7, 8, 9, 10, 11, 12, 13}; }

TEST(ImprovedOcclusion, ForegroundHidesWhatIsBehindIt) {
  EXPECT_EQ(occludedIndices(baseRow(), improved()), range(6, 8));
  // The same row scanned from the right with sign −1 and a reversed layout.
  const auto U = baseRow();
  const int n = static_cast<int>(U.size());
  std::vector<float> phys(n);
  for (int m = 0; m < n; ++m) phys[m] = -U[n - 1 - m];
  std::vector<std::uint8_t> st(n, kVisible);
  detectOcclusionLine(phys.data(), -1.0f, nullptr, st.data(), n - 1, -1, n, improved());
  std::vector<int> got;
  for (int m = n - 1; m >= 0; --m)
    if (st[m] == kOccluded) got.push_back(n - 1 - m);
  EXPECT_EQ(got, range(6, 8));
}

TEST(ImprovedOcclusion, NaNInsideRunDoesNotBreakIt) {
  // Base row with point 7 invalid: 6 and 8 are still hidden (7 is skipped, it neither ends nor starts a run).
  auto U = baseRow();
  U[7] = kNaN;
  std::vector<std::uint8_t> st(U.size(), kVisible);
  st[7] = kNoDepth;
  detectOcclusionLine(U.data(), 1.0f, nullptr, st.data(), 0, 1, static_cast<int>(U.size()), improved());
  std::vector<std::uint8_t> expected(U.size(), kVisible);
  expected[6] = expected[8] = kOccluded;
  expected[7] = kNoDepth;
  EXPECT_EQ(st, expected);
  // Paper mode: run at 6 (6 < 8), but NaN <= 8 is false so k = 1 → {6}; then 8 is compared with NaN → missed.
  EXPECT_EQ(occludedIndices(U, paper(0.0f)), (std::vector<int>{6}));
  // With dilation 1 the far-end point after the run (9) is marked too: the run spans the NaN.
  EXPECT_EQ(occludedIndices(U, improved(0.0f, 1)), (std::vector<int>{6, 8, 9}));
}

TEST(ImprovedOcclusion, NaNRightAfterEdgeDoesNotHideRunStart) {
  // Base row with point 6, the first background point after the foreground, invalid.
  auto U = baseRow();
  U[6] = kNaN;
  EXPECT_EQ(occludedIndices(U, improved()), (std::vector<int>{7, 8}));
  // Paper mode compares U[6] = NaN < 8 (false) and then 7 < NaN (false): the run start is missed entirely.
  EXPECT_TRUE(occludedIndices(U, paper(0.0f)).empty());
  // An invalid point in a single plane starts nothing.
  std::vector<float> plane = {0, 1, 2, kNaN, 4, 5, 6, 7};
  EXPECT_TRUE(occludedIndices(plane, improved(0.0f, 1)).empty());
  plane = {0, 1, 2, kNaN, kNaN, 5, 6, 7};
  EXPECT_TRUE(occludedIndices(plane, improved(0.0f, 1)).empty());
}

TEST(ImprovedOcclusion, OutlierGuard) {
  // A background plane (key = i, depth 2) with one flying pixel at i = 3: 4× nearer than both neighbours,
  // projecting far ahead (key 33, parallax 30).
  std::vector<float> U(40), D(40, 2.0f);
  for (int i = 0; i < 40; ++i) U[i] = static_cast<float>(i);
  U[3] = 33.0f;
  D[3] = 0.5f;
  // Guarded (0.1): the outlier is no occluder, nothing is flagged.
  EXPECT_TRUE(occludedIndices(U, improved(0.0f, 0, 0.1f), &D).empty());
  // Unguarded: its segment [33, 33] ± 0.5 hides the background point that lands there, i = 33, and with
  // alpha 1 / dilation 2 the false run grows.
  EXPECT_EQ(occludedIndices(U, improved(0.0f, 0, 0.0f), &D), (std::vector<int>{33}));
  EXPECT_EQ(occludedIndices(U, improved(1.0f, 2, 0.0f), &D), range(33, 36));
  EXPECT_TRUE(occludedIndices(U, improved(1.0f, 2, 0.1f), &D).empty());
  // Without depth the guard cannot act.
  EXPECT_EQ(occludedIndices(U, improved(0.0f, 0, 0.1f)), (std::vector<int>{33}));
  // A real nearer surface (two points, so neither is isolated) still occludes with the guard on:
  // keys 0 1 2 [13 14] 5 6 ... : the pole at parallax 10 hides keys in (12.5, 14.5) = points 13 and 14.
  std::vector<float> U2(20), D2(20, 2.0f);
  for (int i = 0; i < 20; ++i) U2[i] = static_cast<float>(i);
  U2[3] = 13;
  U2[4] = 14;
  D2[3] = D2[4] = 0.5f;
  EXPECT_EQ(occludedIndices(U2, improved(0.0f, 0, 0.1f), &D2), range(13, 14));
}

TEST(ImprovedOcclusion, ThinOccluderHidesOnlyWhatIsBehindIt) {
  // The pole of the previous test without depth: unlike a running maximum (which would flag 5..14), only the
  // two background points behind it are hidden.
  std::vector<float> U(20);
  for (int i = 0; i < 20; ++i) U[i] = static_cast<float>(i);
  U[3] = 13;
  U[4] = 14;
  EXPECT_EQ(occludedIndices(U, improved()), range(13, 14));
  // Paper mode sees one long run: at 5 (5 < 14), ref 14, k = 10 (keys 5..14 <= 14) → 5..14.
  EXPECT_EQ(occludedIndices(U, paper(0.0f)), range(5, 14));
}

TEST(ImprovedOcclusion, DilationAndAlpha) {
  // Base row: run 6..8 (k = 3) ends at 9.
  const auto U = baseRow();
  EXPECT_EQ(occludedIndices(U, improved(0.0f, 0)), range(6, 8));
  EXPECT_EQ(occludedIndices(U, improved(0.0f, 1)), range(6, 9));  // exactly one extra point
  EXPECT_EQ(occludedIndices(U, improved(0.0f, 2)), range(6, 10));
  EXPECT_EQ(occludedIndices(U, improved(0.3f, 0)), range(6, 9));   // round(0.9) = 1
  EXPECT_EQ(occludedIndices(U, improved(0.5f, 0)), range(6, 10));  // round(1.5) = 2
  EXPECT_EQ(occludedIndices(U, improved(1.0f, 0)), range(6, 11));  // round(3) = 3
  EXPECT_EQ(occludedIndices(U, improved(1.0f, 1)), range(6, 12));  // 1 + 3
}

TEST(ImprovedOcclusion, MinParallax) {
  // Foreground only 0.8 px of parallax nearer: no colour-pixel difference, not an occluder by default.
  const std::vector<float> U = {0, 1, 2, 3.8f, 4.8f, 5.8f, 6, 7, 8, 9};
  EXPECT_TRUE(occludedIndices(U, improved()).empty());
  OcclusionParams p = improved();
  p.min_parallax = 0.5f;
  // Key 6 lies within 5.8 + 0.5 and the foreground is 0.8 > 0.5 nearer ⇒ hidden; key 7 is past 6.3.
  EXPECT_EQ(occludedIndices(U, p), (std::vector<int>{6}));
}

TEST(ImprovedOcclusion, FootprintScalesTheMargin) {
  // The base row with every key scaled by 4.4 (the synthetic rig's colour/ToF focal ratio) and footprint 4.4
  // gives the unscaled result.
  auto U = baseRow();
  for (float& k : U) k *= 4.4f;
  auto run = [](const std::vector<float>& key, float footprint) {
    std::vector<std::uint8_t> st(key.size(), kVisible);
    detectOcclusionLine(key.data(), 1.0f, nullptr, st.data(), 0, 1, static_cast<int>(key.size()), improved(),
                        footprint);
    std::vector<int> got;
    for (std::size_t i = 0; i < st.size(); ++i)
      if (st[i] == kOccluded) got.push_back(static_cast<int>(i));
    return got;
  };
  EXPECT_EQ(run(U, 4.4f), range(6, 8));
  // Point 9 moved to key 36.7, 1.5 past the foreground's last key 35.2: inside the margin of half a footprint
  // (2.2) with footprint 4.4, outside it (0.5) with footprint 1.
  U[9] = 36.7f;
  EXPECT_EQ(run(U, 4.4f), range(6, 9));
  EXPECT_EQ(run(U, 1.0f), range(6, 8));
}

/// Random parameters of the improved detector (every option, including quantize, tolerance and the guard).
OcclusionParams randomImprovedParams(std::mt19937& rng, float* footprint) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  OcclusionParams p;
  p.method = OcclusionMethod::kImproved;
  p.alpha = unit(rng) < 0.5f ? 0.0f : unit(rng);
  p.dilation = static_cast<int>(unit(rng) * 3);
  p.margin = unit(rng) < 0.2f ? 0.0f : unit(rng);
  p.min_parallax = unit(rng) * 2.0f;
  p.quantize = unit(rng) < 0.25f;
  p.connect = 0.5f + unit(rng) * 2.5f;
  p.tolerance = unit(rng) < 0.2f ? 0.0f : unit(rng) * 0.2f;
  p.outlier_guard = unit(rng) < 0.3f ? 0.0f : unit(rng) * 0.3f;
  *footprint = 0.5f + unit(rng) * 4.0f;
  return p;
}

/** \brief Fills line points i = 0 … n − 1 at index start + i·stride of key, depth and st with a surface
 * profile: piecewise planes at random disparities, noise, dropouts (NaN and infinite keys, NaN depths), near
 * outliers, sawtooth stretches (many short segments, beyond the 32 kept) and exact repeats; `style` picks the
 * sawtooth and one-segment-per-point variants. Reversed lines (stride < 0) carry negated keys (sign −1). */
void fillRandomLine(std::mt19937& rng, int style, int n, std::ptrdiff_t start, std::ptrdiff_t stride,
                    float footprint, float* key, float* depth, std::uint8_t* st) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  float disparity = 0.0f;
  const float noise = unit(rng) < 0.5f ? 0.0f : unit(rng) * 0.5f;
  for (int i = 0; i < n; ++i) {
    if (unit(rng) < 0.05f) disparity = (unit(rng) - 0.3f) * 20.0f;
    float k = footprint * static_cast<float>(i) + disparity + noise * (unit(rng) - 0.5f);
    if (style % 7 == 3 && i % 4 == 0) k -= 3.0f * footprint;  // sawtooth
    if (style % 11 == 5) {  // one segment per point (jumps > connect), then back over the oldest ones
      const int half = std::min(n / 2, 40);
      k = i < half ? 4.0f * footprint * static_cast<float>(i) : 4.0f * footprint * static_cast<float>(i - half);
    }
    float d = 3.0f / (1.0f + std::max(disparity, -0.5f) * 0.1f);
    const float r = unit(rng);
    if (r < 0.03f) k = kNaN;
    else if (r < 0.04f) k = std::numeric_limits<float>::infinity();
    else if (r < 0.06f) d *= 0.5f;  // a near outlier
    else if (r < 0.07f) d = kNaN;
    else if (r < 0.09f && i > 0) k = key[start + (i - 1) * stride] * (stride < 0 ? -1.0f : 1.0f);
    const std::ptrdiff_t idx = start + i * stride;
    key[idx] = stride < 0 ? -k : k;
    depth[idx] = d;
    const float s = unit(rng);
    st[idx] = s < 0.85f ? kVisible : s < 0.9f ? kOutside : s < 0.95f ? kNoDepth : kOccluded;
  }
}

TEST(ImprovedOcclusion, MatchesReferenceImplementation) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  int occluded_total = 0, lines = 0;
  for (int trial = 0; trial < 600; ++trial) {
    float footprint = 1.0f;
    const OcclusionParams p = randomImprovedParams(rng, &footprint);
    // Lengths across the kernel's chunk size (256), short lines and a single point.
    const int lengths[] = {1, 2, 3, 17, 176, 255, 256, 257, 640, 1000};
    const int n = lengths[trial % 10];
    const int stride_choice = trial % 3;  // 1, −1, or a column-like stride
    const std::ptrdiff_t stride = stride_choice == 0 ? 1 : stride_choice == 1 ? -1 : 5;
    const std::ptrdiff_t span = (n - 1) * (stride < 0 ? -stride : stride) + 1;
    const std::ptrdiff_t start = stride < 0 ? span - 1 : 0;
    std::vector<float> key(span, 1e6f), depth(span, 2.0f);
    std::vector<std::uint8_t> st(span, kVisible), ref(span);
    fillRandomLine(rng, trial, n, start, stride, footprint, key.data(), depth.data(), st.data());
    ref = st;
    const float sign = stride < 0 ? -1.0f : 1.0f;
    const float* dp = unit(rng) < 0.1f ? nullptr : depth.data();
    detectOcclusionLine(key.data(), sign, dp, st.data(), start, stride, n, p, footprint);
    detail::improvedOcclusionLineReference(key.data(), sign, dp, ref.data(), start, stride, n, p, footprint);
    ASSERT_EQ(st, ref) << "trial " << trial << " n " << n << " stride " << stride;
    for (auto v : st) occluded_total += v == kOccluded;
    ++lines;
  }
  EXPECT_GT(occluded_total, lines);  // the lines do exercise the detector
}

// detectOcclusionScan over whole grids takes the row kernels (one call for all rows, the next row's pre-pass
// issued before this row's scan; AVX2 and AVX-512 pre-passes of their own), which detectOcclusionLine does
// not. Every row must still be the reference's line. CTest runs this at every SIMD level.
TEST(ImprovedOcclusion, GridRowsMatchReferenceImplementation) {
  std::mt19937 rng(77);
  int occluded_total = 0, rows_total = 0;
  for (int trial = 0; trial < 240; ++trial) {
    float footprint = 1.0f;
    const OcclusionParams p = randomImprovedParams(rng, &footprint);
    // Widths around the pre-passes' blocks (8, 16) and chunk (256), the SR4000's 176, and a row of one.
    const int widths[] = {1, 2, 7, 8, 9, 15, 16, 17, 31, 32, 33, 176, 255, 256, 257, 300};
    const int w = widths[trial % 16], h = 1 + trial % 4;
    const bool reverse = (trial / 16) % 2 == 1;
    const std::size_t n = static_cast<std::size_t>(w) * h;
    std::vector<float> u(n), v(n, 0.0f), depth(n), key(n);
    std::vector<std::uint8_t> st(n), ref(n);
    for (int r = 0; r < h; ++r) {  // the profile along the scan: u falls along memory for a reversed scan
      const std::ptrdiff_t row = static_cast<std::ptrdiff_t>(r) * w;
      fillRandomLine(rng, trial + r, w, reverse ? row + w - 1 : row, reverse ? -1 : 1, footprint, u.data(),
                     depth.data(), st.data());
    }
    ref = st;
    const float* dp = trial % 10 == 9 ? nullptr : depth.data();
    detectOcclusionScan(u.data(), v.data(), dp, st.data(), w, h, ScanPlan{true, reverse}, p, footprint);
    const float sign = reverse ? -1.0f : 1.0f;
    for (int r = 0; r < h; ++r) {
      const std::ptrdiff_t row = static_cast<std::ptrdiff_t>(r) * w;
      detail::improvedOcclusionLineReference(u.data(), sign, dp, ref.data(), reverse ? row + w - 1 : row, reverse ? -1 : 1, w, p,
                            footprint);
    }
    ASSERT_EQ(st, ref) << "trial " << trial << " width " << w << " rows " << h << (reverse ? " reversed" : "");
    for (auto s : st) occluded_total += s == kOccluded;
    rows_total += h;
  }
  EXPECT_GT(occluded_total, rows_total);  // the rows do exercise the detector
}

TEST(OcclusionParams, ValidateAndParse) {
  EXPECT_NO_THROW(validate(paper(1.0f)));
  EXPECT_THROW(validate(paper(1.5f)), std::invalid_argument);
  EXPECT_THROW(validate(paper(-0.1f)), std::invalid_argument);
  EXPECT_NO_THROW(validate(improved(2.0f)));
  OcclusionParams p;
  p.dilation = -1;
  EXPECT_THROW(validate(p), std::invalid_argument);
  EXPECT_EQ(parseOcclusionMethod("paper"), OcclusionMethod::kPaper);
  EXPECT_EQ(parseOcclusionMethod("zbuffer"), OcclusionMethod::kZBuffer);
  EXPECT_STREQ(toString(OcclusionMethod::kImproved), "improved");
  EXPECT_THROW(parseOcclusionMethod("nope"), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------------------
// Z-buffer.

struct ZScene {
  // A far plane (depth 2) with one point at every pixel of a 20 × 10 image, and a near plane (depth `near`)
  // with points at u = 5..9, v = 3..6. Footprints 0.4 px: each point covers exactly its own pixel.
  int W = 20, H = 10;
  std::vector<float> u, v, d, fx, fy;
  std::vector<std::uint8_t> st;
  std::size_t far_count = 0;
  explicit ZScene(float near, float footprint = 0.4f) {
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) add(x, y, 2.0f, footprint);
    far_count = u.size();
    for (int y = 3; y <= 6; ++y)
      for (int x = 5; x <= 9; ++x) add(x, y, near, footprint);
  }
  void add(float x, float y, float depth, float fp) {
    u.push_back(x);
    v.push_back(y);
    d.push_back(depth);
    fx.push_back(fp);
    fy.push_back(fp);
    st.push_back(kVisible);
  }
  void run(const OcclusionParams& p) {
    std::vector<float> zbuf(W * H);
    detectOcclusionZBuffer(u.data(), v.data(), d.data(), fx.data(), fy.data(), st.data(), u.size(), W, H, p,
                           zbuf.data());
  }
  bool behindNear(std::size_t i) const { return u[i] >= 5 && u[i] <= 9 && v[i] >= 3 && v[i] <= 6; }
};

OcclusionParams zbuffer(float tol) {
  OcclusionParams p;
  p.method = OcclusionMethod::kZBuffer;
  p.zbuffer_tolerance = tol;
  return p;
}

TEST(ZBufferOcclusion, NearPlaneOccludesFarPointsBehindItOnly) {
  ZScene s(1.0f);
  s.run(zbuffer(0.01f));
  int occluded = 0;
  for (std::size_t i = 0; i < s.u.size(); ++i) {
    const bool expect = i < s.far_count && s.behindNear(i);
    EXPECT_EQ(s.st[i], expect ? kOccluded : kVisible) << "u " << s.u[i] << " v " << s.v[i] << " d " << s.d[i];
    occluded += s.st[i] == kOccluded;
  }
  EXPECT_EQ(occluded, 5 * 4);
}

TEST(ZBufferOcclusion, DepthToleranceRespected) {
  // Near plane at 1.98: 2 > 1.98 · 1.01 = 1.9998 → occluded; with tolerance 0.02: 2 < 2.0196 → visible.
  ZScene a(1.98f);
  a.run(zbuffer(0.01f));
  ZScene b(1.98f);
  b.run(zbuffer(0.02f));
  for (std::size_t i = 0; i < a.far_count; ++i) {
    EXPECT_EQ(a.st[i], a.behindNear(i) ? kOccluded : kVisible);
    EXPECT_EQ(b.st[i], kVisible);
  }
}

TEST(ZBufferOcclusion, FootprintWidensTheShadow) {
  // Footprint 1.4 px around the near points: lround(u ± 1.4) covers u−1..u+1, so the shadow grows by one
  // pixel on each side: u = 4..10, v = 2..7.
  ZScene s(1.0f, 1.4f);
  s.run(zbuffer(0.01f));
  for (std::size_t i = 0; i < s.far_count; ++i) {
    const bool expect = s.u[i] >= 4 && s.u[i] <= 10 && s.v[i] >= 2 && s.v[i] <= 7;
    EXPECT_EQ(s.st[i], expect ? kOccluded : kVisible) << s.u[i] << "," << s.v[i];
  }
}

TEST(ZBufferOcclusion, OnlyVisiblePointsChangeAndOutsidePointsStillOcclude) {
  ZScene s(1.0f);
  // A far point marked kNoDepth and one kOutside behind the near plane keep their state.
  s.st[4 * s.W + 6] = kNoDepth;
  s.st[4 * s.W + 7] = kOutside;
  // A point just left of the image (kOutside, in front) covers pixel 0 of row 0 with its footprint.
  s.add(-1.2f, 0.0f, 1.0f, 1.5f);
  s.st.back() = kOutside;
  s.run(zbuffer(0.01f));
  EXPECT_EQ(s.st[4 * s.W + 6], kNoDepth);
  EXPECT_EQ(s.st[4 * s.W + 7], kOutside);
  EXPECT_EQ(s.st[4 * s.W + 8], kOccluded);
  EXPECT_EQ(s.st[0], kOccluded);  // far point at (0, 0)
  EXPECT_EQ(s.st[1], kVisible);   // far point at (1, 0)
  EXPECT_EQ(s.st.back(), kOutside);
}

}  // namespace
