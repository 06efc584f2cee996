#pragma once
// Loading what a scan is inspected against (issue 9, deliverable 1): a mesh (STL/OBJ/PLY with
// faces), a STEP file (tessellated with OpenCASCADE), a dense cloud (PLY without faces, PCD), or
// a standard library directory (library.json). Every kind becomes one InspectionReference.
#include <cstdint>
#include <filesystem>

#include "inspect3d/inspect/pipeline.hpp"

namespace inspect3d::inspect {

struct ReferenceParams {
  /// Spacing of the area-uniform sample of a mesh that ICP fits to, mm. 0.25 mm keeps ~16
  /// points per mm^2: planes fitted through them are good to well under a micrometre.
  double fit_spacing_mm = 0.25;
  std::uint64_t seed = 1;         ///< of the surface sample (deterministic)
  double scale = 1.0;             ///< multiplies mesh/cloud coordinates (1000: a file in metres)
  double step_chordal_mm = 0.01;  ///< STEP tessellation: max chord-to-surface distance
  /// 1-sigma of a scanned reference (cloud or library from a scan), mm; CAD is exact (0).
  double scanned_reference_sigma_mm = 0.0;
  std::vector<Eigen::AlignedBox3d> exclusions;  ///< fixtures: left out of fit and deviation
};

/// Loads `path`. Throws InputError naming the path for a missing/unreadable file, an unknown
/// extension, a mesh without triangles, a cloud without a finite point, a non-positive scale.
[[nodiscard]] InspectionReference load_reference(const std::filesystem::path& path,
                                                 const ReferenceParams& params = {});

/// A reference from a mesh already in memory (kind "mesh", part frame = the mesh's frame).
[[nodiscard]] InspectionReference reference_from_mesh(const TriangleMesh& mesh,
                                                      const ReferenceParams& params = {});

/// A reference from a standard library (its CAD mesh when it was built from one).
[[nodiscard]] InspectionReference reference_from_library(reg::StandardLibrary library,
                                                         const ReferenceParams& params = {});

/// Area-uniform random sample of the mesh surface, ~1 point per spacing^2, with face normals.
/// Deterministic given the seed. Throws InputError for an empty mesh or spacing <= 0.
[[nodiscard]] PointCloud sample_mesh_surface(const TriangleMesh& mesh, double spacing_mm,
                                             std::uint64_t seed = 1);

}  // namespace inspect3d::inspect
