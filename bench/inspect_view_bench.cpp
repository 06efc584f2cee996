// Per-view cost of the whole inspection (issue 9, "Speed"): one 640x480 view (~300 k points)
// against a library reference with ~1 M fit points and a ~500 k-triangle CAD mesh: alignment
// (ORB retrieval + SIFT + EPnP + ICP), deviation, segmentation, separately and together, and the
// streaming throughput of inspect_views over 16 views.
//
// Part: the end cover with its two 0.1 mm defects, scaled 1.55x (Ø55.8 mm) so it fills the
// default rig's 640x480 view, speckle-textured, turned by hand (16 views, upper hemisphere).
// Reference: the clean end cover CAD at the same scale, subdivided twice (539 k triangles), and
// its library (10 rendered keyframes; model voxel chosen for ~1 M fit points).
//
//   build-<you>/bench/inspect_view_bench --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true   (one command line)
// Times are wall and process CPU (all threads); each iteration takes the next of the 16 views.
#include <benchmark/benchmark.h>

#include <chrono>
#include <iostream>

#include "../src/inspect/pipeline_internal.hpp"
#include "bench_meshes.hpp"
#include "inspect3d/cloud/transform.hpp"
#include "inspect3d/core/rig.hpp"
#include "inspect3d/inspect/defects.hpp"
#include "inspect3d/inspect/reference.hpp"
#include "inspect3d/sim/motion.hpp"
#include "inspect3d/sim/view.hpp"

namespace {

using namespace inspect3d;

constexpr double kScale = 1.55;
constexpr int kViews = 16;

const Rig& rig() {
  static const Rig r = sim::binned_rig(default_rig(), 2);
  return r;
}

sim::Scene scaled(sim::Scene s) {
  Eigen::Isometry3d scale = Eigen::Isometry3d::Identity();
  scale.linear() *= kScale;  // a similarity, applied to the vertices only
  for (auto& m : s.meshes) m.mesh.transform(scale);
  for (auto& sp : s.spheres) {
    sp.centre *= kScale;
    sp.radius *= kScale;
  }
  return s;
}

struct Setup {
  inspect::InspectionReference reference;
  inspect::detail::PreparedReference prepared;
  inspect::InspectParams params;
  std::vector<reg::View> views;                    ///< as loaded (no normals yet)
  std::vector<inspect::ViewAlignment> alignments;  ///< of each view, computed once
  std::vector<PointCloud> aligned;                 ///< trusted views in the reference frame
};

inspect::InspectionReference make_reference() {
  const TriangleMesh cad =
      bench::subdivided(scaled(sim::make_end_cover_scene({})).merged_mesh(), 2);
  reg::MeshLibraryParams lp;
  lp.keyframes = 10;
  lp.texture.kind = sim::SolidTexture::Kind::Speckle;
  lp.model_voxel_mm = 0.06;
  return inspect::reference_from_library(reg::build_library_from_mesh(cad, rig(), lp));
}

std::vector<reg::View> make_views() {
  sim::Scene part = scaled(sim::build_scene("end_cover_defect"));
  sim::apply_solid_texture(part, {sim::SolidTexture::Kind::Speckle});
  sim::HandTurnedParams hp;
  hp.views = kViews;
  hp.coverage = 0.5;
  hp.part_centre = part.merged_mesh().bounds().center().cast<double>();
  const auto poses = sim::hand_turned_poses(hp);
  std::vector<reg::View> views;
  for (int k = 0; k < kViews; ++k) {
    sim::ViewParams vp;
    vp.render.rays_per_pixel = 1;
    vp.render.seed = 10 + static_cast<unsigned>(k);
    reg::View v;
    v.name = "view " + std::to_string(k);
    v.cloud = sim::render_view(sim::posed_scene(part, poses[k]), rig(), vp);
    v.camera = rig().cameras.front().device;
    v.true_world_from_part = poses[k];
    views.push_back(std::move(v));
  }
  return views;
}

Setup& setup() {
  static Setup s = [] {
    Setup x;
    x.reference = make_reference();
    x.prepared = inspect::detail::prepare_reference(x.reference, x.params);
    x.views = make_views();
    for (const reg::View& v0 : x.views) {
      reg::View v = v0;
      x.alignments.push_back(inspect::detail::align_view(v, x.prepared, x.params));
      if (!x.alignments.back().result.trustworthy()) continue;
      x.aligned.push_back(
          cloud::transformed(v.cloud, x.alignments.back().result.target_from_source));
      if (x.params.edges.margin_px > 0) cloud::remove_edge_points(x.aligned.back(), x.params.edges);
    }
    std::cerr << "reference: " << x.reference.fit_cloud.size() << " fit points, "
              << x.reference.mesh->triangles.size() << " triangles; " << x.aligned.size() << " of "
              << kViews << " views trusted\n";
    return x;
  }();
  return s;
}

void view_counters(benchmark::State& state, double points) {
  state.counters["points"] = points;
  state.counters["fit_points"] = static_cast<double>(setup().reference.fit_cloud.size());
  state.counters["triangles"] = static_cast<double>(setup().reference.mesh->triangles.size());
}

// Alignment of one view as inspect_views does it (ORB retrieval, SIFT pairs, EPnP, ICP,
// agreement). sift_scale_pct: the view's SIFT detect_scale in percent (50 = the default);
// sift_features: its max_features (2000 = the default). Counters:
// the share of views trusted and the worst true error of a trusted view.
void BM_Align(benchmark::State& state) {
  Setup& s = setup();
  inspect::InspectParams params = s.params;
  params.view_sift.detect_scale = state.range(0) / 100.0;
  params.view_sift.max_features = static_cast<int>(state.range(1));
  size_t k = 0, trusted = 0, n = 0;
  double coarse = 0, fine = 0, points = 0, worst_deg = 0, worst_mm = 0;
  for (auto _ : state) {
    state.PauseTiming();
    reg::View v = s.views[k++ % s.views.size()];
    state.ResumeTiming();
    const inspect::ViewAlignment a = inspect::detail::align_view(v, s.prepared, params);
    state.PauseTiming();
    coarse += a.coarse_ms, fine += a.fine_ms, points += static_cast<double>(v.cloud.count_valid());
    ++n;
    if (a.result.trustworthy()) {
      ++trusted;
      const Eigen::Isometry3d truth = v.true_world_from_part->inverse();
      const Eigen::Isometry3d& est = a.result.target_from_source;
      const Eigen::Vector3d c = cloud::centroid(v.cloud);
      worst_deg = std::max(
          worst_deg, sim::rotation_angle(est.linear() * truth.linear().transpose()) * 180.0 / M_PI);
      worst_mm = std::max(worst_mm, (est * c - truth * c).norm());
    }
    state.ResumeTiming();
  }
  view_counters(state, points / static_cast<double>(n));
  state.counters["coarse_ms"] = coarse / static_cast<double>(n);
  state.counters["icp_ms"] = fine / static_cast<double>(n);
  state.counters["trusted"] = static_cast<double>(trusted) / static_cast<double>(n);
  state.counters["worst_deg"] = worst_deg;
  state.counters["worst_um"] = 1000.0 * worst_mm;
}

void BM_Deviation(benchmark::State& state) {
  Setup& s = setup();
  size_t k = 0;
  double points = 0;
  for (auto _ : state) {
    const PointCloud& scan = s.aligned[k++ % s.aligned.size()];
    benchmark::DoNotOptimize(inspect::compute_deviation(scan, s.prepared.deviation).matched);
    points += static_cast<double>(scan.count_valid());
  }
  view_counters(state, points / static_cast<double>(state.iterations()));
}

void BM_Segmentation(benchmark::State& state) {
  Setup& s = setup();
  std::vector<inspect::DeviationResult> dev;
  for (const PointCloud& scan : s.aligned)
    dev.push_back(inspect::compute_deviation(scan, s.prepared.deviation));
  size_t k = 0, defects = 0;
  inspect::DefectParams dp = s.params.defects;
  dp.tolerance = s.params.tolerance;
  for (auto _ : state) {
    const size_t i = k++ % s.aligned.size();
    defects += inspect::find_defects(s.aligned[i], dev[i], dp).defects.size();
  }
  state.counters["defects"] = static_cast<double>(defects) / static_cast<double>(k);
}

// measure_view: transform, edge points, deviation, exclusions, segmentation, output cloud.
void BM_Measure(benchmark::State& state) {
  Setup& s = setup();
  size_t k = 0;
  double dev_ms = 0, seg_ms = 0;
  for (auto _ : state) {
    const size_t i = k++ % s.views.size();
    inspect::ViewInspection out;
    out.alignment = s.alignments[i];
    inspect::detail::measure_view(s.views[i], s.prepared, s.params, out);
    dev_ms += out.deviation_ms, seg_ms += out.defects_ms;
  }
  state.counters["deviation_ms"] = dev_ms / static_cast<double>(k);
  state.counters["segmentation_ms"] = seg_ms / static_cast<double>(k);
}

// One view end to end, one after the other (latency): align + measure.
void BM_ViewTotal(benchmark::State& state) {
  Setup& s = setup();
  size_t k = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const size_t i = k++ % s.views.size();
    reg::View v = s.views[i];
    state.ResumeTiming();
    inspect::ViewInspection out;
    out.alignment = inspect::detail::align_view(v, s.prepared, s.params);
    inspect::detail::measure_view(v, s.prepared, s.params, out);
  }
}

