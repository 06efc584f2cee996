// Speed of the coarse registration stages (register module) on one view.
//   BM_GeometryFeatures  voxel down-sampling + FPFH of a 290 k-point bunny view (3 or 4 mm voxels:
//                        ~4.9 k or ~2.7 k samples).
//   BM_GeometryCoarse    matching + RANSAC + refinement + symmetry check of that view's features
//                        against the bunny model's (cached, as a library would hold them).
//   BM_TextureFeatures   texture -> 8 bit, SIFT or ORB detection + description, lifting to 3D on
//                        a 640 x 480 organized view of a blob-textured box (tests' synthetic view).
//   BM_TexturePose       matching + consistency filter + pose (Kabsch RANSAC or EPnP) between two
//                        such views.
// Arg "threads": a oneTBB arena of that size. Counters: cpu_ms (process CPU per iteration, all
// threads: the fair number on a shared machine) and stage times (wall, ms).
// Run (one command line): INSPECT3D_DATA=../shared/data build-coarse/bench/coarse_bench
//          --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <tbb/task_arena.h>

#include <filesystem>
#include <map>

#include "../tests/register/coarse_shapes.hpp"
#include "../tests/register/coarse_synthetic.hpp"
#include "inspect3d/core/data_dir.hpp"
#include "inspect3d/core/mesh_io.hpp"
#include "inspect3d/register/coarse_geometry.hpp"
#include "inspect3d/register/coarse_texture.hpp"

using namespace inspect3d;

