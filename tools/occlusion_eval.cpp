// tricam-occlusion-eval: scores the occlusion detectors against ground truth.
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <tricam/cli.h>
#include <tricam/eval.h>

namespace {

const char* kUsage =
    "usage: tricam-occlusion-eval --middlebury DIR --scale S [--method paper|improved|zbuffer|none]\n"
    "                             [--alpha A] [--json] [--plot F.png]\n"
    "                             [--dilation N] [--margin M] [--min-parallax P] [--connect C] [--tolerance T]\n"
    "                             [--guard G] [--quantize] [--outliers FRACTION [--seed S]]\n"
    "  Evaluates an occlusion detector on a Middlebury scene (left view = depth camera, right view = colour\n"
    "  camera to its right). Without --method it runs the default detector (improved).\n";

struct Row {
  std::string label;
  tricam::OcclusionParams params;
  tricam::MiddleburyResult result;
};

std::string label(const tricam::OcclusionParams& p) {
  std::ostringstream s;
  s << tricam::toString(p.method);
  if (p.method == tricam::OcclusionMethod::kPaper || p.method == tricam::OcclusionMethod::kImproved)
    s << " a=" << std::setprecision(2) << p.alpha;
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tricam;
  try {
    cli::Args args(argc, argv, {"json", "help", "quantize", "no-quantize"}, {"middlebury", "scale", "method", "alpha", "plot", "dilation", "margin", "guard", "tolerance", "min-parallax", "connect", "outliers", "seed"});
    if (args.has("help")) {
      std::cout << kUsage;
      return 0;
    }
    if (!args.has("middlebury")) throw cli::UsageError("--middlebury DIR is required");
    if (!args.has("scale")) throw cli::UsageError("--scale S is required (tsukuba 16, venus 8, teddy 4)");
    OcclusionParams chosen;  // the default detector
    if (args.has("method")) chosen.method = parseOcclusionMethod(args.get("method"));
    chosen.alpha = static_cast<float>(args.getDouble("alpha", chosen.alpha));
    chosen.dilation = args.getInt("dilation", chosen.dilation);
    chosen.margin = static_cast<float>(args.getDouble("margin", chosen.margin));
    chosen.outlier_guard = static_cast<float>(args.getDouble("guard", chosen.outlier_guard));
    chosen.tolerance = static_cast<float>(args.getDouble("tolerance", chosen.tolerance));
    chosen.min_parallax = static_cast<float>(args.getDouble("min-parallax", chosen.min_parallax));
    chosen.connect = static_cast<float>(args.getDouble("connect", chosen.connect));
    if (args.has("quantize")) chosen.quantize = true;
    if (args.has("no-quantize")) chosen.quantize = false;
    validate(chosen);
    MiddleburyScene scene = loadMiddlebury(args.get("middlebury"), args.getDouble("scale", 0));
    if (args.has("outliers")) {
      const std::size_t k = injectNearOutliers(scene, args.getDouble("outliers", 0), args.getInt("seed", 1));
      std::cerr << "injected " << k << " isolated near outliers\n";
    }

    const MiddleburyResult main_result = evaluateMiddlebury(scene, chosen);

    // Comparison rows and the alpha sweep for both scan detectors.
    std::vector<Row> rows;
    auto run = [&](OcclusionParams p) {
      rows.push_back({label(p), p, evaluateMiddlebury(scene, p)});
      return rows.back();
    };
    OcclusionParams paper;
    paper.method = OcclusionMethod::kPaper;
    OcclusionParams improved = chosen;
    improved.method = OcclusionMethod::kImproved;
    OcclusionParams zbuf;
    zbuf.method = OcclusionMethod::kZBuffer;
    std::vector<double> alphas;
    for (int k = 0; k <= 10; ++k) alphas.push_back(k / 10.0);
    std::vector<Row> sweep_paper, sweep_improved;
    for (double a : alphas) {
      paper.alpha = improved.alpha = static_cast<float>(a);
      sweep_paper.push_back(run(paper));
      sweep_improved.push_back(run(improved));
    }
    const Row zrow = run(zbuf);
    OcclusionParams none;
    none.method = OcclusionMethod::kNone;
    const Row nrow = run(none);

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
      out << "alpha sweep (occlusion only; F1 not visible in the last column):\n"
          << "  alpha | paper P   R      F1     | improved P  R      F1     | F1nv paper improved\n";
      for (std::size_t k = 0; k < alphas.size(); ++k) {
        const auto& p = sweep_paper[k].result;
        const auto& m = sweep_improved[k].result;
        std::snprintf(buf, sizeof buf, "  %.1f   | %.4f %.4f %.4f | %.4f %.4f %.4f | %.4f %.4f\n", alphas[k],
                      p.occlusion.precision(), p.occlusion.recall(), p.occlusion.f1(), m.occlusion.precision(),
                      m.occlusion.recall(), m.occlusion.f1(), p.not_visible.f1(), m.not_visible.f1());
        out << buf;
      }
      std::snprintf(buf, sizeof buf, "  zbuffer: P %.4f R %.4f F1 %.4f | F1nv %.4f;  none: F1nv %.4f\n",
                    zrow.result.occlusion.precision(), zrow.result.occlusion.recall(), zrow.result.occlusion.f1(),
                    zrow.result.not_visible.f1(), nrow.result.not_visible.f1());
      out << buf;
    }
    if (args.has("plot")) {
      std::vector<cli::Series> series(3);
      series[0] = {"paper", alphas, {}, 0xd62728};
      series[1] = {"improved", alphas, {}, 0x1f77b4};
      series[2] = {"zbuffer", alphas, {}, 0x7f7f7f};
      for (std::size_t k = 0; k < alphas.size(); ++k) {
        series[0].y.push_back(sweep_paper[k].result.occlusion.f1());
        series[1].y.push_back(sweep_improved[k].result.occlusion.f1());
        series[2].y.push_back(zrow.result.occlusion.f1());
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
          .value("recall_not_visible", main_result.not_visible.recall());
      j.beginArray("sweep");
      for (std::size_t k = 0; k < alphas.size(); ++k) {
        for (const Row* r : {&sweep_paper[k], &sweep_improved[k]}) {
          j.beginObject()
              .value("method", toString(r->params.method))
              .value("alpha", alphas[k])
              .value("precision", r->result.occlusion.precision())
              .value("recall", r->result.occlusion.recall())
              .value("f1", r->result.occlusion.f1())
              .value("f1_not_visible", r->result.not_visible.f1())
              .endObject();
        }
      }
      j.endArray();
      j.beginObject("zbuffer")
          .value("precision", zrow.result.occlusion.precision())
          .value("recall", zrow.result.occlusion.recall())
          .value("f1", zrow.result.occlusion.f1())
          .value("f1_not_visible", zrow.result.not_visible.f1())
          .endObject();
      j.endObject();
      std::cout << "\n";
    }
    return 0;
  } catch (const tricam::cli::UsageError& e) {
    std::cerr << "tricam-occlusion-eval: " << e.what() << "\n" << kUsage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "tricam-occlusion-eval: " << e.what() << "\n";
    return 1;
  }
}
