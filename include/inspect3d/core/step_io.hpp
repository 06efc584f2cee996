#pragma once
// STEP CAD files (ISO 10303-21) read with OpenCASCADE 7.6 and tessellated into a TriangleMesh,
// so a CAD model can be an inspection reference (issue 9). The result carries the tolerances and
// the chordal error that was measured on the tessellation, so a report can state them.
//
// Pipeline: STEPControl_Reader (all roots, lengths converted to mm whatever unit the file
// declares) -> BRepMesh_IncrementalMesh -> every face's Poly_Triangulation with its location
// applied and its orientation respected (TopAbs_REVERSED, or a mirroring location, flips the
// winding), so triangles are CCW seen from outside as sim::MeshDistance's sign needs. Nodes at the
// same position (the shared edges of neighbouring faces, seams, poles) are merged, so a closed
// solid whose faces share their edges gives a closed mesh; triangles that merging makes
// degenerate are dropped.
//
// OpenCASCADE's data exchange keeps process-wide state (Interface_Static parameters, the default
// Message_Messenger). read_step serializes its calls on one mutex and, while it reads, replaces
// the default messenger's printers by one that collects the messages (so nothing is printed; the
// first failure goes into the InputError). Other OpenCASCADE users in the same process should not
// read or write STEP concurrently.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "inspect3d/core/mesh.hpp"

namespace inspect3d {

struct StepParams {
  /// Largest distance allowed between the triangles and the CAD surface, mm (BRepMesh's linear
  /// deflection). The tessellation's own error adds to every deviation measured against it (on a
  /// convex face the mesh lies inside the surface by up to this much), so it should be at most
  /// 1/10 of the smallest tolerance inspected: 0.01 mm suits profile tolerances of 0.1 mm and
  /// more; deviation studies at a few um need 0.001 mm. Plane faces cost 2 triangles whatever
  /// the value; a curved face of area A and radius R needs at least A / (2.6 R s) triangles for a
  /// tolerance s (equilateral triangles whose centroid sagitta L^2 / (6 R) is s), so the count
  /// grows as 1 / s. Measured (sphere r = 10 mm, angular 0.1, after refinement): 22.8 k triangles
  /// at 0.01 mm (1.3 s), 233 k at 0.001 mm (43 s), ~5x the bound, on a busy 2-core machine.
  double chordal_tolerance_mm = 0.01;
  /// Largest angle between the normals of neighbouring triangles, rad (BRepMesh's angular
  /// deflection). 0.1 rad (5.7 deg) gives small fillets and holes, where the chordal tolerance
  /// alone allows very few segments, enough triangles for their normals. BRepMesh keeps circle
  /// segments to about half of it, so it binds before 0.01 mm on radii below ~30 mm
  /// (r (1 - cos 0.025) = 0.01 mm): a cylinder of r = 10 mm measures 0.003 mm.
  double angular_tolerance_rad = 0.1;
  /// OpenCASCADE's relative mode: chordal_tolerance_mm is then a fraction of each edge's and
  /// face's size, not mm. No refinement happens in this mode (there is no mm goal to meet).
  bool relative = false;
  /// When the measured chordal error exceeds chordal_tolerance_mm (BRepMesh does not guarantee
  /// it: on a sphere it is ~2x the requested deflection), the shape is meshed again with the
  /// deflection scaled by 0.9 tolerance / error (at least 0.25), at most this many times
  /// (0 = never), stopping when the error no longer falls. The spheres of the tests need one.
  int max_refinements = 3;
  /// Mesh faces on OpenCASCADE's thread pool (OSD_ThreadPool, one thread per core); false =
  /// the calling thread only. The result is the same either way.
  bool parallel = true;
};

struct StepMesh {
  /// mm, CCW seen from outside, shared nodes merged.
  TriangleMesh mesh;
  /// The parameters used (copied from StepParams, so a report can state them).
  double chordal_tolerance_mm = 0;
  double angular_tolerance_rad = 0;
  bool relative = false;
  /// The linear deflection finally given to BRepMesh: chordal_tolerance_mm, or less after
  /// refinements.
  double meshing_deflection_mm = 0;
  int refinements = 0;
  /// Largest distance from the tessellation to the CAD surface, mm, measured at every triangle's
  /// centroid and edge midpoints: the distance to the surface point at the same (u, v), or a
  /// closer one found by a local projection (Extrema_GenLocateExtPS) from there. An upper bound
  /// of the true distance at those points; the error between them is smaller on faces of
  /// bounded curvature. Plane faces measure 0.
  double max_chordal_error_mm = 0;
  /// Largest Poly_Triangulation::Deflection() that BRepMesh recorded (its own estimate; for
  /// some surface types just the requested value).
  double occt_deflection_mm = 0;
  /// Faces and solids in the transferred shape (a face counted once per occurrence).
  size_t faces = 0;
  size_t solids = 0;
  /// Faces BRepMesh produced no triangles for (missing from `mesh`; a report should say so).
  size_t untriangulated_faces = 0;
  /// BRepMesh_IncrementalMesh::GetStatusFlags() of the last meshing (IMeshData_Status bits;
  /// 0 = no problem).
  int mesher_status = 0;
  /// Length units the file declares (e.g. "millimetre", "metre", "inch"); all converted to mm.
  std::vector<std::string> file_length_units;
};

/// Reads every root of a STEP file and tessellates it. Throws InputError naming the file for a
/// missing or unreadable file, a file OpenCASCADE cannot parse or transfer, one with no faces, a
/// tessellation with no triangles, and non-finite or non-positive tolerances.
[[nodiscard]] StepMesh read_step(const std::filesystem::path& path, const StepParams& params = {});

}  // namespace inspect3d
