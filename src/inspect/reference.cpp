#include "inspect3d/inspect/reference.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <random>

#include "inspect3d/cloud/normals.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/mesh_io.hpp"
#include "inspect3d/core/pcd.hpp"
#include "inspect3d/core/ply.hpp"
#include "inspect3d/core/step_io.hpp"
#include "pipeline_internal.hpp"

namespace inspect3d::inspect {

namespace {

namespace fs = std::filesystem;

std::string lower_extension(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

void check_params(const ReferenceParams& p) {
  if (!(std::isfinite(p.fit_spacing_mm) && p.fit_spacing_mm > 0))
    throw InputError("reference: fit spacing must be finite and > 0 mm");
  if (!(std::isfinite(p.scale) && p.scale > 0))
    throw InputError("reference: scale must be finite and > 0");
  if (!(std::isfinite(p.scanned_reference_sigma_mm) && p.scanned_reference_sigma_mm >= 0))
    throw InputError("reference: reference sigma must be finite and >= 0 mm");
}

// Fixture regions are removed from the cloud ICP fits to, so the fit ignores them.
void remove_excluded(PointCloud& cloud, const std::vector<Eigen::AlignedBox3d>& boxes) {
  if (boxes.empty()) return;
  if (cloud.valid.empty()) cloud.valid.assign(cloud.size(), 1);
  for (size_t i = 0; i < cloud.size(); ++i)
    if (detail::excluded(boxes, cloud.origin + cloud.positions[i].cast<double>()))
      cloud.valid[i] = 0;
  cloud = cloud.valid_points();
  if (cloud.empty()) throw InputError("reference: the exclusion regions cover the whole reference");
}

void scale_mesh(TriangleMesh& mesh, double s) {
  if (s == 1.0) return;
  for (auto& v : mesh.vertices) v *= static_cast<float>(s);
}

InspectionReference load_cloud_reference(const fs::path& path, PointCloud cloud,
                                         const ReferenceParams& params) {
  if (params.scale != 1.0) {
    cloud.origin *= params.scale;
    for (auto& p : cloud.positions) p *= static_cast<float>(params.scale);
  }
  cloud = cloud.valid_points();
  size_t finite = 0;
  for (const auto& p : cloud.positions) finite += p.allFinite() ? 1 : 0;
  if (finite < 3)
    throw InputError(path.string() + ": reference cloud has fewer than 3 finite points");
  if (!cloud.has_normals()) {
    cloud::NormalParams np;
    cloud::estimate_normals(cloud, np);
    // A dense reference cloud of a closed part: orient its normals outwards from its centre (the
    // deviation's sign needs outward normals; a sensor viewpoint is unknown here).
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : cloud.positions) c += p.cast<double>();
    c /= static_cast<double>(cloud.size());
    for (size_t i = 0; i < cloud.size(); ++i)
      if (cloud.normals[i].cast<double>().dot(cloud.positions[i].cast<double>() - c) < 0)
        cloud.normals[i] = -cloud.normals[i];
  }
  InspectionReference ref;
  ref.kind = "cloud";
  ref.source = path.string();
  ref.fit_cloud = std::move(cloud);
  ref.reference_sigma_mm = params.scanned_reference_sigma_mm;
  ref.exclusions = params.exclusions;
  remove_excluded(ref.fit_cloud, ref.exclusions);
  return ref;
}

}  // namespace

PointCloud sample_mesh_surface(const TriangleMesh& mesh, double spacing_mm, std::uint64_t seed) {
  if (mesh.empty()) throw InputError("sample_mesh_surface: the mesh has no triangles");
  if (!(std::isfinite(spacing_mm) && spacing_mm > 0))
    throw InputError("sample_mesh_surface: spacing must be finite and > 0 mm");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  PointCloud out;
  const double per_mm2 = 1.0 / (spacing_mm * spacing_mm);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[static_cast<size_t>(t[0])].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[static_cast<size_t>(t[1])].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[static_cast<size_t>(t[2])].cast<double>();
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    const double area = 0.5 * cross.norm();
    if (!(area > 0)) continue;
    // Expected count area/spacing^2, its fraction drawn: unbiased area density on tiny faces.
    const double expected = area * per_mm2;
    const int n = static_cast<int>(expected) + (u01(rng) < expected - std::floor(expected) ? 1 : 0);
    const Eigen::Vector3f normal = cross.normalized().cast<float>();
    for (int k = 0; k < n; ++k) {
      double r1 = u01(rng), r2 = u01(rng);
      if (r1 + r2 > 1) r1 = 1 - r1, r2 = 1 - r2;
      out.positions.push_back((a + r1 * (b - a) + r2 * (c - a)).cast<float>());
      out.normals.push_back(normal);
    }
  }
  out.width = static_cast<int>(out.positions.size());
  out.height = 1;
  if (out.empty()) throw InputError("sample_mesh_surface: the mesh has no area at this spacing");
  return out;
}

