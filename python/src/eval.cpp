// tricam Python bindings — the occlusion scores of tricam-occlusion-eval (--middlebury and --scene) as dicts
// with the keys and numbers of its --json output.
#include <tricam/eval/eval.h>
#include <tricam/eval/scene_eval.h>

#include "bind.h"

namespace tricam::python {

namespace {

py::dict scoresDict(const Scores& s) {
  py::dict d;
  d["precision"] = s.precision();
  d["recall"] = s.recall();
  d["f1"] = s.f1();
  return d;
}

py::dict middleburyRow(const MiddleburyResult& r) {
  py::dict d = scoresDict(r.occlusion);
  d["f1_not_visible"] = r.not_visible.f1();
  d["f1_without_ties"] = r.occlusion_without_ties.f1();
  return d;
}

const char* kMiddleburyDoc = R"doc(eval_middlebury(dir, scale, method="visibility", alpha=0.0, outliers=None, seed=1, **params) -> dict

Scores an occlusion detector on a Middlebury scene (the left view as the depth camera, the right view as a
colour camera to its right), as `tricam-occlusion-eval --middlebury DIR --scale S --json`: the same keys and
numbers (scene, method, alpha, precision, recall, f1, f1_not_visible, precision_not_visible,
recall_not_visible, f1_without_ties, edge_ties, edge_ties_occluded, edge_others, edge_others_occluded, sweep
(paper and improved for alpha 0, 0.1, ..., 1) and zbuffer). params: any OcclusionParams field.
outliers: the fraction of pixels turned into isolated near outliers (with seed), as --outliers.)doc";

py::dict evalMiddlebury(const std::string& dir, double scale, const std::string& method, float alpha, py::object outliers,
                        unsigned seed, py::kwargs params) {
  requirePath(dir, "Middlebury scene directory");
  for (const char* f : {"disparity_left.png", "mask_all.png", "mask_nonocc.png"}) requirePath(dir + "/" + f, "Middlebury file");
  OcclusionParams chosen;
  chosen.method = parseOcclusionMethod(method);
  chosen.alpha = alpha;
  applyOcclusionOptions(chosen, params, "eval_middlebury");
  if (!(scale > 0)) throwValueError("eval_middlebury: scale must be positive (tsukuba 16, venus 8, teddy 4)");
  MiddleburyScene scene;
  MiddleburyComparison cmp;
  EdgeTieStats ties;
  {
    py::gil_scoped_release release;
    scene = loadMiddlebury(dir, scale);
    if (!outliers.is_none()) {
      py::gil_scoped_acquire acquire;
      const double f = outliers.cast<double>();
      py::gil_scoped_release again;
      injectNearOutliers(scene, f, seed);
    }
    // The tool's comparison rows: the alpha sweep of both scan detectors (the improved one with the chosen
    // parameters) and the z-buffer with its defaults.
    cmp = compareOnMiddlebury(scene, chosen);
    occluderEdgeTies(scene, &ties);
  }
  const MiddleburyResult& main_result = cmp.selected;
  const std::vector<double>& alphas = cmp.alphas;
  py::dict d;
  d["scene"] = scene.name;
  d["method"] = toString(chosen.method);
  d["alpha"] = static_cast<double>(chosen.alpha);
  d["precision"] = main_result.occlusion.precision();
  d["recall"] = main_result.occlusion.recall();
  d["f1"] = main_result.occlusion.f1();
  d["f1_not_visible"] = main_result.not_visible.f1();
  d["precision_not_visible"] = main_result.not_visible.precision();
  d["recall_not_visible"] = main_result.not_visible.recall();
  d["f1_without_ties"] = main_result.occlusion_without_ties.f1();
  d["edge_ties"] = static_cast<double>(ties.ties);
  d["edge_ties_occluded"] = static_cast<double>(ties.ties_occluded);
  d["edge_others"] = static_cast<double>(ties.others);
  d["edge_others_occluded"] = static_cast<double>(ties.others_occluded);
  py::list sweep;
  for (std::size_t k = 0; k < alphas.size(); ++k) {
    for (int m = 0; m < 2; ++m) {
      py::dict row = middleburyRow(m == 0 ? cmp.sweep_paper[k] : cmp.sweep_improved[k]);
      py::dict ordered;
      ordered["method"] = m == 0 ? "paper" : "improved";
      ordered["alpha"] = alphas[k];
      for (auto item : row) ordered[item.first] = item.second;
      sweep.append(ordered);
    }
  }
  d["sweep"] = sweep;
  d["zbuffer"] = middleburyRow(cmp.zbuffer);
  return d;
}

py::dict sceneDict(const SceneEvalResult& r) {
  py::dict d;
  py::list cams;
  for (std::size_t c = 0; c < r.occlusion.size(); ++c) {
    py::dict cam;
    cam["name"] = r.camera_names[c];
    cam["precision"] = r.occlusion[c].precision();
    cam["recall"] = r.occlusion[c].recall();
    cam["f1"] = r.occlusion[c].f1();
    cam["occluded_points"] = static_cast<double>(r.occlusion[c].tp + r.occlusion[c].fn);
    cam["f1_not_visible"] = r.not_visible[c].f1();
    cams.append(cam);
  }
  d["cameras"] = cams;
  d["f1_min"] = r.f1Min();
  d["ghost_fraction"] = r.ghostFraction();
  d["coverage_fraction"] = r.coverageFraction();
  py::dict md = scoresDict(r.mixed_detection);
  md["true_mixed"] = static_cast<double>(r.mixed_detection.tp + r.mixed_detection.fn);
  d["mixed_detection"] = md;
  return d;
}

const char* kSceneDoc = R"doc(eval_scene(path, frames=None, method="visibility", alpha=0.0, include_mixed=False, threads=2,
           mixed="uncolour", mixed_filter=True, **params) -> dict

