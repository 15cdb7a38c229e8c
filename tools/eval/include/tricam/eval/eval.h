// tricam — scoring occlusion detectors against ground truth: Middlebury and the virtual rig.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <tricam/core/occlusion.h>
#include <tricam/core/rig.h>

namespace tricam {

/// Binary detection counts and the scores derived from them.
struct Scores {
  std::size_t tp = 0, fp = 0, fn = 0, tn = 0;
  double precision() const { return tp + fp ? double(tp) / double(tp + fp) : 1.0; }
  double recall() const { return tp + fn ? double(tp) / double(tp + fn) : 1.0; }
  double f1() const {
    const double p = precision(), r = recall();
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
  void add(bool truth, bool predicted) {
    if (truth && predicted) ++tp;
    else if (!truth && predicted) ++fp;
    else if (truth && !predicted) ++fn;
    else ++tn;
  }
};

/** \brief A Middlebury scene as a two-camera rig: the left view plays the depth camera, the right view a
 * colour camera to its right (rectified: x_right = x_left − d). */
struct MiddleburyScene {
  std::string name;
  int width = 0, height = 0;
  std::vector<float> disparity;        ///< pixels; 0 = unknown
  std::vector<std::uint8_t> evaluated; ///< mask_all == 255
  std::vector<std::uint8_t> occluded;  ///< ground truth: evaluated && mask_nonocc == 0
  std::vector<std::uint8_t> off_image; ///< ground truth occluded because the match falls off the image (x − d < 0)
  /// The rig that reproduces x_right = x_left − d exactly: identical pinholes, baseline along +x.
  Rig rig;
  /// xyz of every pixel in the depth camera's frame (NaN where the disparity is unknown).
  std::vector<float> x, y, z;
};

/// Loads DIR/{disparity_left,mask_all,mask_nonocc}.png; errors name the file and what was expected.
MiddleburyScene loadMiddlebury(const std::string& dir, double scale);

/** \brief Occluder-edge pixels of a Middlebury scene: evaluated pixels, match on the image, whose neighbour on
 * the occluded side (column − 1: the colour camera is to the right) has a known disparity more than one pixel
 * smaller — the nearer surface's last pixel before a depth edge. Nothing nearer hides such a pixel, so a
 * geometric detector calls it visible. A "tie" is one whose match x − d falls exactly on the boundary between
 * two colour pixels (disparity fraction ½); the ground truth's quantized left/right check can send it either way.
 * The counts show how the ground truth treats ties and the other edge pixels (see README, Middlebury). */
struct EdgeTieStats {
  std::size_t ties = 0, ties_occluded = 0;    ///< tie edge pixels; of them, ground-truth occluded
  std::size_t others = 0, others_occluded = 0;  ///< the other edge pixels; of them, ground-truth occluded
};

/// Per pixel: 1 where the pixel is an occluder-edge tie (see EdgeTieStats); fills `stats` if given.
std::vector<std::uint8_t> occluderEdgeTies(const MiddleburyScene& scene, EdgeTieStats* stats = nullptr);

struct MiddleburyResult {
  Scores occlusion;    ///< occlusion only; pixels whose match falls off the image excluded
  Scores not_visible;  ///< occluded or outside the colour image
  Scores off_image;    ///< the "outside" flag against the off-image ground truth
  Scores occlusion_without_ties;  ///< as `occlusion`, occluder-edge ties (see EdgeTieStats) left out
};

/** \brief Turns a fraction of the valid pixels into isolated near outliers (depth divided by 2–4, as a ToF's
 * flying or low-amplitude pixels), deterministically from `seed`; returns how many. Their ground truth is kept,
 * so detectors are scored on how much the outliers disturb everything else. */
std::size_t injectNearOutliers(MiddleburyScene& scene, double fraction, unsigned seed);

MiddleburyResult evaluateMiddlebury(const MiddleburyScene& scene, const OcclusionParams& params);

/** \brief The comparison tricam-occlusion-eval --middlebury reports: the selected detector, the α sweeps
 * (0, 0.1, … 1) of paper and improved (improved with the selected parameters), the point z-buffer and no
 * detection, all on the same scene. */
struct MiddleburyComparison {
  MiddleburyResult selected, zbuffer, none;
  std::vector<double> alphas;
  std::vector<MiddleburyResult> sweep_paper, sweep_improved;
};
MiddleburyComparison compareOnMiddlebury(const MiddleburyScene& scene, const OcclusionParams& selected);

/** \brief Scores of a detector on frames of the virtual rig, after two-camera compensation.
 * Per camera c, over the ToF pixels with a valid measured point whose true point projects into camera c's
 * image (ground truth kVisible or kOccluded): truth = occluded, predicted = the detector's occluded flag.
 * Mixed (flying) pixels are excluded unless `include_mixed`, and then count as points like the others. After
 * compensation: `coloured` points with a
 * colour among `valid` points with depth; a coloured point is a ghost when the ray of its source camera
 * through the pixel its measured point projects to meets a different object than the pixel's own. */
struct SceneEvalResult {
  std::vector<std::string> camera_names;
  std::vector<Scores> occlusion;    ///< per camera
  std::vector<Scores> not_visible;  ///< per camera: occluded or outside vs the same ground truth
  std::size_t valid = 0, coloured = 0, ghosts = 0, mixed = 0;
  /// The mixed-pixel detector against the ground truth's mixed pixels, over all points with depth.
  Scores mixed_detection;
  double f1Min() const;
  double ghostFraction() const { return coloured ? double(ghosts) / double(coloured) : 0.0; }
  double coverageFraction() const { return valid ? double(coloured) / double(valid) : 0.0; }
};

}  // namespace tricam
