#pragma once
// Exact closest points on a triangle mesh and signed point-to-mesh distances (Embree 3 point
// queries over the BVH; the closest point of each candidate triangle in double). Used as the
// ground-truth distance of the model experiments and as the deviation of a scan from a mesh
// reference.
//
// Sign: from the angle-weighted pseudo-normal of the closest feature (Baerentzen & Aanaes,
// "Signed distance computation using the angle weighted pseudonormal", IEEE TVCG 2005): the face
// normal inside a face, the sum of the two face normals on an edge, the angle-weighted vertex
// normal at a vertex. That sign is right near edges, corners and thin walls, where the normal of
// the closest face alone is wrong. It needs a closed, consistently oriented (CCW outside) mesh to
// mean "outside"; on open meshes it is the side the faces point to.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "inspect3d/core/mesh.hpp"
#include "inspect3d/sim/raycaster.hpp"

namespace inspect3d::sim {

struct ClosestPoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();                   ///< on the mesh, mm
  double distance = std::numeric_limits<double>::infinity();         ///< unsigned, mm
  double signed_distance = std::numeric_limits<double>::infinity();  ///< > 0 outside
  std::uint32_t triangle = 0xffffffffu;  ///< closest triangle; 0xffffffff = none in range
  [[nodiscard]] bool found() const { return triangle != 0xffffffffu; }
};

class MeshDistance {
 public:
  /// Builds the BVH. Throws InputError for an empty mesh or indices out of range. `mesh` is
  /// copied (vertices kept in double for the exact step).
  explicit MeshDistance(const TriangleMesh& mesh, const RaycasterOptions& options = {});
  ~MeshDistance();
  MeshDistance(const MeshDistance&) = delete;
  MeshDistance& operator=(const MeshDistance&) = delete;

  /// Closest point within `max_distance` mm (infinity = anywhere). Thread-safe.
  [[nodiscard]] ClosestPoint closest(
      const Eigen::Vector3d& p,
      double max_distance = std::numeric_limits<double>::infinity()) const;
  /// How closest_all walks the points. Consecutive queries that are near each other descend the
  /// same BVH nodes, which stay in cache: unordered points sorted along a Z-order curve take
  /// 2-2.6x less time than in random order (docs/benchmarks.md).
  enum class QueryOrder {
    ZOrder,   ///< sorted along a Z-order curve first: for unordered points
    AsGiven,  ///< in the given order: for points that are already coherent (a scan's grid)
  };
  /// closest() for every point, in parallel (oneTBB); non-finite points give not-found results.
  [[nodiscard]] std::vector<ClosestPoint> closest_all(
      std::span<const Eigen::Vector3d> points,
      double max_distance = std::numeric_limits<double>::infinity(),
      QueryOrder order = QueryOrder::ZOrder) const;

  struct Impl;  ///< defined in mesh_distance.cpp

 private:
  std::unique_ptr<Impl> impl_;
};

/// Closest point on triangle (a, b, c) to p (Ericson, "Real-Time Collision Detection", 5.1.5),
/// with the feature it lies on: 0 = face, 1..3 = edge ab, bc, ca, 4..6 = vertex a, b, c.
struct TrianglePoint {
  Eigen::Vector3d point;
  int feature = 0;
};
[[nodiscard]] TrianglePoint closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace inspect3d::sim
