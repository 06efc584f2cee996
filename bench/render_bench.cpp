// Virtual-scanner speed on the end-cover scene with the default rig (camera 1280x960, projector
// 640x480), 4 rays per pixel.
//   BM_GeometryPass: primary rays + shadow rays + double refinement + lighting, once per capture.
//     items_per_second = camera sample rays (1280 * 960 * 4 per pass); camera_rays/s also counts
//     the extra pixel-centre ground-truth rays, shadow_rays/s the projector occlusion queries.
//     samples/cpu_s = samples per second of process CPU time (all threads): the throughput one
//     dedicated core gives, unaffected by other jobs on a shared machine.
//   BM_FrameShading: one frame of a sequence after the geometry pass (pattern lookups, defocus
//     ladders, sensor noise): the per-frame cost.
// Run: build-<you>/bench/render_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include "inspect3d/core/pattern.hpp"
#include "inspect3d/core/rig.hpp"
#include "inspect3d/sim/renderer.hpp"
#include "inspect3d/sim/scenes.hpp"

namespace {

using namespace inspect3d;

// Process CPU time (all threads, user + system): on a machine shared with other jobs, wall time
// measures the neighbours; work per CPU second does not.
double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

const sim::Scene& end_cover() {
  static const sim::Scene scene = sim::build_scene("end_cover");
  return scene;
}

const Rig& rig() {
  static const Rig r = default_rig();
  return r;
}

sim::RenderSettings settings(int threads) {
  sim::RenderSettings s;
  s.rays_per_pixel = 4;
  s.threads = threads;
  return s;
}

void BM_GeometryPass(benchmark::State& state) {
  const sim::RenderSettings s = settings(static_cast<int>(state.range(0)));
  std::uint64_t camera_rays = 0, shadow_rays = 0, samples = 0;
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    const sim::CaptureRenderer renderer(end_cover(), rig(), s);
    camera_rays += renderer.camera_rays();
    shadow_rays += renderer.shadow_rays();
    samples += static_cast<std::uint64_t>(1280) * 960 * s.rays_per_pixel;
  }
  const double cpu = process_cpu_seconds() - cpu0;
  state.SetItemsProcessed(static_cast<int64_t>(samples));
  state.counters["samples/cpu_s"] = static_cast<double>(samples) / cpu;
  state.counters["camera_rays/s"] =
      benchmark::Counter(static_cast<double>(camera_rays), benchmark::Counter::kIsRate);
  state.counters["shadow_rays/s"] =
      benchmark::Counter(static_cast<double>(shadow_rays), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GeometryPass)->Arg(2)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FrameShading(benchmark::State& state) {
  const sim::RenderSettings s = settings(static_cast<int>(state.range(0)));
  const sim::CaptureRenderer renderer(end_cover(), rig(), s);
  SequenceSpec seq;
  seq.projector_width = 640;
  seq.projector_height = 480;
  const FrameSpec frame = make_frames(seq).back();  // a sinusoid of the gray_phase sequence
  sim::RenderResult result = renderer.start_result();
  int index = 0;
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    renderer.render_frame(index++, frame, result);
    benchmark::DoNotOptimize(result.cameras[0].frames.back().pixels.data());
    result.cameras[0].frames.clear();
  }
  state.SetItemsProcessed(state.iterations() * 1280 * 960);  // pixels
  state.counters["cpu_ms/frame"] = 1e3 * (process_cpu_seconds() - cpu0) / state.iterations();
}
BENCHMARK(BM_FrameShading)->Arg(2)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
