// Deviation + defect segmentation of one 640 x 480 view (default rig binned 2) of the end cover
// with its pasted patch and dent, against the clean end cover mesh tessellated finely enough to
// have ~500k triangles (issue 9: "a 640x480 view against a 500k-triangle reference").
// Run: build/bench/inspect_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <nlohmann/json.hpp>

#include "inspect3d/core/rig.hpp"
#include "inspect3d/inspect/defects.hpp"
#include "inspect3d/inspect/deviation.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect3d/sim/view.hpp"

namespace {

using namespace inspect3d;

constexpr int kSegments = 12288;  // -> ~0.5 M triangles for the whole cover

struct Fixture {
  PointCloud scan;
  inspect::Reference ref;
  size_t triangles = 0;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    const sim::Scene scene =
        sim::build_named_scene("end_cover_defect", nlohmann::json{{"segments", kSegments}});
    sim::ViewParams vp;
    vp.render.rays_per_pixel = 1;
    x.scan = sim::render_view(scene, sim::binned_rig(default_rig(), 2), vp);
    sim::EndCoverParams p;
    p.segments = kSegments;
    const TriangleMesh mesh = sim::make_end_cover_scene(p).merged_mesh();
    x.triangles = mesh.triangles.size();
    x.ref = inspect::Reference::from_mesh(mesh);
    return x;
  }();
  return f;
}

void set_counters(benchmark::State& state, const Fixture& f) {
  state.counters["points"] = static_cast<double>(f.scan.count_valid());
  state.counters["triangles"] = static_cast<double>(f.triangles);
}

void BM_Deviation(benchmark::State& state) {
  const Fixture& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(inspect::compute_deviation(f.scan, f.ref));
  set_counters(state, f);
}

void BM_Segmentation(benchmark::State& state) {
  const Fixture& f = fixture();
  const inspect::DeviationResult dev = inspect::compute_deviation(f.scan, f.ref);
  for (auto _ : state) benchmark::DoNotOptimize(inspect::find_defects(f.scan, dev));
  set_counters(state, f);
}

void BM_DeviationAndSegmentation(benchmark::State& state) {
  const Fixture& f = fixture();
  size_t defects = 0;
  for (auto _ : state) {
    const inspect::DeviationResult dev = inspect::compute_deviation(f.scan, f.ref);
    defects = inspect::find_defects(f.scan, dev).defects.size();
  }
  set_counters(state, f);
  state.counters["defects"] = static_cast<double>(defects);
}

void BM_ReferenceBuild(benchmark::State& state) {
  sim::EndCoverParams p;
  p.segments = kSegments;
  const TriangleMesh mesh = sim::make_end_cover_scene(p).merged_mesh();
  for (auto _ : state) benchmark::DoNotOptimize(inspect::Reference::from_mesh(mesh));
  state.counters["triangles"] = static_cast<double>(mesh.triangles.size());
}

}  // namespace

BENCHMARK(BM_Deviation)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Segmentation)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DeviationAndSegmentation)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReferenceBuild)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
