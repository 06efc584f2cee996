// Thermal simulator speed: one Douglas ADI step (3 line sweeps + the explicit part) on the
// thermo_sim experiment's plate (PMMA 80 x 60 x 4 mm, 12 flat-bottom holes, dx 0.5 mm: 160 x
// 120 x 20 cells) and one 640 x 512 IR frame (3 x 3 samples per pixel), in a oneTBB arena of
// 1 and 2 threads.
//
//   build-<you>/bench/thermo_sim_bench [benchmark flags]
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include "inspect3d/thermo/sim_thermogram.hpp"

namespace {

using namespace inspect3d::thermo;

Plate bench_plate() {
  Plate p = make_plate(thermal_material("pmma"), 80.0, 60.0, 4.0);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i)
      p.holes.push_back({10.0 + 20 * i, 10.0 + 20 * j, 3.0 + 3 * j, 0.5 + 0.5 * i});
  return p;
}

const ConductionGrid& bench_grid() {
  static const ConductionGrid g = build_grid(bench_plate(), {});
  return g;
}

void BM_AdiStep(benchmark::State& state) {
  const ConductionGrid& g = bench_grid();
  ConductionSolver solver(g);
  std::vector<double> q(g.columns(), 0.05);
  solver.deposit_front(q);
  tbb::task_arena arena(static_cast<int>(state.range(0)));
  for (auto _ : state) arena.execute([&] { solver.step(0.1, 0.5); });
  state.counters["cells"] = static_cast<double>(g.cells());
  state.counters["s_per_cell"] = benchmark::Counter(
      static_cast<double>(g.cells()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_IrFrame(benchmark::State& state) {
  const ConductionGrid& g = bench_grid();
  const Plate p = bench_plate();
  const IrCameraParams cam;  // 640 x 512
  tbb::task_arena arena(static_cast<int>(state.range(0)));
  std::vector<float> frame(static_cast<size_t>(cam.width) * cam.height);
  const std::vector<double> rise(g.columns(), 1.0);
  arena.execute([&] {
    const IrCameraSampler sampler(g, p, ir_camera(p, cam), cam.samples_per_axis);
    for (auto _ : state) sampler.render(rise, cam.ambient_k, frame.data());
  });
}

}  // namespace

BENCHMARK(BM_AdiStep)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_IrFrame)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
