// tricam — scoring the detectors and the compensation on the virtual rig's exact ground truth.
#pragma once
#include <vector>

#include <tricam/eval/eval.h>
#include <tricam/core/fusion.h>
#include <tricam/sim/virtual_rig.h>

namespace tricam {

/// A rendered frame set and its ground truth.
struct RenderedFrame {
  sim::FrameSet frame;
  sim::GroundTruth truth;
};

/// Renders frames 0 … n−1 of the rig's scene (once; every detector is then scored on the same frames).
std::vector<RenderedFrame> renderFrames(sim::VirtualRig& rig, int n);

/// Fuses every frame with `options` and scores it (see SceneEvalResult).
SceneEvalResult evaluateScene(sim::VirtualRig& rig, const std::vector<RenderedFrame>& frames,
                              const FusionOptions& options, bool include_mixed = false);

/** \brief The comparison tricam-occlusion-eval --scene reports: the selected detector, paper at α = 0.5, the
 * point z-buffer and no detection, and the α sweeps (0, 0.1, … 1) of paper and improved, all with `base`'s
 * fusion options on the same frames. */
struct SceneComparison {
  SceneEvalResult selected, paper_alpha_0_5, zbuffer, none;
  std::vector<double> alphas;
  std::vector<SceneEvalResult> sweep_paper, sweep_improved;
};
SceneComparison compareOnScene(sim::VirtualRig& rig, const std::vector<RenderedFrame>& frames,
                               const FusionOptions& base, const OcclusionParams& selected, bool include_mixed);

}  // namespace tricam
