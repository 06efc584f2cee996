// cloud module speed on a ~300k-point view: normals (organized grid path and kd-tree path),
// voxel down-sampling (centroid and barycentric) and statistical outlier removal.
// Run: build-<you>/bench/cloud_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>

#include "inspect3d/cloud/normals.hpp"
#include "inspect3d/cloud/outliers.hpp"
#include "inspect3d/cloud/voxel.hpp"

namespace {

using inspect3d::PointCloud;
namespace cloud = inspect3d::cloud;

// A 640 x 480 range image (307,200 points) of a 150 mm sphere in front of a plane at 600 mm,
// camera at the origin looking along +z (focal 600 px), as a structured-light view would be.
PointCloud view() {
  constexpr int kW = 640, kH = 480;
  const Eigen::Vector3d centre(0, 0, 450);
  PointCloud c;
  c.resize_organized(kW, kH);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const Eigen::Vector3d ray =
          Eigen::Vector3d((x - 319.5) / 600.0, (y - 239.5) / 600.0, 1.0).normalized();
      const double b = ray.dot(centre), disc = b * b - centre.squaredNorm() + 150.0 * 150.0;
      const double t = disc >= 0.0 ? b - std::sqrt(disc) : 600.0 / ray.z();
      const size_t i = static_cast<size_t>(y) * kW + x;
      c.positions[i] = (t * ray).cast<float>();
      c.valid[i] = 1;
    }
  }
  return c;
}

const PointCloud& shared_view() {
  static const PointCloud v = view();
  return v;
}

void BM_NormalsGrid(benchmark::State& state) {
  PointCloud c = shared_view();
  for (auto _ : state) cloud::estimate_normals(c, {});
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(c.size()));
}
BENCHMARK(BM_NormalsGrid)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_NormalsKnn16(benchmark::State& state) {
  PointCloud c = shared_view();
  cloud::NormalParams p;
  p.use_grid = false;
  for (auto _ : state) cloud::estimate_normals(c, p);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(c.size()));
}
BENCHMARK(BM_NormalsKnn16)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Voxel(benchmark::State& state) {
  const PointCloud& c = shared_view();
  const cloud::VoxelParams p{
      .voxel_mm = 2.0,
      .mode = state.range(0) ? cloud::VoxelMode::kBarycentric : cloud::VoxelMode::kCentroid};
  size_t out = 0;
  for (auto _ : state) out = cloud::voxel_downsample(c, p).cloud.size();
  state.counters["voxels"] = static_cast<double>(out);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(c.size()));
}
BENCHMARK(BM_Voxel)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StatisticalOutliers(benchmark::State& state) {
  const PointCloud& c = shared_view();
  for (auto _ : state) benchmark::DoNotOptimize(cloud::statistical_outlier_removal(c, {}));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(c.size()));
}
BENCHMARK(BM_StatisticalOutliers)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