InspectionReference reference_from_mesh(const TriangleMesh& mesh, const ReferenceParams& params) {
  check_params(params);
  InspectionReference ref;
  ref.kind = "mesh";
  ref.mesh = mesh;
  scale_mesh(*ref.mesh, params.scale);
  // A part in mm spans many fit spacings; one this small was given in other units (metres).
  const double span = ref.mesh->bounds().diagonal().norm();
  if (!(span > 20.0 * params.fit_spacing_mm))
    throw InputError("the reference mesh spans only " + std::to_string(span) +
                     " mm: different units? (--reference-scale 1000 for a mesh in metres)");
  ref.fit_cloud = sample_mesh_surface(*ref.mesh, params.fit_spacing_mm, params.seed);
  ref.exclusions = params.exclusions;
  ref.part_frame = true;
  remove_excluded(ref.fit_cloud, ref.exclusions);
  return ref;
}

InspectionReference reference_from_library(reg::StandardLibrary library,
                                           const ReferenceParams& params) {
  check_params(params);
  InspectionReference ref;
  ref.kind = "library";
  if (library.model.empty()) throw InputError("reference: the library has no model");
  ref.fit_cloud = library.model.valid_points();
  if (!ref.fit_cloud.has_normals()) {
    cloud::estimate_normals(ref.fit_cloud, cloud::NormalParams{});
  }
  if (library.reference_mesh) {
    ref.mesh = *library.reference_mesh;  // built from CAD: the model frame is the mesh's
    ref.part_frame = true;
  } else {
    ref.reference_sigma_mm = params.scanned_reference_sigma_mm;
  }
  ref.exclusions = params.exclusions;
  remove_excluded(ref.fit_cloud, ref.exclusions);
  ref.library = std::move(library);
  return ref;
}

InspectionReference load_reference(const fs::path& path, const ReferenceParams& params) {
  check_params(params);
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path.string() + ": reference not found");
  if (fs::is_directory(path, ec)) {
    if (!fs::exists(path / "library.json", ec))
      throw InputError(path.string() +
                       ": a directory reference must be a standard library (no library.json)");
    if (params.scale != 1.0)
      throw InputError(path.string() + ": --scale does not apply to a library (it is in mm)");
    InspectionReference ref = reference_from_library(reg::read_library(path), params);
    ref.source = path.string();
    return ref;
  }
  const std::string ext = lower_extension(path);
  if (ext == ".step" || ext == ".stp") {
    if (params.scale != 1.0)
      throw InputError(path.string() + ": --reference-scale does not apply to STEP (read in mm)");
    StepParams sp;
    sp.chordal_tolerance_mm = params.step_chordal_mm;
    const StepMesh step = read_step(path, sp);
    if (step.untriangulated_faces > 0)
      throw InputError(path.string() + ": " + std::to_string(step.untriangulated_faces) +
                       " face(s) could not be tessellated; the reference would have holes");
    InspectionReference ref = reference_from_mesh(step.mesh, params);
    ref.kind = "step";
    ref.source = path.string();
    ref.chordal_tolerance_mm = step.chordal_tolerance_mm;
    return ref;
  }
  if (ext == ".stl" || ext == ".obj") {
    InspectionReference ref = reference_from_mesh(read_mesh(path), params);
    ref.source = path.string();
    return ref;
  }
  if (ext == ".pcd") return load_cloud_reference(path, read_pcd(path), params);
  if (ext == ".ply") {
    PlyContents ply = read_ply(path);
    if (ply.triangles.empty()) return load_cloud_reference(path, std::move(ply.cloud), params);
    TriangleMesh mesh;
    mesh.vertices.reserve(ply.cloud.size());
    for (const auto& p : ply.cloud.positions)
      mesh.vertices.push_back((ply.cloud.origin + p.cast<double>()).cast<float>());
    mesh.triangles = std::move(ply.triangles);
    InspectionReference ref = reference_from_mesh(mesh, params);
    ref.source = path.string();
    return ref;
  }
  throw InputError(path.string() + ": unknown reference type '" + ext +
                   "' (a mesh .stl/.obj/.ply, a STEP .step/.stp, a cloud .ply/.pcd, or a library "
                   "directory)");
}

}  // namespace inspect3d::inspect