Scores an occlusion detector per colour camera on a virtual-rig scene's exact ground truth, and the ghost
colours and coverage after compensation, as `tricam-occlusion-eval --scene FILE --json`: the same keys and
numbers (scene, frames, include_mixed, method, alpha, scored_points, mixed_points, cameras, f1_min,
ghost_fraction, coverage_fraction, mixed_detection, paper_alpha_0_5, zbuffer, none, sweep).
frames: frame sets to render (None = the scene's own count). params: any OcclusionParams field and
mixed_depth_abs, mixed_depth_rel, mixed_noise_sigmas.)doc";

py::dict evalScene(const std::string& path, py::object frames_arg, const std::string& method, float alpha,
                   bool include_mixed, int threads, const std::string& mixed, bool mixed_filter, py::kwargs params) {
  requirePath(path, "scene file");
  OcclusionParams chosen;
  chosen.method = parseOcclusionMethod(method);
  chosen.alpha = alpha;
  FusionOptions base;
  base.mixed_policy = parseMixedPolicy(mixed);
  base.mixed.enabled = mixed_filter;
  py::dict occl;
  for (auto item : params) {
    const std::string key = py::str(item.first);
    if (key == "mixed_depth_abs") base.mixed.depth_abs = item.second.cast<float>();
    else if (key == "mixed_depth_rel") base.mixed.depth_rel = item.second.cast<float>();
    else if (key == "mixed_noise_sigmas") base.mixed.noise_sigmas = item.second.cast<float>();
    else occl[item.first] = item.second;
  }
  applyOcclusionOptions(chosen, occl, "eval_scene");
  validate(base.mixed);
  if (threads < 1) throwValueError("eval_scene: threads must be at least 1");
  py::dict d;
  {
    py::gil_scoped_release release;
    const sim::Scene scene = sim::Scene::load(path);
    sim::VirtualRig rig(scene, threads);
    int frames = scene.frames;
    if (!frames_arg.is_none()) {
      py::gil_scoped_acquire acquire;
      frames = frames_arg.cast<int>();
    }
    if (frames < 1) throw std::invalid_argument("eval_scene: frames must be at least 1");
    const std::vector<RenderedFrame> data = renderFrames(rig, frames);
    // The tool's comparison rows: paper at alpha 0.5, the z-buffer, no detection, and the alpha sweeps.
    const SceneComparison cmp = compareOnScene(rig, data, base, chosen, include_mixed);
    const SceneEvalResult& main_result = cmp.selected;
    const SceneEvalResult& paper05 = cmp.paper_alpha_0_5;
    const SceneEvalResult& zres = cmp.zbuffer;
    const SceneEvalResult& nres = cmp.none;
    py::gil_scoped_acquire acquire;
    d["scene"] = scene.name;
    d["frames"] = frames;
    d["include_mixed"] = include_mixed;
    d["method"] = toString(chosen.method);
    d["alpha"] = static_cast<double>(chosen.alpha);
    d["scored_points"] = static_cast<double>(main_result.valid);
    d["mixed_points"] = static_cast<double>(main_result.mixed);
    for (auto item : sceneDict(main_result)) d[item.first] = item.second;
    d["paper_alpha_0_5"] = sceneDict(paper05);
    d["zbuffer"] = sceneDict(zres);
    d["none"] = sceneDict(nres);
    py::list sweep;
    for (int k = 0; k <= 10; ++k) {
      for (int m = 0; m < 2; ++m) {
        const SceneEvalResult& r = m == 0 ? cmp.sweep_paper[k] : cmp.sweep_improved[k];
        py::dict row;
        row["method"] = m == 0 ? "paper" : "improved";
        row["alpha"] = k / 10.0;
        row["f1_min"] = r.f1Min();
        py::list f1;
        for (const Scores& s : r.occlusion) f1.append(s.f1());
        row["f1"] = f1;
        sweep.append(row);
      }
    }
    d["sweep"] = sweep;
  }
  return d;
}

}  // namespace

void bindEval(py::module_& m) {
  m.def("eval_middlebury", &evalMiddlebury, py::arg("dir"), py::arg("scale"), py::kw_only(),
        py::arg("method") = "visibility", py::arg("alpha") = 0.0f, py::arg("outliers") = py::none(),
        py::arg("seed") = 1u, kMiddleburyDoc);
  m.def("eval_scene", &evalScene, py::arg("path"), py::kw_only(), py::arg("frames") = py::none(),
        py::arg("method") = "visibility", py::arg("alpha") = 0.0f, py::arg("include_mixed") = false,
        py::arg("threads") = 2, py::arg("mixed") = "uncolour", py::arg("mixed_filter") = true, kSceneDoc);
}

}  // namespace tricam::python
