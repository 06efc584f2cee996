// Deviation + defect segmentation of one 640 x 480 view (default rig binned 2) against a mesh
// reference of up to ~1M triangles (issue 9: "a 640x480 view against a 500k-triangle
// reference"). Needs INSPECT3D_DATA (the bunny). Subdivided meshes are used rather than the end
// cover at high `segments`: that one is made of long slivers whose boxes overlap, which measures
// the mesh, not the query (12288 segments, 0.8M triangles: 1.9 s for a view).
// Run: build/bench/inspect_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <string>

#include "bench_meshes.hpp"
#include "inspect3d/core/rig.hpp"
#include "inspect3d/inspect/defects.hpp"
#include "inspect3d/inspect/deviation.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect3d/sim/view.hpp"

namespace {

using namespace inspect3d;

struct Fixture {
  PointCloud scan;
  inspect::Reference ref;
  size_t triangles = 0;
};

// Scene "bunny" (shared data) or "end_cover_defect"; the reference is the clean mesh subdivided
// `levels` times (bunny: 70k -> 280k -> 1.1M triangles).
Fixture make_fixture(const std::string& name, int levels) {
  Fixture x;
  const sim::Scene scene = sim::build_scene(name);
  sim::ViewParams vp;
  vp.render.rays_per_pixel = 1;
  x.scan = sim::render_view(scene, sim::binned_rig(default_rig(), 2), vp);
  TriangleMesh mesh =
      name == "bunny" ? scene.merged_mesh() : sim::make_end_cover_scene({}).merged_mesh();
  for (int k = 0; k < levels; ++k) mesh = inspect3d::bench::subdivided(mesh);
  x.triangles = mesh.triangles.size();
  x.ref = inspect::Reference::from_mesh(mesh);
  return x;
}

const Fixture& fixture(int which) {
  static const Fixture f[4] = {make_fixture("bunny", 0), make_fixture("bunny", 1),
                               make_fixture("bunny", 2), make_fixture("end_cover_defect", 0)};
  return f[which];
}

void set_counters(benchmark::State& state, const Fixture& f) {
  state.counters["points"] = static_cast<double>(f.scan.count_valid());
  state.counters["triangles"] = static_cast<double>(f.triangles);
}

void BM_Deviation(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(inspect::compute_deviation(f.scan, f.ref));
  set_counters(state, f);
}

void BM_Segmentation(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  const inspect::DeviationResult dev = inspect::compute_deviation(f.scan, f.ref);
  for (auto _ : state) benchmark::DoNotOptimize(inspect::find_defects(f.scan, dev));
  set_counters(state, f);
}

void BM_DeviationAndSegmentation(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  size_t defects = 0;
  for (auto _ : state) {
    const inspect::DeviationResult dev = inspect::compute_deviation(f.scan, f.ref);
    defects = inspect::find_defects(f.scan, dev).defects.size();
  }
  set_counters(state, f);
  state.counters["defects"] = static_cast<double>(defects);
}

}  // namespace

// Arg: 0..2 bunny with 0..2 subdivisions, 3 end cover (with its defects) at 512 segments.
BENCHMARK(BM_Deviation)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Segmentation)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DeviationAndSegmentation)
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_MAIN();
