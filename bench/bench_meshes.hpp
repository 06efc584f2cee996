#pragma once
// Reference meshes of the inspection benchmarks (deviation_bench, inspect_view_bench): the end
// cover CAD and the Stanford bunny, refined by midpoint subdivision to the issue's ~500 k
// triangles (the surface is unchanged, the BVH 4x larger per level).
#include <filesystem>
#include <optional>
#include <string>

#include "inspect3d/core/data_dir.hpp"
#include "inspect3d/core/mesh.hpp"
#include "inspect3d/sim/scenes.hpp"

namespace inspect3d::bench {

// Midpoint subdivision: every triangle into 4. Shared edges get one midpoint per triangle side
// (duplicated vertices, bit-identical positions), which changes neither distances nor signs.
inline TriangleMesh subdivided(const TriangleMesh& m) {
  TriangleMesh out;
  out.vertices = m.vertices;
  for (const Eigen::Vector3i& t : m.triangles) {
    const int base = static_cast<int>(out.vertices.size());
    for (int e = 0; e < 3; ++e)
      out.vertices.push_back(0.5f * (m.vertices[t[e]] + m.vertices[t[(e + 1) % 3]]));
    const int ab = base, bc = base + 1, ca = base + 2;
    out.triangles.push_back({t[0], ab, ca});
    out.triangles.push_back({ab, t[1], bc});
    out.triangles.push_back({ca, bc, t[2]});
    out.triangles.push_back({ab, bc, ca});
  }
  return out;
}

inline TriangleMesh subdivided(TriangleMesh m, int levels) {
  for (int k = 0; k < levels; ++k) m = subdivided(m);
  return m;
}

/// The bunny file of the shared data (INSPECT3D_DATA), if configured.
inline std::optional<std::filesystem::path> bunny_path() {
  if (data_dir().empty()) return std::nullopt;
  const std::filesystem::path p = data_dir() / "meshes" / "stanford-bunny.obj";
  if (!std::filesystem::exists(p)) return std::nullopt;
  return p;
}

/// The 40 mm bunny scene (sim::make_bunny_scene), or nullopt without the data.
inline std::optional<sim::Scene> bunny_scene() {
  const auto p = bunny_path();
  if (!p) return std::nullopt;
  sim::BunnyParams bp;
  bp.path = p->string();
  return sim::make_bunny_scene(bp);
}

}  // namespace inspect3d::bench
