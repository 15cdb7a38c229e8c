// tricam — mixed ("flying") pixels of an organized ToF frame: at a depth edge a pixel sums the returns of a near
// and a far surface, and its depth lands in between, on neither. A kernel on plain buffers, run once per frame.
#pragma once

#include <cstdint>
#include <string>

#include <tricam/core/aligned.h>

namespace tricam {

/// What becomes of a point the detector calls mixed.
enum class MixedPolicy {
  kKeep,      ///< keep it and colour it like any other point (the detector only marks it)
  kUncolour,  ///< keep its xyz, give it no colour (source 0, alpha 0)
  kDrop,      ///< no colour and NaN xyz in the cloud, which stays organized
};
/// "keep", "uncolour", "drop". Throws std::invalid_argument naming the accepted values.
MixedPolicy parseMixedPolicy(const std::string& name);
const char* toString(MixedPolicy p);

struct MixedPixelParams {
  bool enabled = true;
  /** A point is consistent with one side of a scan line (its left and right neighbours, then those above and
   * below) when its depth is within the tolerance of that side's nearest neighbour, or of the plane through
   * that side's two nearest neighbours (extrapolated in inverse depth, which is linear in the image for a
   * plane). A point consistent with neither side of a row or a column lies between two surfaces: mixed.
   * The tolerance is depth_abs + depth_rel · depth + noise_sigmas · σ(amplitude). */
  float depth_abs = 0.005f;
  float depth_rel = 0.01f;
  /// The amplitude cue: the SR4000's distance noise σ = k √(A + B) / A (shot noise), with k set so that σ is
  /// `sigma_ref_m` at amplitude `amplitude_ref`; B = `background`. Dark pixels get wider tolerances. Used only
  /// when the amplitude image is given.
  float noise_sigmas = 4.0f;
  float sigma_ref_m = 0.004f;
  float amplitude_ref = 3975.0f;
  float background = 500.0f;
};

/// Throws std::invalid_argument if a parameter is out of range.
void validate(const MixedPixelParams& p);

/** \brief The mixed-pixel detector for one ToF resolution and parameter set: the per-amplitude noise tolerances
 * are tabulated once (setParams), the workspace is sized once, and detect() allocates nothing. A branch-free
 * pass over the frame finds the candidates — points further than the noise-free tolerance from both neighbours
 * of a row or a column — and only those take the full test. Gives exactly detectMixedPixels' result. */
class MixedPixelDetector {
 public:
  MixedPixelDetector() = default;
  MixedPixelDetector(int width, int height, const MixedPixelParams& p = {});
  void setParams(const MixedPixelParams& p);
  const MixedPixelParams& params() const { return p_; }
  void detect(const float* z, const std::uint16_t* amplitude, std::uint8_t* mixed);

 private:
  int width_ = 0, height_ = 0;
  MixedPixelParams p_;
  AlignedVector<float> sigma_;             ///< noise_sigmas · σ per decoded amplitude value (0 … 8191)
  AlignedVector<std::uint8_t> candidate_;  ///< per point, this frame
};

/** \brief Marks the mixed points of a width × height organized frame: mixed[i] = 1, else 0. The plain reference,
 * point by point; MixedPixelDetector computes the same faster. `z` is the depth
 * along the optical axis (NaN or ≤ 0 where invalid), `amplitude` the SR4000 amplitude image in its raw encoding
 * (value << 2, bit 15 = saturated; may be null). Reads only its inputs, allocates nothing. */
void detectMixedPixels(const float* z, const std::uint16_t* amplitude, int width, int height,
                       const MixedPixelParams& p, std::uint8_t* mixed);

}  // namespace tricam
