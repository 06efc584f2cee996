// Time to write an inspection report (deviation.ply, defects.json, summary.json, report.html
// with 6 overview pictures and a close-up per defect) for the synthetic box of
// tests/inspect/report_fixture.hpp sampled at 0.16 mm (~203k combined points), and its parts.
// Set INSPECT3D_BENCH_OUT=<existing dir> to keep the last report there for a look.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "../tests/inspect/report_fixture.hpp"
#include "inspect3d/inspect/report.hpp"

namespace {
using namespace inspect3d;
using namespace inspect3d::inspect;

const report_fixture::Synthetic& synthetic(bool mesh) {
  static const report_fixture::Synthetic with_mesh = report_fixture::make_synthetic(0.16, true);
  static const report_fixture::Synthetic cloud = report_fixture::make_synthetic(0.16, false);
  return mesh ? with_mesh : cloud;
}

void BM_WriteReport(benchmark::State& state) {
  const auto& s = synthetic(state.range(0) != 0);
  const char* keep = std::getenv("INSPECT3D_BENCH_OUT");
  const std::filesystem::path dir =
      keep != nullptr ? std::filesystem::path(keep)
                      : std::filesystem::temp_directory_path() /
                            ("inspect3d_report_bench_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (auto _ : state) benchmark::DoNotOptimize(write_report(dir, s.result, s.reference, s.params));
  state.counters["points"] = double(s.result.combined.size());
  if (keep == nullptr) std::filesystem::remove_all(dir);
}
BENCHMARK(BM_WriteReport)->Arg(1)->Arg(0)->ArgName("mesh")->Unit(benchmark::kMillisecond);

void BM_SummaryJson(benchmark::State& state) {
  const auto& s = synthetic(true);
  for (auto _ : state) benchmark::DoNotOptimize(summary_json(s.result, s.reference, s.params));
}
BENCHMARK(BM_SummaryJson)->Unit(benchmark::kMillisecond);

void BM_Overviews(benchmark::State& state) {
  const auto& s = synthetic(state.range(0) != 0);
  const DeviationPainter painter(s.result, s.reference, s.params, make_colour_map(s.params, {}));
  for (auto _ : state) benchmark::DoNotOptimize(painter.overviews(6, 480));
}
BENCHMARK(BM_Overviews)->Arg(1)->Arg(0)->ArgName("mesh")->Unit(benchmark::kMillisecond);

void BM_PainterSetup(benchmark::State& state) {
  const auto& s = synthetic(true);
  for (auto _ : state) {
    const DeviationPainter painter(s.result, s.reference, s.params, make_colour_map(s.params, {}));
    benchmark::DoNotOptimize(painter.point_spacing_mm());
  }
}
BENCHMARK(BM_PainterSetup)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
