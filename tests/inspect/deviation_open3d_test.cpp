// inspect3d's mesh deviation against Open3D 0.16's RaycastingScene on the same inputs (issue 9:
// "deviation equals Open3D's compute_distance within 1 um"). The mesh and the points go to a
// temporary folder, scripts/deviation_open3d_peer.py answers with Open3D's distances, closest
// points and triangle sides, and every point is compared.
//
// Points: a rendered 640x480 view of the part (every 3rd valid point), area-uniform samples moved
// up to 1 mm off the surface on both sides, points around vertices and along triangle edges
// (where the closest feature is an edge or a vertex), and a few points 2-10 mm away.
//
// Tolerance 1 um, the issue's. Open3D works in float32: its inputs are the same floats as ours
// (float vertices, float points), so the differences are its float arithmetic. These parts lie
// within |x| < 32 mm of the origin, where one float step is <= 3.8 nm: on well-shaped triangles a
// closest point with a few dozen rounding errors is off by < 0.1 um (the bunny agrees to 2 nm).
// 1 um is NOT reachable for Open3D on slivers: the end cover's bolt-hole walls are 5.7 mm x
// 0.02 mm triangles (aspect ~300), and Ericson's closest-point step multiplies edge dot products
// whose float rounding grows with the aspect ratio; there Open3D is up to ~1.5 um too far (once
// picking the wrong neighbour). For every point over 1 um the test therefore computes the true
// distance by brute force over all triangles in double and requires: ours equals it (1 nm), Open3D
// is the one that is off (farther than the truth), the true closest triangle is a sliver
// (aspect > 100), and such points stay rare (<= 1 in 10^4).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "../register/icp_fixtures.hpp"
#include "inspect3d/core/ply.hpp"
#include "inspect3d/core/rig.hpp"
#include "inspect3d/inspect/deviation.hpp"
#include "inspect3d/sim/mesh_distance.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect3d/sim/view.hpp"
#include "npy_io.hpp"

namespace inspect3d::inspect {
namespace {

namespace fs = std::filesystem;

constexpr double kToleranceMm = 1e-3;

struct BruteForce {
  double distance = std::numeric_limits<double>::infinity();
  double aspect = 0.0;  ///< longest edge / height onto it, of the closest triangle
};

// Exhaustive closest triangle in double (no BVH, no float culling).
BruteForce brute_force(const TriangleMesh& mesh, const Eigen::Vector3f& pf) {
  BruteForce b;
  const Eigen::Vector3d p = pf.cast<double>();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>(),
                          v1 = mesh.vertices[t[1]].cast<double>(),
                          v2 = mesh.vertices[t[2]].cast<double>();
    const double d = (sim::closest_on_triangle(p, a, v1, v2).point - p).norm();
    if (d >= b.distance) continue;
    b.distance = d;
    const double longest = std::max({(v1 - a).norm(), (v2 - v1).norm(), (a - v2).norm()});
    b.aspect = longest * longest / (v1 - a).cross(v2 - a).norm();  // = longest / (2 area / longest)
  }
  return b;
}

bool open3d_available() {
  return std::system("/usr/bin/python3 -c 'import open3d' > /dev/null 2>&1") == 0;
}

std::vector<Eigen::Vector3f> query_points(const sim::Scene& scene, const TriangleMesh& mesh) {
  std::vector<Eigen::Vector3f> pts;
  sim::ViewParams vp;
  vp.render.rays_per_pixel = 1;
  const PointCloud view = sim::render_view(scene, sim::binned_rig(default_rig(), 2), vp);
  for (size_t i = 0, k = 0; i < view.size(); ++i)
    if (view.is_valid(i) && k++ % 3 == 0)
      pts.push_back((view.origin + view.positions[i].cast<double>()).cast<float>());
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> off(-1.0f, 1.0f), t01(0.0f, 1.0f);
  const PointCloud s = test::sample_mesh(mesh, 20000, 6);
  for (size_t i = 0; i < s.size(); ++i) pts.push_back(s.positions[i] + off(rng) * s.normals[i]);
  std::uniform_int_distribution<size_t> tri(0, mesh.triangles.size() - 1);
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector3i& t = mesh.triangles[tri(rng)];
    const Eigen::Vector3f a = mesh.vertices[t[0]], b = mesh.vertices[t[1]];
    const Eigen::Vector3f jitter(off(rng), off(rng), off(rng));
    pts.push_back(a + 0.5f * jitter);                                   // around a vertex
    pts.push_back(a + t01(rng) * (b - a) + 0.3f * jitter);              // along an edge
    pts.push_back(a + (2.0f + 8.0f * t01(rng)) * jitter.normalized());  // 2-10 mm away
  }
  return pts;
}

struct Comparison {
  size_t points = 0, sign_checked = 0, sign_disagree = 0, over_tolerance = 0;
  size_t open3d_sliver_errors = 0;         ///< Open3D off by > 1 um on a sliver, ours exact
  double max_abs_diff_elsewhere_mm = 0.0;  ///< max difference over all other points
  /// Open3D's compute_signed_distance takes its sign from count_intersections (ray casting),
  /// which Debian's 0.16 build answers with 0, like cast_rays: the peer reports whether it works.
  /// When it does, its sign is compared too; else the side of Open3D's closest face is.
  bool open3d_signed_works = false;
  size_t signed_disagree = 0;
  double max_abs_diff_mm = 0.0;
};

