// tricam-bench, virtual rig: one frame set (SR4000 with 2 × 2 = 4 sub-rays per pixel, two 1024×768 CCDs) of
// the 20-object table-top scene, on one thread and on two, and ray casting into a 100 k-triangle mesh.
//
//   build/bin/tricam-bench --benchmark_filter=Render --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <cmath>
#include <string>

#include <benchmark/benchmark.h>

#include <tricam/sim/virtual_rig.h>

namespace {

const std::string kScene = std::string(TRICAM_DATA_DIR) + "/scenes/table_top.yaml";

void BM_RenderFrameSet(benchmark::State& state) {
  tricam::sim::Scene scene = tricam::sim::Scene::load(kScene);
  scene.tof.supersample = 2;  // 4 rays per ToF pixel
  tricam::sim::VirtualRig rig(scene, static_cast<int>(state.range(0)));
  tricam::sim::FrameSet fs;
  int frame = 0;
  rig.render(frame, fs);  // sizes the buffers
  for (auto _ : state) {
    rig.render(frame, fs);
    frame = (frame + 1) % scene.frames;
    benchmark::DoNotOptimize(fs.images[0].data);
  }
  const double rays = 176.0 * 144 * 4 + 2.0 * 1024 * 768;
  state.counters["rays_per_second"] = benchmark::Counter(rays * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["objects"] = static_cast<double>(scene.objects.size());
}
BENCHMARK(BM_RenderFrameSet)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

/// A 100 k-triangle sphere-like mesh (a subdivided UV sphere), primary rays from a pinhole camera.
void BM_RayCastMesh100k(benchmark::State& state) {
  using namespace tricam::sim;
  auto mesh = std::make_shared<TriangleMesh>();
  const int rings = 158, segs = 316;  // 2 · 158 · 316 ≈ 100 k triangles
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j < segs; ++j) {
      const float th = static_cast<float>(M_PI) * i / rings, ph = 2 * static_cast<float>(M_PI) * j / segs;
      const float r = 0.3f * (1 + 0.05f * std::sin(7 * th) * std::cos(5 * ph));
      mesh->vertices.emplace_back(r * std::sin(th) * std::cos(ph), r * std::sin(th) * std::sin(ph), r * std::cos(th));
    }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segs; ++j) {
      const int a = i * segs + j, b = i * segs + (j + 1) % segs, c = (i + 1) * segs + j, d = (i + 1) * segs + (j + 1) % segs;
      mesh->faces.push_back({a, c, b});
      mesh->faces.push_back({b, c, d});
    }
  SceneGeometry g;
  Shape s;
  s.type = ShapeType::kMesh;
  s.mesh = mesh;
  s.pose.translation() = Eigen::Vector3f(0, 0, 1.0f);
  g.add(s, "blob");
  g.build();
  const int w = 320, h = 240;
  std::size_t hits = 0;
  for (auto _ : state) {
    Ray ray;
    Hit hit;
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        ray.dir = Eigen::Vector3f((u - w / 2) / 300.f, (v - h / 2) / 300.f, 1.f).normalized();
        hits += g.intersect(ray, hit);
      }
  }
  benchmark::DoNotOptimize(hits);
  state.counters["triangles"] = static_cast<double>(mesh->faces.size());
  state.counters["rays_per_second"] = benchmark::Counter(double(w) * h * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RayCastMesh100k)->Unit(benchmark::kMillisecond);

}  // namespace