namespace {

double process_cpu_seconds() {  // all threads, user + system
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct GeometrySetup {
  PointCloud view;
  reg::GeometryCoarseParams params;
  reg::GeometryFeatures model_features;
};

// One setup per voxel size (0.1 mm units), built on first use.
const GeometrySetup& geometry_setup(int64_t voxel_dmm) {
  static std::map<int64_t, GeometrySetup> cache;
  auto it = cache.find(voxel_dmm);
  if (it != cache.end()) return it->second;
  const GeometrySetup s = [&] {
    GeometrySetup g;
    // INSPECT3D_DATA=../shared/data (an InputError naming the variable when unset).
    TriangleMesh mesh = read_mesh(data_file("meshes/stanford-bunny.obj", "bunny mesh"));
    Eigen::Isometry3d centre = Eigen::Isometry3d::Identity();
    centre.translation() = -mesh.bounds().center().cast<double>();
    mesh.transform(centre);
    g.params.voxel_mm = 0.1f * static_cast<float>(voxel_dmm);
    const PointCloud part = test::sample_mesh(mesh, 1000.0, 600000, 0.05, 2);
    std::mt19937 rng(3);
    g.view =
        test::transformed(test::facing(part, Eigen::Vector3f(0.3f, 0.2f, 0.93f).normalized(), 0.0f),
                          test::random_pose(rng, 50));
    g.model_features =
        reg::geometry_features(test::sample_mesh(mesh, 1000.0, 300000, 0.05, 1), g.params);
    return g;
  }();
  return cache.emplace(voxel_dmm, s).first->second;
}

void BM_GeometryFeatures(benchmark::State& state) {
  const GeometrySetup& g = geometry_setup(state.range(1));
  tbb::task_arena arena(static_cast<int>(state.range(0)));
  reg::GeometryFeatures f;
  double voxel = 0, fpfh = 0;
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    arena.execute([&] { f = reg::geometry_features(g.view, g.params); });
    voxel += f.downsample_ms;
    fpfh += f.fpfh_ms;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["points"] = static_cast<double>(g.view.size());
  state.counters["samples"] = static_cast<double>(f.points.size());
  state.counters["voxel_ms"] = voxel / n;
  state.counters["fpfh_ms"] = fpfh / n;
  state.counters["cpu_ms"] = 1e3 * (process_cpu_seconds() - cpu0) / n;
}

void BM_GeometryCoarse(benchmark::State& state) {
  const GeometrySetup& g = geometry_setup(state.range(1));
  tbb::task_arena arena(static_cast<int>(state.range(0)));
  const reg::GeometryFeatures f = reg::geometry_features(g.view, g.params);
  reg::GeometryCoarseResult r;
  reg::GeometryStageMs sum;
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    arena.execute([&] { r = reg::coarse_from_geometry(f, g.model_features, g.params); });
    sum.matching += r.stage_ms.matching;
    sum.ransac += r.stage_ms.ransac;
    sum.refine += r.stage_ms.refine;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["ok"] = r.registration.status == reg::RegistrationStatus::Ok;
  state.counters["view_samples"] = static_cast<double>(f.points.size());
  state.counters["model_samples"] = static_cast<double>(g.model_features.points.size());
  state.counters["draws"] = r.registration.iterations;
  state.counters["match_ms"] = sum.matching / n;
  state.counters["ransac_ms"] = sum.ransac / n;
  state.counters["refine_ms"] = sum.refine / n;
  state.counters["cpu_ms"] = 1e3 * (process_cpu_seconds() - cpu0) / n;
}

struct TextureSetup {
  PosedDevice cam_b;
  PointCloud a, b;
};

const TextureSetup& texture_setup() {
  static const TextureSetup s = [] {
    TextureSetup t;
    const Eigen::AlignedBox3d box(Eigen::Vector3d(-100, -75, -30), Eigen::Vector3d(100, 75, 30));
    PosedDevice cam_a;
    cam_a.model = t.cam_b.model = test::vga_camera();
    const Eigen::Vector3d ca(60, -120, -380);
    cam_a.dev_from_world = look_at(ca, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
    const Eigen::Matrix3d turn(Eigen::AngleAxisd(0.44, Eigen::Vector3d::UnitY()));
    t.cam_b.dev_from_world = look_at(turn * ca, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
    const auto tex = test::BlobTexture::random(box, 4000, 7);
    t.a = test::render_view(cam_a, box, tex, cam_a.dev_from_world, 0.02, 1);
    t.b = test::render_view(t.cam_b, box, tex, Eigen::Isometry3d::Identity(), 0.02, 2);
    return t;
  }();
  return s;
}

reg::FeatureParams feature_params(int64_t orb) {
  reg::FeatureParams p;
  p.type = orb ? reg::FeatureType::Orb : reg::FeatureType::Sift;
  return p;
}

void BM_TextureFeatures(benchmark::State& state) {
  const TextureSetup& t = texture_setup();
  tbb::task_arena arena(static_cast<int>(state.range(1)));
  const reg::FeatureParams p = feature_params(state.range(0));
  reg::ViewFeatures f;
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) arena.execute([&] { f = reg::extract_features(t.a, p); });
  state.counters["keypoints"] = static_cast<double>(f.size());
  state.counters["cpu_ms"] = 1e3 * (process_cpu_seconds() - cpu0) / state.iterations();
}

void BM_TexturePose(benchmark::State& state) {
  const TextureSetup& t = texture_setup();
  const reg::ViewFeatures fa = reg::extract_features(t.a), fb = reg::extract_features(t.b);
  reg::TextureCoarseParams p;
  p.method = state.range(0) ? reg::TexturePoseMethod::Epnp : reg::TexturePoseMethod::Kabsch3d;
  reg::TextureCoarseResult r;
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) r = reg::coarse_from_texture(fa, fb, t.cam_b, p);
  state.counters["ok"] = r.registration.status == reg::RegistrationStatus::Ok;
  state.counters["matches"] = r.matches;
  state.counters["inliers"] = static_cast<double>(r.inliers.size());
  state.counters["cpu_ms"] = 1e3 * (process_cpu_seconds() - cpu0) / state.iterations();
}

}  // namespace

BENCHMARK(BM_GeometryFeatures)
    ->ArgNames({"threads", "voxel_dmm"})
    ->ArgsProduct({{1, 2}, {30, 40}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_GeometryCoarse)
    ->ArgNames({"threads", "voxel_dmm"})
    ->ArgsProduct({{1, 2}, {30, 40}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_TextureFeatures)
    ->ArgNames({"orb", "threads"})
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_TexturePose)
    ->ArgName("epnp")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