// inspect_views over the 16 views (views already rendered: the loader copies). Includes
// preparing the reference (ICP target over the fit cloud, BVH) and the part-level steps; the
// steady-state rate counts from the first finished view to the last.
void BM_Stream(benchmark::State& state) {
  Setup& s = setup();
  inspect::InspectParams p = s.params;
  p.max_views_in_flight = static_cast<int>(state.range(0));
  double steady = 0;
  for (auto _ : state) {
    std::chrono::steady_clock::time_point first, last;
    const auto r = inspect::inspect_views([&](int k) { return s.views[static_cast<size_t>(k)]; },
                                          kViews, s.reference, p,
                                          [&](const inspect::ViewInspection& v, int) {
                                            last = std::chrono::steady_clock::now();
                                            if (v.index == 0) first = last;
                                          });
    steady += (kViews - 1) / std::chrono::duration<double>(last - first).count();
    benchmark::DoNotOptimize(r.defects.size());
  }
  state.counters["views_per_s"] = benchmark::Counter(
      kViews * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["steady_views_per_s"] = steady / static_cast<double>(state.iterations());
}

void BM_PrepareReference(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(
        inspect::detail::prepare_reference(setup().reference, setup().params).source);
}

}  // namespace

BENCHMARK(BM_Align)
    ->ArgsProduct({{50, 100}, {2000, 1000}})
    ->ArgNames({"sift_scale_pct", "sift_features"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(16);
BENCHMARK(BM_Deviation)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_Segmentation)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_Measure)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_ViewTotal)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(16);
BENCHMARK(BM_Stream)
    ->Arg(2)
    ->ArgName("in_flight")
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK(BM_PrepareReference)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(2);
BENCHMARK_MAIN();
