#include <tricam/core/mixed_pixels.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "isa/dispatch.h"
#include "mixed_candidates.h"

namespace tricam {

MixedPolicy parseMixedPolicy(const std::string& name) {
  if (name == "keep") return MixedPolicy::kKeep;
  if (name == "uncolour" || name == "uncolor") return MixedPolicy::kUncolour;
  if (name == "drop") return MixedPolicy::kDrop;
  throw std::invalid_argument("unknown mixed-pixel policy '" + name + "': expected one of keep, uncolour, drop");
}

const char* toString(MixedPolicy p) {
  switch (p) {
    case MixedPolicy::kKeep: return "keep";
    case MixedPolicy::kUncolour: return "uncolour";
    case MixedPolicy::kDrop: return "drop";
  }
  return "?";
}

void validate(const MixedPixelParams& p) {
  auto check = [](float v, const char* name) {
    if (!(v >= 0.0f) || !std::isfinite(v))
      throw std::invalid_argument(std::string("mixed-pixel parameter ") + name + " must be finite and >= 0");
  };
  check(p.depth_abs, "depth_abs");
  check(p.depth_rel, "depth_rel");
  check(p.noise_sigmas, "noise_sigmas");
  check(p.sigma_ref_m, "sigma_ref_m");
  check(p.background, "background");
  if (!(p.amplitude_ref > 0.0f) || !std::isfinite(p.amplitude_ref))
    throw std::invalid_argument("mixed-pixel parameter amplitude_ref must be finite and > 0");
}

namespace {

inline bool valid(float z) { return z > 0.0f && z < 1e30f; }  // false for NaN

/// One side of a scan line through point i (neighbours at i + s and, when `n2`, i + 2s). Returns 1 when i is
/// consistent with that side, 0 when it is not, −1 when the side has no valid point.
inline int side(const float* z, std::ptrdiff_t i, std::ptrdiff_t s, bool n2, float zi, float tol) {
  const float a1 = z[i + s];
  if (!valid(a1)) return -1;
  if (std::fabs(zi - a1) <= tol) return 1;
  if (n2) {
    const float a2 = z[i + 2 * s];
    if (valid(a2)) {
      const float w = 2.0f / a1 - 1.0f / a2;  // the plane through a2 and a1, in inverse depth
      if (w > 0.0f && std::fabs(zi - 1.0f / w) <= tol) return 1;
    }
  }
  return 0;
}

/// noise_sigmas · σ at decoded amplitude a (the shot-noise model); infinite where there is no signal.
inline float noiseTolerance(const MixedPixelParams& p, float a) {
  const float k = p.noise_sigmas * p.sigma_ref_m * p.amplitude_ref / std::sqrt(p.amplitude_ref + p.background);
  return a > 0.0f ? k * std::sqrt(a + p.background) / a : 1e30f;
}

/// The reference test of point i (valid depth zi, tolerance tol): between two surfaces along a row or column.
inline bool between(const float* z, int width, int height, int r, int c, std::ptrdiff_t i, float zi, float tol) {
  if (c > 0 && c + 1 < width && side(z, i, -1, c > 1, zi, tol) == 0 && side(z, i, 1, c + 2 < width, zi, tol) == 0)
    return true;
  return r > 0 && r + 1 < height && side(z, i, -width, r > 1, zi, tol) == 0 &&
         side(z, i, width, r + 2 < height, zi, tol) == 0;
}

TRICAM_MIXED_CANDIDATES(mixedCandidatesBase, )

}  // namespace

void detectMixedPixels(const float* z, const std::uint16_t* amplitude, int width, int height,
                       const MixedPixelParams& p, std::uint8_t* mixed) {
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  std::memset(mixed, 0, n);
  if (!p.enabled || width <= 0 || height <= 0) return;
  const bool noise = amplitude != nullptr && p.noise_sigmas > 0.0f;
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      const std::ptrdiff_t i = static_cast<std::ptrdiff_t>(r) * width + c;
      const float zi = z[i];
      if (!valid(zi)) continue;
      float tol = p.depth_abs + p.depth_rel * zi;
      if (noise) tol += noiseTolerance(p, static_cast<float>((amplitude[i] & 0x7FFF) >> 2));
      mixed[i] = between(z, width, height, r, c, i, zi, tol) ? 1 : 0;
    }
  }
}

MixedPixelDetector::MixedPixelDetector(int width, int height, const MixedPixelParams& p)
    : width_(width), height_(height) {
  candidate_.assign(static_cast<std::size_t>(std::max(width, 0)) * static_cast<std::size_t>(std::max(height, 0)), 0);
  setParams(p);
}

void MixedPixelDetector::setParams(const MixedPixelParams& p) {
  validate(p);
  p_ = p;
  sigma_.resize(8192);
  for (int a = 0; a < 8192; ++a) sigma_[a] = noiseTolerance(p, static_cast<float>(a));
}

void MixedPixelDetector::detect(const float* z, const std::uint16_t* amplitude, std::uint8_t* mixed) {
  const int w = width_, h = height_;
  const std::size_t n = candidate_.size();
  std::memset(mixed, 0, n);
  if (!p_.enabled || w <= 0 || h <= 0) return;
  const float abs_tol = p_.depth_abs, rel_tol = p_.depth_rel;
  std::uint8_t* const cand = candidate_.data();
  // Pass 1 (every mixed point is a candidate: the full tolerance is at least the noise-free one).
  if (const isa::MixedCandidatesFn copy = isa::kernels().mixed_candidates)
    copy(z, w, h, abs_tol, rel_tol, cand);
  else
    mixedCandidatesBase(z, w, h, abs_tol, rel_tol, cand);
  // Pass 2: the reference test on the candidates only.
  const bool noise = amplitude != nullptr && p_.noise_sigmas > 0.0f;
  for (std::size_t i0 = 0; i0 < n; i0 += 8) {
    std::uint64_t word = 0;
    const std::size_t m = std::min<std::size_t>(8, n - i0);
    std::memcpy(&word, cand + i0, m);
    while (word) {
      const int b = __builtin_ctzll(word) >> 3;
      word &= ~(0xffull << (8 * b));
      const std::ptrdiff_t i = static_cast<std::ptrdiff_t>(i0) + b;
      const float zi = z[i];
      if (!valid(zi)) continue;
      float tol = abs_tol + rel_tol * zi;
      if (noise) tol += sigma_[(amplitude[i] & 0x7FFF) >> 2];
      const int r = static_cast<int>(i / w), c = static_cast<int>(i % w);
      mixed[i] = between(z, w, h, r, c, i, zi, tol) ? 1 : 0;
    }
  }
}

}  // namespace tricam
