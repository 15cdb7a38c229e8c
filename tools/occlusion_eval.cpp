// tricam-occlusion-eval: scores the occlusion detectors against ground truth.
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <tricam/cli/cli.h>
#include <tricam/eval/eval.h>
#include <tricam/eval/middlebury_set.h>
#include <tricam/eval/mixed_baselines.h>
#include <tricam/eval/scene_eval.h>

namespace {

const char* kUsage =
    "usage: tricam-occlusion-eval --middlebury DIR --scale S\n"
    "                             [--method visibility|paper|improved|zbuffer|mesh|none]\n"
    "                             [--alpha A] [--json] [--plot F.png]\n"
    "                             [--dilation N] [--margin M] [--min-parallax P] [--connect C] [--tolerance T]\n"
    "                             [--guard G] [--quantize] [--outliers FRACTION [--seed S]]\n"
    "                             [--zbuffer-tolerance-px P] [--zbuffer-tolerance REL] [--zbuffer-tolerance-abs M]\n"
    "                             [--footprint F] [--mesh-discontinuity P] [--visibility-tolerance P]\n"
    "                             [--visibility-discontinuity D] [--visibility-slope S] [--visibility-extent E]\n"
    "                             [--no-visibility-guard]\n"
    "       tricam-occlusion-eval --middlebury-set DIR [--middlebury-set DIR2 ...] [--repeats N] [--json]\n"
    "                             [detector options as above]\n"
    "       tricam-occlusion-eval --scene FILE [--frames N] [--method ...] [--alpha A] [--json] [--plot F.png]\n"
    "                             [--include-mixed] [--threads T] [detector options as above]\n"
    "                             [--mixed keep|uncolour|drop] [--no-mixed-filter] [--mixed-abs M]\n"
    "                             [--mixed-rel R] [--mixed-sigmas K] [--mixed-baselines]\n"
    "  Evaluates an occlusion detector on a Middlebury scene (left view = depth camera, right view = colour\n"
    "  camera to its right), or per colour camera on the virtual rig's exact ground truth, where it also\n"
    "  reports the ghost-colour and coverage fractions after two-camera compensation. Without --method it\n"
    "  runs the default detector (visibility). On Middlebury it also counts the occluder-edge pixels whose match\n"
    "  falls exactly on a colour-pixel boundary (ties the ground truth's quantized check decides by rounding)\n"
    "  and scores the detector with those left out.\n"
    "  --middlebury-set runs every scene folder under DIR (scale from its `scale` file, else tsukuba 16, venus 8,\n"
    "  teddy 4) with paper (alpha 0), improved, zbuffer, mesh and the selected detector, and prints P / R / F1\n"
    "  per scene, min and mean F1 and the detection time per frame of each.\n"
    "  --scene also scores the mixed-pixel (flying-pixel) detector against the ground truth and applies --mixed\n"
    "  to the points it marks (default uncolour); --include-mixed counts the ground truth's mixed pixels in every\n"
    "  score. JSON per detector: cameras[] {name, precision, recall, f1, occluded_points, f1_not_visible},\n"
    "  f1_min, ghost_fraction, coverage_fraction, mixed_detection {precision, recall, f1, true_mixed}.\n"
    "  With --include-mixed it also prints ghost colour and coverage over all points (mixed ones included) for the\n"
    "  selected detector with the mixed-pixel policy uncolour (\"with filter\") and keep (\"without filter\");\n"
    "  JSON mixed_policies {uncolour, keep} {ghost_fraction, coverage_fraction, points, coloured, ghosts}.\n"
    "  --mixed-baselines also runs PCL's answers to mixed pixels on the same organized ToF clouds and scores them\n"
    "  like the detector: pcl::ShadowPoints (normals from pcl::IntegralImageNormalEstimation, border mirrored;\n"
    "  removed points = mixed) and pcl::OrganizedEdgeBase (occluding | occluded, optionally NaN boundary;\n"
    "  labelled points = mixed), each over a grid of settings; it prints the best setting of each. JSON\n"
    "  mixed_baselines {shadowpoints, organized_edge} {precision, recall, f1, settings, sweep[]}: settings of the\n"
    "  best are {normal_method, smoothing, max_depth_change, threshold} for shadowpoints and {threshold,\n"
    "  neighbours, nan_boundary} for organized_edge; sweep[] holds every setting with its precision, recall, f1.\n";


std::string label(const tricam::OcclusionParams& p) {
  std::ostringstream s;
  s << tricam::toString(p.method);
  if (p.method == tricam::OcclusionMethod::kPaper || p.method == tricam::OcclusionMethod::kImproved)
    s << " a=" << std::setprecision(2) << p.alpha;
  return s.str();
}

/// --middlebury-set: every scene folder, every detector, one table.
int runSet(const tricam::cli::Args& args, const tricam::OcclusionParams& chosen) {
  using namespace tricam;
  std::vector<NamedDetector> dets;
  auto add = [&](const std::string& name, OcclusionMethod m) {
    OcclusionParams p = chosen;
    p.method = m;
    if (m == OcclusionMethod::kPaper) p.alpha = 0.0f;
    dets.push_back({name, p});
  };
  add("paper", OcclusionMethod::kPaper);
  add("improved", OcclusionMethod::kImproved);
  add("zbuffer", OcclusionMethod::kZBuffer);
  add("mesh", OcclusionMethod::kMesh);
  if (chosen.method != OcclusionMethod::kPaper && chosen.method != OcclusionMethod::kImproved &&
      chosen.method != OcclusionMethod::kZBuffer && chosen.method != OcclusionMethod::kMesh)
    add(toString(chosen.method), chosen.method);
  const int repeats = args.getInt("repeats", 5);
  if (repeats < 1) throw cli::UsageError("--repeats must be at least 1");
  MiddleburySetResult all;
  for (const std::string& dir : args.getAll("middlebury-set")) {
    MiddleburySetResult r = evaluateMiddleburySet(dir, dets, repeats);
    for (std::size_t k = 0; k < r.scenes.size(); ++k) {
      all.scenes.push_back(r.scenes[k]);
      all.scales.push_back(r.scales[k]);
      all.result.push_back(r.result[k]);
      all.detect_us.push_back(r.detect_us[k]);
    }
  }
  const std::size_t nd = dets.size(), ns = all.scenes.size();
  std::vector<double> fmin(nd, 1.0), fmean(nd, 0.0), us(nd, 0.0);
  for (std::size_t s = 0; s < ns; ++s)
    for (std::size_t d = 0; d < nd; ++d) {
      const double f = all.result[s][d].occlusion.f1();
      fmin[d] = std::min(fmin[d], f);
      fmean[d] += f / double(ns);
      us[d] += all.detect_us[s][d] / double(ns);
    }
  const bool json = args.has("json");
  std::ostream& out = json ? std::cerr : std::cout;
  char buf[128];
  out << "occlusion only (matches off the image excluded): precision / recall / F1\n";
  std::snprintf(buf, sizeof buf, "%-12s", "scene");
  out << buf;
  for (const auto& d : dets) {
    std::snprintf(buf, sizeof buf, " | %-20s", d.name.c_str());
    out << buf;
  }
  out << "\n";
  for (std::size_t s = 0; s < ns; ++s) {
    std::snprintf(buf, sizeof buf, "%-12s", all.scenes[s].c_str());
    out << buf;
    for (std::size_t d = 0; d < nd; ++d) {
      const Scores& o = all.result[s][d].occlusion;
      std::snprintf(buf, sizeof buf, " | %.3f %.3f %.4f", o.precision(), o.recall(), o.f1());
      out << buf;
    }
    out << "\n";
  }
  auto summary = [&](const char* name, const std::vector<double>& v, const char* fmt) {
    std::snprintf(buf, sizeof buf, "%-12s", name);
    out << buf;
    for (double x : v) {
      std::snprintf(buf, sizeof buf, fmt, x);
      out << buf;
    }
    out << "\n";
  };
  summary("min F1", fmin, " |               %.4f");
  summary("mean F1", fmean, " |               %.4f");
  summary("detect us", us, " |          %9.1f");
  out << "(detect us: detection time per frame, projection excluded, fastest of " << repeats
      << " runs, mean over the scenes)\n";
  if (json) {
    cli::Json j(std::cout);
    j.beginObject();
    j.beginArray("scenes");
    for (std::size_t s = 0; s < ns; ++s) {
      j.beginObject().value("name", all.scenes[s]).value("scale", all.scales[s]);
      j.beginObject("methods");
      for (std::size_t d = 0; d < nd; ++d) {
        const MiddleburyResult& m = all.result[s][d];
        j.beginObject(dets[d].name)
            .value("precision", m.occlusion.precision())
            .value("recall", m.occlusion.recall())
            .value("f1", m.occlusion.f1())
            .value("f1_not_visible", m.not_visible.f1())
            .value("f1_without_ties", m.occlusion_without_ties.f1())
            .value("detect_us", all.detect_us[s][d])
            .endObject();
      }
      j.endObject().endObject();
    }
    j.endArray();
    j.beginObject("summary");
    for (std::size_t d = 0; d < nd; ++d)
      j.beginObject(dets[d].name).value("f1_min", fmin[d]).value("f1_mean", fmean[d]).value("detect_us", us[d]).endObject();
    j.endObject();
    j.endObject();
    std::cout << "\n";
  }
  return 0;
}

void writeSceneResult(tricam::cli::Json& j, const tricam::SceneEvalResult& r) {
  j.beginArray("cameras");
  for (std::size_t c = 0; c < r.occlusion.size(); ++c) {
    j.beginObject()
        .value("name", r.camera_names[c])
        .value("precision", r.occlusion[c].precision())
        .value("recall", r.occlusion[c].recall())
        .value("f1", r.occlusion[c].f1())
        .value("occluded_points", static_cast<double>(r.occlusion[c].tp + r.occlusion[c].fn))
        .value("f1_not_visible", r.not_visible[c].f1())
        .endObject();
  }
  j.endArray();
  j.value("f1_min", r.f1Min()).value("ghost_fraction", r.ghostFraction()).value("coverage_fraction", r.coverageFraction());
  const tricam::Scores& md = r.mixed_detection;
  j.beginObject("mixed_detection")
      .value("precision", md.precision())
      .value("recall", md.recall())
      .value("f1", md.f1())
      .value("true_mixed", static_cast<double>(md.tp + md.fn))
      .endObject();
}

/// A float setting as written in the grid (0.1, not the float's 0.1000000015).
double gridValue(float v) { return std::round(static_cast<double>(v) * 1e6) / 1e6; }

void writeSettings(tricam::cli::Json& j, const tricam::ShadowPointsSetting& s) {
  j.value("normal_method", tricam::toString(s.method))
      .value("smoothing", gridValue(s.smoothing))
      .value("max_depth_change", gridValue(s.max_depth_change))
      .value("threshold", gridValue(s.threshold));
}

void writeSettings(tricam::cli::Json& j, const tricam::OrganizedEdgeSetting& s) {
  j.value("threshold", gridValue(s.threshold)).value("neighbours", s.neighbours).value("nan_boundary", s.nan_boundary);
}

/// A baseline's best setting (scores, then its settings) and every setting of its sweep.
template <class Setting>
void writeBaseline(tricam::cli::Json& j, const std::string& key, const std::vector<tricam::BaselineRow<Setting>>& rows) {
  const auto& best = rows[tricam::bestRow(rows)];
  j.beginObject(key)
      .value("precision", best.scores.precision())
      .value("recall", best.scores.recall())
      .value("f1", best.scores.f1());
  j.beginObject("settings");
  writeSettings(j, best.setting);
  j.endObject();
  j.beginArray("sweep");
  for (const auto& r : rows) {
    j.beginObject();
    writeSettings(j, r.setting);
    j.value("precision", r.scores.precision()).value("recall", r.scores.recall()).value("f1", r.scores.f1());
    j.endObject();
  }
  j.endArray();
  j.endObject();
}

void writeGhostCoverage(tricam::cli::Json& j, const std::string& key, const tricam::SceneEvalResult& r) {
  j.beginObject(key)
      .value("ghost_fraction", r.ghostFraction())
      .value("coverage_fraction", r.coverageFraction())
      .value("points", r.valid)
      .value("coloured", r.coloured)
      .value("ghosts", r.ghosts)
      .endObject();
}

std::string sceneLine(const std::string& name, const tricam::SceneEvalResult& r) {
  std::ostringstream s;
  char buf[160];
  std::snprintf(buf, sizeof buf, "  %-16s", name.c_str());
  s << buf;
  for (std::size_t c = 0; c < r.occlusion.size(); ++c) {
    std::snprintf(buf, sizeof buf, " | %-5s P %.4f R %.4f F1 %.4f", r.camera_names[c].c_str(), r.occlusion[c].precision(),
                  r.occlusion[c].recall(), r.occlusion[c].f1());
    s << buf;
  }
  std::snprintf(buf, sizeof buf, " | ghost %.4f%% coverage %.4f\n", 100 * r.ghostFraction(), r.coverageFraction());
  s << buf;
  return s.str();
}

/// --scene: every detector on the same rendered frames of the virtual rig.
int runScene(const tricam::cli::Args& args, const tricam::OcclusionParams& chosen) {
  using namespace tricam;
  // Every option is checked before the scene is loaded and rendered.
  FusionOptions base;
  base.mixed_policy = cli::parseOption("mixed", args.get("mixed", "uncolour"), parseMixedPolicy);
  base.mixed.enabled = !args.has("no-mixed-filter");
  base.mixed.depth_rel = static_cast<float>(args.getDouble("mixed-rel", base.mixed.depth_rel));
  base.mixed.depth_abs = static_cast<float>(args.getDouble("mixed-abs", base.mixed.depth_abs));
  base.mixed.noise_sigmas = static_cast<float>(args.getDouble("mixed-sigmas", base.mixed.noise_sigmas));
  cli::validateOptions([&] { validate(base.mixed); });
  if (args.getInt("frames", 1) < 1) throw cli::UsageError("--frames must be at least 1");
  const int threads = args.getInt("threads", 2);
  if (threads < 1) throw cli::UsageError("--threads must be at least 1");
  const sim::Scene scene = sim::Scene::load(args.get("scene"));
  sim::VirtualRig rig(scene, threads);
  const int frames = args.getInt("frames", scene.frames);
  const bool mixed = args.has("include-mixed");
  std::cerr << "rendering " << frames << " frame sets of " << scene.name << " ...\n";
  const std::vector<RenderedFrame> data = renderFrames(rig, frames);
  const SceneComparison cmp = compareOnScene(rig, data, base, chosen, mixed);
  const SceneEvalResult& main_result = cmp.selected;
  const SceneEvalResult& paper05 = cmp.paper_alpha_0_5;
  const SceneEvalResult& zres = cmp.zbuffer;
  const SceneEvalResult& nres = cmp.none;
  const std::vector<double>& alphas = cmp.alphas;
  const std::vector<SceneEvalResult>& sweep_paper = cmp.sweep_paper;
  const std::vector<SceneEvalResult>& sweep_improved = cmp.sweep_improved;
  // Over all points (mixed ones included): the selected detector with the mixed-pixel filter's colour withheld
  // (uncolour) and without it (keep), whatever --mixed says.
  SceneEvalResult with_filter, without_filter;
  if (mixed) {
    FusionOptions o = base;
    o.occlusion = chosen;
    o.mixed_policy = MixedPolicy::kUncolour;
    with_filter = evaluateScene(rig, data, o, true);
    o.mixed_policy = MixedPolicy::kKeep;
    without_filter = evaluateScene(rig, data, o, true);
  }
  const bool baselines = args.has("mixed-baselines");
  MixedBaselinesResult mb;
  if (baselines) mb = evaluateMixedBaselines(data, shadowPointsGrid(), organizedEdgeGrid());

  const bool json = args.has("json");
  std::ostream& out = json ? std::cerr : std::cout;
  out << "scene " << scene.name << ": " << frames << " frames, " << main_result.valid << " scored points"
      << (mixed ? " (mixed pixels included: " : " (mixed pixels excluded: ") << main_result.mixed << ")\n";
  {
    const Scores& md = main_result.mixed_detection;
    char buf[256];
    std::snprintf(buf, sizeof buf, "mixed-pixel detector: P %.4f R %.4f F1 %.4f (%zu true, %zu flagged); policy %s\n",
                  md.precision(), md.recall(), md.f1(), static_cast<std::size_t>(md.tp + md.fn),
                  static_cast<std::size_t>(md.tp + md.fp), toString(base.mixed_policy));
    out << buf;
    if (baselines) {
      const auto& sp = mb.shadowpoints[bestRow(mb.shadowpoints)];
      std::snprintf(buf, sizeof buf,
                    "  shadowpoints (%s, smoothing %g, depth change %g, threshold %g): P %.4f R %.4f F1 %.4f\n",
                    toString(sp.setting.method), sp.setting.smoothing, sp.setting.max_depth_change, sp.setting.threshold,
                    sp.scores.precision(), sp.scores.recall(), sp.scores.f1());
      out << buf;
      const auto& oe = mb.organized_edge[bestRow(mb.organized_edge)];
      std::snprintf(buf, sizeof buf, "  organized-edge (threshold %g, neighbours %d%s): P %.4f R %.4f F1 %.4f\n",
                    oe.setting.threshold, oe.setting.neighbours, oe.setting.nan_boundary ? ", NaN boundary" : "",
                    oe.scores.precision(), oe.scores.recall(), oe.scores.f1());
      out << buf;
      out << "  (best of " << mb.shadowpoints.size() << " and " << mb.organized_edge.size()
          << " settings on these frames; --json lists every setting)\n";
    }
  }
  if (mixed) {
    out << "over all points, mixed included (selected detector):\n"
        << sceneLine("with filter (uncolour)", with_filter) << sceneLine("without filter (keep)", without_filter);
  }
  out << sceneLine("selected " + label(chosen), main_result) << sceneLine("paper a=0.5", paper05)
      << sceneLine("zbuffer", zres) << sceneLine("none", nres);
  out << "alpha sweep (occlusion F1, lowest camera):\n  alpha | paper  | improved\n";
  for (std::size_t k = 0; k < alphas.size(); ++k) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "  %.1f   | %.4f | %.4f\n", alphas[k], sweep_paper[k].f1Min(), sweep_improved[k].f1Min());
    out << buf;
  }
  if (args.has("plot")) {
    std::vector<cli::Series> series;
    const unsigned colours[2][2] = {{0xd62728, 0xff9896}, {0x1f77b4, 0xaec7e8}};
    for (int m = 0; m < 2; ++m) {
      const auto& sw = m == 0 ? sweep_paper : sweep_improved;
      for (std::size_t c = 0; c < main_result.camera_names.size() && c < 2; ++c) {
        cli::Series s{std::string(m == 0 ? "paper " : "improved ") + main_result.camera_names[c], alphas, {}, colours[m][c]};
        for (const auto& r : sw) s.y.push_back(r.occlusion[c].f1());
        series.push_back(s);
      }
    }
    cli::Series z{"zbuffer (min)", alphas, std::vector<double>(alphas.size(), zres.f1Min()), 0x7f7f7f};
    series.push_back(z);
    cli::writeLinePlot(args.get("plot"), "Occlusion F1 vs alpha - virtual rig " + scene.name, "alpha", "F1", series);
    out << "plot written to " << args.get("plot") << "\n";
  }
  if (json) {
    cli::Json j(std::cout);
    j.beginObject();
    j.value("scene", scene.name).value("frames", frames).value("include_mixed", mixed);
    j.value("method", toString(chosen.method)).value("alpha", chosen.alpha);
    j.value("scored_points", static_cast<double>(main_result.valid)).value("mixed_points", static_cast<double>(main_result.mixed));
    writeSceneResult(j, main_result);
    if (mixed) {
      j.beginObject("mixed_policies");
      writeGhostCoverage(j, "uncolour", with_filter);
      writeGhostCoverage(j, "keep", without_filter);
      j.endObject();
    }
    if (baselines) {
      j.beginObject("mixed_baselines");
      writeBaseline(j, "shadowpoints", mb.shadowpoints);
      writeBaseline(j, "organized_edge", mb.organized_edge);
      j.endObject();
    }
    j.beginObject("paper_alpha_0_5");
    writeSceneResult(j, paper05);
    j.endObject();
    j.beginObject("zbuffer");
    writeSceneResult(j, zres);
    j.endObject();
    j.beginObject("none");
    writeSceneResult(j, nres);
    j.endObject();
    j.beginArray("sweep");
    for (std::size_t k = 0; k < alphas.size(); ++k) {
      for (int m = 0; m < 2; ++m) {
        const SceneEvalResult& r = m == 0 ? sweep_paper[k] : sweep_improved[k];
        j.beginObject().value("method", m == 0 ? "paper" : "improved").value("alpha", alphas[k]).value("f1_min", r.f1Min());
        j.beginArray("f1");
        for (const Scores& s : r.occlusion) j.value("", s.f1());
        j.endArray();
        j.endObject();
      }
    }
    j.endArray();
    j.endObject();
    std::cout << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tricam;
  return cli::run("tricam-occlusion-eval", kUsage, [&]() -> int {
    cli::Args args(argc, argv, {"json", "help", "quantize", "no-quantize", "include-mixed", "no-visibility-guard", "no-mixed-filter", "mixed-baselines"}, {"middlebury", "scale", "method", "alpha", "plot", "dilation", "margin", "guard", "tolerance", "min-parallax", "connect", "outliers", "seed", "scene", "frames", "threads", "middlebury-set", "repeats", "zbuffer-tolerance-px", "zbuffer-tolerance", "zbuffer-tolerance-abs", "footprint", "mesh-discontinuity", "visibility-tolerance", "visibility-discontinuity", "visibility-slope", "visibility-extent", "mixed", "mixed-rel", "mixed-abs", "mixed-sigmas"});
    if (args.has("help")) {
      std::cout << kUsage;
      return 0;
    }
    if (int(args.has("scene")) + int(args.has("middlebury")) + int(args.has("middlebury-set")) > 1)
      throw cli::UsageError("give one of --scene, --middlebury, --middlebury-set");
    if (!args.has("scene") && !args.has("middlebury") && !args.has("middlebury-set"))
      throw cli::UsageError("--middlebury DIR, --middlebury-set DIR or --scene FILE is required");
    cli::noPositional(args);
    OcclusionParams chosen;  // the default detector
    if (args.has("method")) chosen.method = cli::parseOption("method", args.get("method"), parseOcclusionMethod);
    chosen.alpha = static_cast<float>(args.getDouble("alpha", chosen.alpha));
    chosen.dilation = args.getInt("dilation", chosen.dilation);
    chosen.margin = static_cast<float>(args.getDouble("margin", chosen.margin));
    chosen.outlier_guard = static_cast<float>(args.getDouble("guard", chosen.outlier_guard));
    chosen.tolerance = static_cast<float>(args.getDouble("tolerance", chosen.tolerance));
    chosen.min_parallax = static_cast<float>(args.getDouble("min-parallax", chosen.min_parallax));
    chosen.connect = static_cast<float>(args.getDouble("connect", chosen.connect));
    if (args.has("quantize")) chosen.quantize = true;
    if (args.has("no-quantize")) chosen.quantize = false;
    auto getf = [&](const char* name, float& v) { v = static_cast<float>(args.getDouble(name, v)); };
    getf("zbuffer-tolerance-px", chosen.zbuffer_tolerance_px);
    getf("zbuffer-tolerance", chosen.zbuffer_tolerance);
    getf("zbuffer-tolerance-abs", chosen.zbuffer_tolerance_abs);
    getf("footprint", chosen.zbuffer_footprint);
    getf("mesh-discontinuity", chosen.mesh_discontinuity_px);
    getf("visibility-tolerance", chosen.visibility_tolerance_px);
    getf("visibility-discontinuity", chosen.visibility_discontinuity);
    getf("visibility-slope", chosen.visibility_slope);
    getf("visibility-extent", chosen.visibility_extent);
    if (args.has("no-visibility-guard")) chosen.visibility_guard = false;
    cli::validateOptions([&] { validate(chosen); });
    if (args.has("scene")) return runScene(args, chosen);
    if (args.has("middlebury-set")) return runSet(args, chosen);
    if (!args.has("scale")) throw cli::UsageError("--scale S is required (tsukuba 16, venus 8, teddy 4)");
    const double scale = args.getDouble("scale", 0);
    if (!(scale > 0)) throw cli::UsageError("--scale: expected a positive disparity scale (tsukuba 16, venus 8, teddy 4)");
    const double outliers = args.getDouble("outliers", 0);
    if (!(outliers >= 0 && outliers <= 0.5)) throw cli::UsageError("--outliers: expected a fraction in [0, 0.5]");
    MiddleburyScene scene;
    {
      cli::QuietStderr quiet;  // libpng's own messages; loadMiddlebury's exception names the file
      scene = loadMiddlebury(args.get("middlebury"), scale);
    }
    if (args.has("outliers")) {
      const std::size_t k = injectNearOutliers(scene, args.getDouble("outliers", 0), args.getInt("seed", 1));
      std::cerr << "injected " << k << " isolated near outliers\n";
    }

    const MiddleburyComparison cmp = compareOnMiddlebury(scene, chosen);
    const MiddleburyResult& main_result = cmp.selected;
    const std::vector<double>& alphas = cmp.alphas;

    EdgeTieStats ties;
    occluderEdgeTies(scene, &ties);
    const bool json = args.has("json");
    std::ostream& out = json ? std::cerr : std::cout;
    {  // the human-readable report: stdout, or stderr when stdout carries the JSON
      out << "scene " << scene.name << " (" << scene.width << "x" << scene.height << "): "
          << main_result.occlusion.tp + main_result.occlusion.fn << " occluded pixels (match on the image), "
          << main_result.off_image.tp + main_result.off_image.fn << " whose match falls off the image\n";
      std::fflush(stdout);
      char buf[256];
      std::snprintf(buf, sizeof buf, "selected: %s  precision %.4f  recall %.4f  F1 %.4f  F1(not visible) %.4f\n",
                    label(chosen).c_str(), main_result.occlusion.precision(), main_result.occlusion.recall(),
                    main_result.occlusion.f1(), main_result.not_visible.f1());
      out << buf;
      auto pct = [](std::size_t k, std::size_t n) { return n ? 100.0 * double(k) / double(n) : 0.0; };
      std::snprintf(buf, sizeof buf,
                    "occluder-edge pixels: %zu match exactly on a colour-pixel boundary (ties), %.1f %% of them "
                    "ground-truth occluded; other edge pixels %zu, %.1f %% occluded\n"
                    "selected, ties left out: precision %.4f  recall %.4f  F1 %.4f\n",
                    ties.ties, pct(ties.ties_occluded, ties.ties), ties.others, pct(ties.others_occluded, ties.others),
                    main_result.occlusion_without_ties.precision(), main_result.occlusion_without_ties.recall(),
                    main_result.occlusion_without_ties.f1());
      out << buf;
      out << "alpha sweep (occlusion only; F1 not visible in the last column):\n"
          << "  alpha | paper P   R      F1     | improved P  R      F1     | F1nv paper improved\n";
      for (std::size_t k = 0; k < alphas.size(); ++k) {
        const auto& p = cmp.sweep_paper[k];
        const auto& m = cmp.sweep_improved[k];
        std::snprintf(buf, sizeof buf, "  %.1f   | %.4f %.4f %.4f | %.4f %.4f %.4f | %.4f %.4f\n", alphas[k],
                      p.occlusion.precision(), p.occlusion.recall(), p.occlusion.f1(), m.occlusion.precision(),
                      m.occlusion.recall(), m.occlusion.f1(), p.not_visible.f1(), m.not_visible.f1());
        out << buf;
      }
      std::snprintf(buf, sizeof buf, "  zbuffer: P %.4f R %.4f F1 %.4f | F1nv %.4f;  none: F1nv %.4f\n",
                    cmp.zbuffer.occlusion.precision(), cmp.zbuffer.occlusion.recall(), cmp.zbuffer.occlusion.f1(),
                    cmp.zbuffer.not_visible.f1(), cmp.none.not_visible.f1());
      out << buf;
    }
    if (args.has("plot")) {
      std::vector<cli::Series> series(3);
      series[0] = {"paper", alphas, {}, 0xd62728};
      series[1] = {"improved", alphas, {}, 0x1f77b4};
      series[2] = {"zbuffer", alphas, {}, 0x7f7f7f};
      for (std::size_t k = 0; k < alphas.size(); ++k) {
        series[0].y.push_back(cmp.sweep_paper[k].occlusion.f1());
        series[1].y.push_back(cmp.sweep_improved[k].occlusion.f1());
        series[2].y.push_back(cmp.zbuffer.occlusion.f1());
      }
      cli::writeLinePlot(args.get("plot"), "Occlusion F1 vs alpha - Middlebury " + scene.name, "alpha", "F1", series);
      out << "plot written to " << args.get("plot") << "\n";
    }
    if (json) {
      cli::Json j(std::cout);
      j.beginObject();
      j.value("scene", scene.name).value("method", toString(chosen.method)).value("alpha", chosen.alpha);
      j.value("precision", main_result.occlusion.precision())
          .value("recall", main_result.occlusion.recall())
          .value("f1", main_result.occlusion.f1())
          .value("f1_not_visible", main_result.not_visible.f1())
          .value("precision_not_visible", main_result.not_visible.precision())
          .value("recall_not_visible", main_result.not_visible.recall())
          .value("f1_without_ties", main_result.occlusion_without_ties.f1());
      j.value("edge_ties", static_cast<double>(ties.ties))
          .value("edge_ties_occluded", static_cast<double>(ties.ties_occluded))
          .value("edge_others", static_cast<double>(ties.others))
          .value("edge_others_occluded", static_cast<double>(ties.others_occluded));
      j.beginArray("sweep");
      for (std::size_t k = 0; k < alphas.size(); ++k) {
        for (int m = 0; m < 2; ++m) {
          const MiddleburyResult& r = m == 0 ? cmp.sweep_paper[k] : cmp.sweep_improved[k];
          j.beginObject()
              .value("method", m == 0 ? "paper" : "improved")
              .value("alpha", alphas[k])
              .value("precision", r.occlusion.precision())
              .value("recall", r.occlusion.recall())
              .value("f1", r.occlusion.f1())
              .value("f1_not_visible", r.not_visible.f1())
              .value("f1_without_ties", r.occlusion_without_ties.f1())
              .endObject();
        }
      }
      j.endArray();
      j.beginObject("zbuffer")
          .value("precision", cmp.zbuffer.occlusion.precision())
          .value("recall", cmp.zbuffer.occlusion.recall())
          .value("f1", cmp.zbuffer.occlusion.f1())
          .value("f1_not_visible", cmp.zbuffer.not_visible.f1())
          .value("f1_without_ties", cmp.zbuffer.occlusion_without_ties.f1())
          .endObject();
      j.endObject();
      std::cout << "\n";
    }
    return 0;
  });
}
