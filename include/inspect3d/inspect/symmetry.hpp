#pragma once
// Finding the rotational symmetries of a CAD reference, so that aligning a view of a symmetric
// part is not called ambiguous when its twins are all the same answer (register/symmetry.hpp).
//
// Search: a rotation symmetry of a solid is a rotation about an axis through the centroid, and
// its axis is a principal axis of the surface's second moment (an n-fold axis with n >= 3 is the
// one with the distinct moment; a 2-fold axis is one of the three). For each principal axis and
// each angle 2 pi k / n (n = 2..max_order, k prime to n) the surface samples are rotated and
// their exact distances to the mesh taken (Embree): the rotation is a symmetry when the area of
// samples farther than tolerance_mm is at most max_mismatch_area_mm2. Two generic angles
// (1 rad and sqrt(2) rad) passing means a solid of revolution. Not found: symmetry axes that are
// not principal axes, e.g. the 2-fold flips of a part with a 4-fold axis (conservative: such
// twins stay Ambiguous), and mirror symmetries (a hand-held part cannot be mirrored). An
// asymmetric feature also moves the centroid and axes that are tested: one that moves them by
// more than tolerance_mm breaks the symmetry whatever its area (conservative too).
#include <cstddef>
#include <cstdint>

#include "inspect3d/core/mesh.hpp"
#include "inspect3d/register/symmetry.hpp"
#include "inspect3d/sim/mesh_distance.hpp"

namespace inspect3d::inspect {

struct SymmetrySearchParams {
  bool enabled = true;  ///< false: the reference is treated as having no symmetry
  int max_order = 12;   ///< n-fold rotations tested for n = 2..max_order
  /// A rotated surface point lying within this distance of the surface matches, mm: well above
  /// a CAD tessellation's error (a 1.7 mm hole in 64 segments: 2 um), well below a defect.
  double tolerance_mm = 0.01;
  /// Surface area that may break the symmetry, mm^2. Features smaller than the smallest defect
  /// reported (inspect passes DefectParams::min_area_mm2) cannot change a verdict under a twin.
  double max_mismatch_area_mm2 = 1.0;
  /// A near-revolution axis (reg::SymmetryGroup::near_revolution_axis): a principal axis about
  /// which the two generic turns leave at most this fraction of the area farther than
  /// near_tolerance_mm from the surface. The end cover's bolt holes: ~0.1.
  double near_max_mismatch_fraction = 0.25;
  double near_tolerance_mm = 0.05;
  std::size_t samples = 20000;  ///< area-uniform surface samples tested (deterministic)
  std::uint64_t seed = 1;
};

/// The rotations that map `mesh` onto itself (`distance` is a MeshDistance over the same mesh).
/// An empty group when params.enabled is false or none is found.
[[nodiscard]] reg::SymmetryGroup find_reference_symmetry(const TriangleMesh& mesh,
                                                         const sim::MeshDistance& distance,
                                                         const SymmetrySearchParams& params = {});

}  // namespace inspect3d::inspect
