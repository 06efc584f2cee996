// Binocular phase matching (sl::match_phase) of two decoded one-axis gray_phase maps (12 steps),
// rendered once by the virtual scanner: default_rig()'s camera plus a second one 40.5 deg to the
// right (136 mm baseline), a sphere (r = 15 mm, ~30 % of the pixels valid) or the plane scene
// (~90 %), camera 640x480 or 1280x960. Timed: match_phase alone (both passes, left-right check,
// triangulation, cloud), the camera rays included (match_phase builds them per call).
//   build-binoc/bench/phase_match_bench --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true  (one command line)
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <numbers>
#include <utility>

#include "inspect3d/core/rig.hpp"
#include "inspect3d/sim/renderer.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect3d/sl/decode.hpp"
#include "inspect3d/sl/phase_match.hpp"

using namespace inspect3d;

namespace {

// default_rig() with both cameras resampled to width w (same field of view), plus cam1.
Rig two_camera_rig(int w) {
  Rig rig = default_rig();
  PinholeModel& m = rig.cameras[0].device.model;
  const double s = static_cast<double>(w) / m.width;
  m.K(0, 0) *= s;
  m.K(1, 1) *= s;
  m.K(0, 2) = (m.K(0, 2) + 0.5) * s - 0.5;
  m.K(1, 2) = (m.K(1, 2) + 0.5) * s - 0.5;
  m.width = w;
  m.height = static_cast<int>(std::lround(m.height * s));
  rig.cameras[0].lens.pixel_pitch_mm /= s;
  RigCamera second = rig.cameras[0];
  second.name = "cam1";
  const double a = 40.5 * std::numbers::pi / 180.0;
  second.device.dev_from_world = look_at(150.0 * Eigen::Vector3d(std::sin(a), 0, std::cos(a)),
                                         Eigen::Vector3d::Zero(), Eigen::Vector3d(0, -1, 0));
  rig.cameras.push_back(second);
  return rig;
}

struct Maps {
  Rig rig;
  sl::ProjectorMap a, b;
};

const Maps& maps(bool sphere, int width) {
  static std::map<std::pair<bool, int>, Maps> cache;
  auto it = cache.find({sphere, width});
  if (it != cache.end()) return it->second;
  Maps m;
  m.rig = two_camera_rig(width);
  SequenceSpec seq;  // gray_phase, x only
  seq.steps = 12;
  seq.projector_width = m.rig.projector.device.model.width;
  seq.projector_height = m.rig.projector.device.model.height;
  const sim::Scene scene = sphere ? sim::make_sphere_scene({}) : sim::make_plane_scene({});
  sim::RenderSettings rs;
  rs.rays_per_pixel = 1;
  const sim::RenderResult rr = sim::render_capture(scene, m.rig, make_frames(seq), rs);
  sl::DecodeParams dp;
  dp.sensor = m.rig.cameras[0].sensor;
  m.a = sl::decode(to_float_frames(rr.cameras[0].frames), seq, dp);
  m.b = sl::decode(to_float_frames(rr.cameras[1].frames), seq, dp);
  return cache.emplace(std::make_pair(sphere, width), std::move(m)).first->second;
}

void BM_MatchPhase(benchmark::State& state) {
  const Maps& m = maps(state.range(0) != 0, static_cast<int>(state.range(1)));
  sl::PhaseMatchParams p;
  p.threads = static_cast<int>(state.range(2));
  p.check_consistency = state.range(3) != 0;
  size_t points = 0;
  for (auto _ : state) {
    const sl::PhaseMatchResult r =
        sl::match_phase(m.a, m.b, m.rig.cameras[0].device, m.rig.cameras[1].device, p);
    points = r.stats.matched;
    benchmark::DoNotOptimize(r.cloud.positions.data());
  }
  state.counters["valid_a"] = static_cast<double>(m.a.count_valid());
  state.counters["points"] = static_cast<double>(points);
  state.counters["points_per_s"] = benchmark::Counter(
      static_cast<double>(points), benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

BENCHMARK(BM_MatchPhase)
    ->ArgNames({"sphere", "width", "threads", "lr"})
    ->ArgsProduct({{1, 0}, {640, 1280}, {1, 2}, {1}})
    ->Args({0, 640, 2, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
