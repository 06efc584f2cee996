// Point-to-mesh deviation against Open3D 0.16's RaycastingScene.compute_distance on the same
// inputs (issue 9: "speed >= 5x Open3D in the same run"; Open3D took 0.15 s for 174 k points
// onto 500 k triangles on the machine).
//
// Meshes: the end cover CAD (33.7 k triangles) subdivided twice = 539 k triangles, CAD-like with
// long slivers on the hole walls; with INSPECT3D_DATA the 40 mm bunny subdivided once (278 k)
// and twice (1.1 M). Points: 174 k and 300 k area-uniform samples of the surface moved along the
// normal by N(0, 50 um) (both sides; random order, the hard case for caches), and a rendered
// 640x480 view of the part (grid order, as a scanner delivers it).
//
//   build-<you>/bench/deviation_bench [--deviation_write=DIR] [benchmark flags]
// --deviation_write=DIR writes every mesh (PLY) and point set (N x 3 float32 .npy) and
// manifest.json for scripts/bench_deviation.py, which runs this program and Open3D
// (scripts/deviation_open3d_peer.py --bench) on them and prints the ratios.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>

#include "../tests/inspect/npy_io.hpp"
#include "../tests/register/icp_fixtures.hpp"
#include "bench_main.hpp"
#include "bench_meshes.hpp"
#include "inspect3d/core/ply.hpp"
#include "inspect3d/core/rig.hpp"
#include "inspect3d/inspect/deviation.hpp"
#include "inspect3d/sim/mesh_distance.hpp"
#include "inspect3d/sim/view.hpp"

