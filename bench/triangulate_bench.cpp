// Camera-projector triangulation of a full 1280x960 map (default rig looking at a plane that fills
// the view). Reports ms per map and points/s; the rays are built once, outside the timed loop,
// as the reconstruct pipeline does.
//   build-tri/bench/triangulate_bench --benchmark_repetitions=10
//       --benchmark_report_aggregates_only=true  (one command line)
#include <benchmark/benchmark.h>

#include "../tests/sl/triangulation_fixture.hpp"
#include "inspect3d/sl/triangulation.hpp"

using namespace inspect3d;

namespace {

struct Setup {
  Rig rig;
  test::SyntheticMap synthetic;
  sl::CameraRays rays;
};

const Setup& setup(bool distortion, bool with_vp) {
  static Setup cache[2][2];
  Setup& s = cache[distortion][with_vp];
  if (s.rays.size() == 0) {
    s.rig = distortion ? test::distorted_rig() : default_rig();
    s.synthetic = test::make_synthetic_map(s.rig, 0, test::plane({0, 0, 1}, 0.0), with_vp);
    s.rays = sl::make_camera_rays(s.rig.cameras[0].device.model);
  }
  return s;
}

void BM_Triangulate(benchmark::State& state) {
  const Setup& s = setup(state.range(0) != 0, state.range(1) != 0);
  sl::TriangulationParams p;
  p.threads = static_cast<int>(state.range(2));
  const bool reuse = state.range(3) != 0;
  size_t points = 0;
  sl::TriangulationResult r;
  for (auto _ : state) {
    if (!reuse) r = {};  // a fresh cloud per capture: allocation and page faults included
    sl::triangulate(s.synthetic.map, s.rig.cameras[0].device, s.rig.projector.device, s.rays, p, r);
    points = r.stats.triangulated;
    benchmark::DoNotOptimize(r.cloud.positions.data());
  }
  state.counters["points"] = static_cast<double>(points);
  state.counters["points_per_s"] = benchmark::Counter(
      static_cast<double>(points), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_MakeCameraRays(benchmark::State& state) {
  const Rig rig = test::distorted_rig();
  for (auto _ : state) {
    const sl::CameraRays rays = sl::make_camera_rays(rig.cameras[0].device.model, 2);
    benchmark::DoNotOptimize(rays.dx.data());
  }
}

}  // namespace

BENCHMARK(BM_Triangulate)
    ->ArgNames({"distortion", "vp", "threads", "reuse"})
    ->ArgsProduct({{0, 1}, {0, 1}, {1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_MakeCameraRays)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

BENCHMARK_MAIN();
