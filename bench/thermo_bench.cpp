// PPT of 1000 frames of 640 x 512 (issue 12, "Speed"): amplitude and phase at every bin (501),
// per-pixel cv::dft over blocks of pixels in a oneTBB arena of 1 and 2 threads.
//
//   build-<you>/bench/thermo_bench [benchmark flags]
//   scripts/bench_ppt_numpy.py --bench build-<you>/bench/thermo_bench --json
// The peer script runs this program and numpy's rfft on a cube of the same shape and formula
// (synthetic_flash below) in the same run, and prints both with their ratio.
#include <benchmark/benchmark.h>

#include <cmath>

#include "inspect3d/thermo/ppt.hpp"

namespace {

using namespace inspect3d;
using namespace inspect3d::thermo;

constexpr int kWidth = 640, kHeight = 512, kFrames = 1000;
constexpr double kRateHz = 50.0;

/// dT = 1/sqrt(t) after a flash at t = 0, delayed by 30 % over a 100 x 80 px block (a flaw);
/// frames start one period after the flash. The values do not change the FFT's cost.
const Thermogram& synthetic_flash() {
  static const Thermogram t = [] {
    Thermogram c;
    c.width = kWidth;
    c.height = kHeight;
    c.excitation = {ExcitationKind::Flash, 0.0, 0.0};
    for (int k = 0; k < kFrames; ++k) c.times_s.push_back((k + 1) / kRateHz);
    c.values.resize(c.frame_pixels() * kFrames);
    for (int k = 0; k < kFrames; ++k) {
      const double s = c.times_s[k], sound = 1.0 / std::sqrt(s);
      const double flaw = sound * (1.0 + 0.3 * std::exp(-s / 2.0));
      float* f = c.frame(k);
      for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
          const bool in = x >= 270 && x < 370 && y >= 216 && y < 296;
          f[y * kWidth + x] = static_cast<float>(295.0 + (in ? flaw : sound));
        }
    }
    return c;
  }();
  return t;
}

/// Into a result whose buffers are reused (as numpy's peer reuses its output arrays); the
/// first, untimed call allocates them.
void BM_PptAllBins(benchmark::State& state) {
  const Thermogram& t = synthetic_flash();
  PptParams p;
  p.threads = static_cast<int>(state.range(0));
  PptResult r;
  run_ppt(t, p, r);
  for (auto _ : state) {
    run_ppt(t, p, r);
    benchmark::DoNotOptimize(r.phase.data());
  }
  state.counters["bins"] = r.bins();
  state.counters["frames"] = kFrames;
  state.counters["pixels"] = static_cast<double>(t.frame_pixels());
}

}  // namespace

/// A fresh result every time: includes allocating and first touching 1.3 GB of output.
void BM_PptAllBinsFreshOutput(benchmark::State& state) {
  const Thermogram& t = synthetic_flash();
  PptParams p;
  p.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    PptResult r = run_ppt(t, p);
    benchmark::DoNotOptimize(r.phase.data());
  }
}

BENCHMARK(BM_PptAllBinsFreshOutput)
    ->ArgName("threads")
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->UseRealTime();

BENCHMARK(BM_PptAllBins)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->UseRealTime();

BENCHMARK_MAIN();