namespace {

using namespace inspect3d;

struct MeshCase {
  std::string name;
  TriangleMesh mesh;
  std::vector<PointCloud> sets;  ///< surface_174k, surface_300k, view
  inspect::Reference ref;
};

const char* const kSetNames[] = {"surface_174k", "surface_300k", "view_640x480"};

PointCloud near_surface(const TriangleMesh& mesh, size_t n, std::uint32_t seed) {
  PointCloud c = test::sample_mesh(mesh, n, seed);
  std::mt19937 rng(seed + 100);
  std::normal_distribution<float> noise(0.0f, 0.05f);
  for (size_t i = 0; i < n; ++i) c.positions[i] += noise(rng) * c.normals[i];
  c.normals.clear();
  c.add_scalar("uncertainty", 0.05f);
  return c;
}

PointCloud view_points(const sim::Scene& scene) {
  sim::ViewParams vp;
  vp.render.rays_per_pixel = 1;
  const PointCloud v = sim::render_view(scene, sim::binned_rig(default_rig(), 2), vp);
  PointCloud out = v.valid_points();
  // Absolute float coordinates, so the .npy holds exactly what is measured.
  for (auto& p : out.positions) p = (out.origin + p.cast<double>()).cast<float>();
  out.origin.setZero();
  return out;
}

std::unique_ptr<MeshCase> make_case(int which) {
  auto c = std::make_unique<MeshCase>();
  std::optional<sim::Scene> scene;
  if (which == 0) {
    scene = sim::make_end_cover_scene({});
  } else {
    scene = bench::bunny_scene();
    if (!scene) return nullptr;
  }
  const TriangleMesh base = scene->merged_mesh();
  c->mesh = bench::subdivided(base, which == 1 ? 1 : 2);
  c->name = std::string(which == 0 ? "end_cover_" : "bunny_") +
            std::to_string((c->mesh.triangles.size() + 500) / 1000) + "k";
  c->sets.push_back(near_surface(base, 174'000, 11));
  c->sets.push_back(near_surface(base, 300'000, 12));
  c->sets.push_back(view_points(*scene));
  c->ref = inspect::Reference::from_mesh(c->mesh);
  return c;
}

const MeshCase* mesh_case(int which) {
  static std::map<int, std::unique_ptr<MeshCase>> cache;
  auto it = cache.find(which);
  if (it == cache.end()) it = cache.emplace(which, make_case(which)).first;
  return it->second.get();
}

const MeshCase* case_or_skip(benchmark::State& state) {
  const MeshCase* c = mesh_case(static_cast<int>(state.range(0)));
  if (c == nullptr) state.SkipWithError("the bunny needs INSPECT3D_DATA");
  return c;
}

void label(benchmark::State& state, const MeshCase& c, const PointCloud& pts) {
  state.SetLabel(c.name + "/" + kSetNames[state.range(1)]);
  state.counters["points"] = static_cast<double>(pts.size());
  state.counters["triangles"] = static_cast<double>(c.mesh.triangles.size());
}

// The product path: signed deviation + sigma + closest point + the output cloud, 2 mm cut-off.
void BM_Deviation(benchmark::State& state) {
  const MeshCase* c = case_or_skip(state);
  if (c == nullptr) return;
  const PointCloud& pts = c->sets[static_cast<size_t>(state.range(1))];
  size_t matched = 0;
  for (auto _ : state) matched = inspect::compute_deviation(pts, c->ref).matched;
  label(state, *c, pts);
  state.counters["matched"] = static_cast<double>(matched);
}

// Closest point + signed distance only, unbounded search: what compute_distance answers. In the
// points' own order (AsGiven), and as the library does it for unordered clouds (sorted along a
// Z-order curve first, sort included).
void closest_points(benchmark::State& state, sim::MeshDistance::QueryOrder order) {
  const MeshCase* c = case_or_skip(state);
  if (c == nullptr) return;
  const PointCloud& pts = c->sets[static_cast<size_t>(state.range(1))];
  std::vector<Eigen::Vector3d> q(pts.size());
  for (size_t i = 0; i < q.size(); ++i) q[i] = pts.origin + pts.positions[i].cast<double>();
  const double inf = std::numeric_limits<double>::infinity();
  for (auto _ : state) benchmark::DoNotOptimize(c->ref.mesh()->closest_all(q, inf, order));
  label(state, *c, pts);
}
void BM_ClosestPoints(benchmark::State& state) {
  closest_points(state, sim::MeshDistance::QueryOrder::AsGiven);
}
void BM_ClosestPointsZOrder(benchmark::State& state) {
  closest_points(state, sim::MeshDistance::QueryOrder::ZOrder);
}

void BM_BuildReference(benchmark::State& state) {
  const MeshCase* c = case_or_skip(state);
  if (c == nullptr) return;
  for (auto _ : state) benchmark::DoNotOptimize(inspect::Reference::from_mesh(c->mesh));
  state.SetLabel(c->name);
}

void write_inputs(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  nlohmann::json cases = nlohmann::json::array();
  for (int m = 0; m < 3; ++m) {
    const MeshCase* c = mesh_case(m);
    if (c == nullptr) continue;
    write_ply(dir / (c->name + ".ply"), c->mesh);
    for (size_t s = 0; s < c->sets.size(); ++s) {
      std::vector<float> flat;
      for (const auto& p : c->sets[s].positions) flat.insert(flat.end(), {p.x(), p.y(), p.z()});
      const std::string file = c->name + "_" + kSetNames[s] + ".npy";
      test::write_npy_f32(dir / file, flat, c->sets[s].size(), 3);
      cases.push_back({{"mesh", m},
                       {"set", s},
                       {"label", c->name + "/" + kSetNames[s]},
                       {"mesh_file", c->name + ".ply"},
                       {"points_file", file},
                       {"points", c->sets[s].size()},
                       {"triangles", c->mesh.triangles.size()}});
    }
  }
  std::ofstream(dir / "manifest.json") << cases.dump(1) << "\n";
  std::cout << "wrote " << cases.size() << " cases to " << dir << "\n";
}

}  // namespace

BENCHMARK(BM_Deviation)
    ->ArgsProduct({{0, 1, 2}, {0, 1, 2}})
    ->ArgNames({"mesh", "points"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_ClosestPoints)
    ->ArgsProduct({{0, 1, 2}, {0, 1, 2}})
    ->ArgNames({"mesh", "points"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_ClosestPointsZOrder)
    ->ArgsProduct({{0, 1, 2}, {0, 1, 2}})
    ->ArgNames({"mesh", "points"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_BuildReference)
    ->DenseRange(0, 2)
    ->ArgName("mesh")
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(2);

int main(int argc, char** argv) {
  return inspect3d::bench::main_with_inputs(argc, argv, "deviation_write", write_inputs);
}
