// Point-to-plane ICP of a 300 k-point view onto a 1 M-point model (issue 8, "Speed").
//
// Model: the Stanford bunny scaled to ~39 mm (INSPECT3D_DATA set) or, without the data, a
// 40 x 40 mm bumpy surface; 1 M area-weighted samples with face normals. View: 300 k independent
// samples of the part of the surface facing +z, 30 um noise, moved by a known 0.8 deg / 0.5 mm.
//
//   build-<you>/bench/icp_bench [--icp_write=DIR] [benchmark flags]
// --icp_write=DIR writes model.ply, view.ply and truth.txt (target_from_source, 4x4) for
// scripts/icp_open3d_peer.py, which runs Open3D on the same inputs.
#include <benchmark/benchmark.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "../tests/register/icp_fixtures.hpp"
#include "bench_main.hpp"
#include "inspect3d/core/data_dir.hpp"
#include "inspect3d/core/mesh_io.hpp"
#include "inspect3d/core/ply.hpp"
#include "inspect3d/register/icp.hpp"

namespace {

using namespace inspect3d;

constexpr size_t kModelPoints = 1'000'000;
constexpr size_t kViewPoints = 300'000;

struct Inputs {
  PointCloud model;
  PointCloud view;  ///< in its own frame: model = truth * view
  Eigen::Isometry3d truth;
  std::string shape;
};

// The bunny when the data folder is configured, else a synthetic bumpy square.
TriangleMesh part_mesh(std::string& shape) {
  if (!data_dir().empty() && std::filesystem::exists(data_dir() / "meshes/stanford-bunny.obj")) {
    TriangleMesh mesh = read_mesh(data_dir() / "meshes/stanford-bunny.obj");
    Eigen::Isometry3d scale = Eigen::Isometry3d::Identity();
    scale.linear() *= 250.0;
    mesh.transform(scale);
    shape = "bunny_39mm";
    return mesh;
  }
  TriangleMesh mesh;
  const int n = 400;
  for (int y = 0; y <= n; ++y) {
    for (int x = 0; x <= n; ++x) {
      const double u = -20 + 40.0 * x / n, v = -20 + 40.0 * y / n;
      mesh.vertices.emplace_back(u, v, test::bump_height(u, v));
    }
  }
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const int i = y * (n + 1) + x;
      mesh.triangles.emplace_back(i, i + 1, i + n + 2);
      mesh.triangles.emplace_back(i, i + n + 2, i + n + 1);
    }
  }
  shape = "bumpy_40mm";
  return mesh;
}

const Inputs& inputs() {
  static const Inputs in = [] {
    Inputs r;
    const TriangleMesh mesh = part_mesh(r.shape);
    r.model = test::sample_mesh(mesh, kModelPoints, 1);
    const PointCloud all = test::sample_mesh(mesh, kViewPoints * 3, 2);
    for (size_t i = 0; i < all.size() && r.view.size() < kViewPoints; ++i) {
      if (all.normals[i].z() > 0.2f) r.view.positions.push_back(all.positions[i]);
    }
    r.view.width = static_cast<int>(r.view.size());
    test::add_noise(r.view, 0.03, 3);
    r.truth = test::make_pose({1, 2, -0.5}, 0.8, {0.4, -0.3, 0.2});
    r.view = test::transformed(r.view, r.truth.inverse());
    return r;
  }();
  return in;
}

const reg::IcpTarget& prepared() {
  static const reg::IcpTarget t(inputs().model, 16, true);  // with the neighbour graph
  return t;
}

void BM_PrepareTarget(benchmark::State& state) {
  const PointCloud& model = inputs().model;
  for (auto _ : state) {
    reg::IcpTarget t(model, 16, state.range(0) != 0);
    benchmark::DoNotOptimize(t.size());
  }
  state.SetLabel(inputs().shape + ", 1M points with normals: centring + kd-tree" +
                 (state.range(0) ? " + neighbour graph" : ""));
}

// range(0): source points used (0 = all 300 k); range(1): method; range(2): graph walk.
void BM_Icp(benchmark::State& state) {
  const auto& in = inputs();
  reg::IcpParams p;
  p.max_source_points = static_cast<size_t>(state.range(0));
  p.method = static_cast<reg::IcpMethod>(state.range(1));
  p.graph_correspondences = state.range(2) != 0;
  reg::RegistrationResult r;
  for (auto _ : state) {
    r = reg::icp(in.view, prepared(), Eigen::Isometry3d::Identity(), p);
    benchmark::DoNotOptimize(r.target_from_source);
  }
  const auto e = test::pose_error(in.truth, r.target_from_source);
  state.counters["iterations"] = r.iterations;
  state.counters["ms_per_iteration"] =
      1e3 * r.seconds / std::max(1, r.iterations + 1);  // + the assessment pass
  state.counters["rot_err_mdeg"] = e.rotation_rad * 180e3 / M_PI;
  state.counters["trans_err_um"] = e.translation_mm * 1e3;
  state.counters["fitness"] = r.fitness;
  state.SetLabel(in.shape + " " + reg::to_string(p.method) +
                 (p.graph_correspondences ? " graph" : "") + " " + reg::to_string(r.status));
}

void write_inputs(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  write_ply(dir / "model.ply", inputs().model);
  write_ply(dir / "view.ply", inputs().view);
  std::ofstream t(dir / "truth.txt");
  t.precision(17);
  t << inputs().truth.matrix() << "\n";
  std::cout << "wrote " << inputs().shape << " model.ply, view.ply, truth.txt to " << dir << "\n";
}

}  // namespace

constexpr int kPlane = static_cast<int>(inspect3d::reg::IcpMethod::PointToPlane);
constexpr int kGicp = static_cast<int>(inspect3d::reg::IcpMethod::Gicp);

BENCHMARK(BM_PrepareTarget)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("graph")
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK(BM_Icp)
    ->ArgsProduct({{0, 20000, 5000, 2000}, {kPlane}, {0, 1}})
    ->Args({20000, kGicp, 0})
    ->Args({20000, kGicp, 1})
    ->ArgNames({"source_points", "method", "graph"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()  // CPU of all threads: the 2 cores are shared, wall time is noisy
    ->UseRealTime()
    ->MinTime(1.0)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

int main(int argc, char** argv) {
  return inspect3d::bench::main_with_inputs(argc, argv, "icp_write", write_inputs);
}