void compare_with_open3d(const std::string& name, const sim::Scene& scene, Comparison& c) {
  ASSERT_TRUE(open3d_available())
      << "python3-open3d is missing for /usr/bin/python3: run scripts/setup.sh (it installs it)";
  const TriangleMesh mesh = scene.merged_mesh();
  const std::vector<Eigen::Vector3f> pts = query_points(scene, mesh);
  const fs::path dir =
      fs::temp_directory_path() / ("inspect3d_dev_o3d_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  write_ply(dir / "mesh.ply", mesh);
  std::vector<float> flat;
  for (const auto& p : pts) flat.insert(flat.end(), {p.x(), p.y(), p.z()});
  test::write_npy_f32(dir / "points.npy", flat, pts.size(), 3);
  const std::string cmd =
      "/usr/bin/python3 " +
      (fs::path(INSPECT3D_SOURCE_DIR) / "scripts/deviation_open3d_peer.py").string() + " --mesh " +
      (dir / "mesh.ply").string() + " --points " + (dir / "points.npy").string() + " --out " +
      (dir / "d.npy").string() + " > " + (dir / "peer.json").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  c.open3d_signed_works =
      nlohmann::json::parse(std::ifstream(dir / "peer.json")).at("signed_distance_works");
  const test::NpyArray o3d = test::read_npy(dir / "d.npy");
  ASSERT_EQ(o3d.rows, pts.size());
  ASSERT_EQ(o3d.cols, 8u);

  PointCloud scan;
  scan.resize(pts.size());
  scan.positions = pts;
  DeviationParams dp;
  dp.max_distance_mm = 100.0;  // every point gets a distance
  dp.scan_sigma_mm = 0.01;
  const DeviationResult ours = compute_deviation(scan, Reference::from_mesh(mesh), dp);
  c.points = pts.size();
  for (size_t i = 0; i < pts.size(); ++i) {
    ASSERT_TRUE(std::isfinite(ours.deviation[i])) << i;
    const double diff = std::abs(std::abs(ours.deviation[i]) - o3d.at(i, 0));
    c.max_abs_diff_mm = std::max(c.max_abs_diff_mm, diff);
    if (diff > kToleranceMm) {
      const BruteForce truth = brute_force(mesh, pts[i]);
      const bool ours_exact = std::abs(std::abs(ours.deviation[i]) - truth.distance) < 1e-6;
      if (ours_exact && o3d.at(i, 0) > truth.distance + kToleranceMm && truth.aspect > 100) {
        ++c.open3d_sliver_errors;
        continue;
      }
      ++c.over_tolerance;
      ADD_FAILURE() << name << " point " << i << " (" << pts[i].transpose() << "): ours "
                    << ours.deviation[i] << " mm, Open3D " << o3d.at(i, 0) << " mm, brute force "
                    << truth.distance << " mm";
    }
    c.max_abs_diff_elsewhere_mm = std::max(c.max_abs_diff_elsewhere_mm, diff);
    // The side is well defined when both find the same closest point inside a face (not on an
    // edge or a vertex, where the face normal alone is not the side) and the point is clearly
    // off the surface: then both signs are sign((p - q) . n) of the same face. 2 um is > 500
    // float steps of these coordinates; uv margin 1e-3 keeps q >= ~1e-3 triangle sizes from
    // its edges.
    const double u = o3d.at(i, 6), v = o3d.at(i, 7);
    const Eigen::Vector3d q(o3d.at(i, 3), o3d.at(i, 4), o3d.at(i, 5));
    const bool interior = u > 1e-3 && v > 1e-3 && u + v < 1.0 - 1e-3;
    if (!interior || o3d.at(i, 0) < 2e-3 || (q - ours.closest[i]).norm() > kToleranceMm) continue;
    ++c.sign_checked;
    if ((ours.deviation[i] > 0) != (o3d.at(i, 2) > 0)) ++c.sign_disagree;
    if (c.open3d_signed_works && (ours.deviation[i] > 0) != (o3d.at(i, 1) > 0)) ++c.signed_disagree;
  }
  if (std::getenv("INSPECT3D_KEEP_PEER_FILES") == nullptr) fs::remove_all(dir);
}

void expect_agreement(const std::string& name, const sim::Scene& scene) {
  Comparison c;
  compare_with_open3d(name, scene, c);
  std::cout << name << ": " << c.points
            << " points, max | |ours| - Open3D | = " << c.max_abs_diff_mm * 1e3 << " um; "
            << c.open3d_sliver_errors
            << " points where Open3D's float step is off by > 1 um on a sliver (ours = brute "
               "force); max over the others "
            << c.max_abs_diff_elsewhere_mm * 1e3 << " um; sign checked on " << c.sign_checked
            << "; Open3D compute_signed_distance "
            << (c.open3d_signed_works ? "works" : "is unsigned here (count_intersections = 0)")
            << "\n";
  EXPECT_EQ(c.over_tolerance, 0u);
  EXPECT_LE(c.open3d_sliver_errors, c.points / 10000);
  EXPECT_EQ(c.sign_disagree, 0u);
  EXPECT_EQ(c.signed_disagree, 0u);
  // The sign check must cover most points, or it would check nothing.
  EXPECT_GT(c.sign_checked, c.points / 2);
}

TEST(DeviationOpen3d, EndCoverDistancesEqualOpen3dWithin1um) {
  expect_agreement("end_cover", sim::make_end_cover_scene({}));
}

TEST(DeviationOpen3d, BunnyDistancesEqualOpen3dWithin1um) {
  const fs::path bunny = fs::path(INSPECT3D_SHARED_DATA) / "meshes" / "stanford-bunny.obj";
  if (!fs::exists(bunny)) GTEST_SKIP() << "stanford-bunny.obj not in " << INSPECT3D_SHARED_DATA;
  sim::BunnyParams bp;
  bp.path = bunny.string();
  expect_agreement("bunny", sim::make_bunny_scene(bp));
}

}  // namespace
}  // namespace inspect3d::inspect
