// tricam — scoring on the virtual rig (see scene_eval.h).
#include <tricam/eval/scene_eval.h>

#include <algorithm>
#include <cmath>

namespace tricam {

double SceneEvalResult::f1Min() const {
  double m = 1.0;
  for (const Scores& s : occlusion) m = std::min(m, s.f1());
  return m;
}

std::vector<RenderedFrame> renderFrames(sim::VirtualRig& rig, int n) {
  std::vector<RenderedFrame> out(static_cast<std::size_t>(n));
  for (int f = 0; f < n; ++f) rig.render(f, out[f].frame, &out[f].truth);
  return out;
}

SceneEvalResult evaluateScene(sim::VirtualRig& rig, const std::vector<RenderedFrame>& frames,
                              const FusionOptions& options, bool include_mixed) {
  const Rig& r = rig.rig();
  const int nc = static_cast<int>(r.cameras.size());
  SceneEvalResult res;
  for (const auto& c : r.cameras) res.camera_names.push_back(c.name);
  res.occlusion.resize(nc);
  res.not_visible.resize(nc);
  Fuser fuser(r, options);
  FusedFrame fused;
  fuser.allocate(fused);
  std::vector<Projector> proj;
  for (const auto& c : r.cameras) proj.emplace_back(c.model, c.pose);
  for (const RenderedFrame& rf : frames) {
    const XyzView xyz = rf.frame.xyz();
    const std::vector<ImageView> images = rf.frame.imageViews();
    fuser.checkInputs(xyz, images);
    TofCues cues;
    cues.amplitude = rf.frame.tof.amplitude.data();
    cues.confidence = rf.frame.tof.confidence.data();
    fuser.fuse(xyz, images, fused, cues);
    const sim::TofTruth& gt = rf.truth.tof;
    for (std::size_t i = 0; i < fuser.size(); ++i) {
      if (!std::isfinite(rf.frame.tof.z[i])) continue;  // no measured depth: nothing to judge
      const bool mixed = gt.mixed[i] != 0;
      if (mixed) ++res.mixed;
      res.mixed_detection.add(mixed, fused.mixed[i] != 0);
      if (mixed && !include_mixed) continue;
      for (int c = 0; c < nc; ++c) {
        const std::uint8_t t = rf.truth.status[c][i];
        const bool predicted_occluded = (fused.occluded[i] >> c) & 1;
        const bool predicted_visible = (fused.visible[i] >> c) & 1;
        if (t == kVisible || t == kOccluded) {
          // Scored only where the detector had the point in the image too (its measured point may fall
          // off the image edge by noise: that is the outside flag's business, not occlusion's).
          if (predicted_occluded || predicted_visible) res.occlusion[c].add(t == kOccluded, predicted_occluded);
        }
        if (t != kNoDepth) res.not_visible[c].add(t != kVisible, !predicted_visible);
      }
      ++res.valid;
      if (fused.source[i] == 0) continue;
      ++res.coloured;
      const int c = fused.source[i] - 1;
      float u, v, zc;
      proj[c].projectPoint(rf.frame.tof.x[i], rf.frame.tof.y[i], rf.frame.tof.z[i], u, v, zc);
      if (rig.objectSeenBy(c, rf.frame.index, u, v) != gt.object[i]) ++res.ghosts;
    }
  }
  return res;
}

SceneComparison compareOnScene(sim::VirtualRig& rig, const std::vector<RenderedFrame>& frames,
                               const FusionOptions& base, const OcclusionParams& selected, bool include_mixed) {
  auto score = [&](const OcclusionParams& p) {
    FusionOptions o = base;
    o.occlusion = p;
    return evaluateScene(rig, frames, o, include_mixed);
  };
  SceneComparison c;
  c.selected = score(selected);
  OcclusionParams paper;
  paper.method = OcclusionMethod::kPaper;
  paper.alpha = 0.5f;
  c.paper_alpha_0_5 = score(paper);
  OcclusionParams zbuf;
  zbuf.method = OcclusionMethod::kZBuffer;
  c.zbuffer = score(zbuf);
  OcclusionParams none;
  none.method = OcclusionMethod::kNone;
  c.none = score(none);
  OcclusionParams improved = selected;
  improved.method = OcclusionMethod::kImproved;
  for (int k = 0; k <= 10; ++k) {
    c.alphas.push_back(k / 10.0);
    paper.alpha = improved.alpha = static_cast<float>(k / 10.0);
    c.sweep_paper.push_back(score(paper));
    c.sweep_improved.push_back(score(improved));
  }
  return c;
}

}  // namespace tricam
