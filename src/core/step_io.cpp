#include "inspect3d/core/step_io.hpp"

#include <BRepAdaptor_Surface.hxx>
#include <BRepMesh_IncrementalMesh.hxx>
#include <BRepTools.hxx>
#include <BRep_Tool.hxx>
#include <Extrema_ExtPS.hxx>
#include <Extrema_GenLocateExtPS.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_Printer.hxx>
#include <Poly_Triangulation.hxx>
#include <Precision.hxx>
#include <STEPControl_Reader.hxx>
#include <Standard_Failure.hxx>
#include <TColStd_SequenceOfAsciiString.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Face.hxx>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <mutex>

#include "core/io_detail.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/format.hpp"

namespace inspect3d {

namespace fs = std::filesystem;

namespace {

// OpenCASCADE's data exchange keeps its parameters and messenger process-wide (step_io.hpp).
std::mutex occt_mutex;

/// Collects OpenCASCADE's messages instead of printing them; keeps the first failure.
class MessageCollector : public Message_Printer {
 public:
  [[nodiscard]] const std::string& first_failure() const { return first_failure_; }

 protected:
  void send(const TCollection_AsciiString& text, const Message_Gravity gravity) const override {
    if (gravity < Message_Fail || !first_failure_.empty()) return;
    // Without the "**** ERR StepFile : ... ****" decoration.
    std::string m = text.ToCString();
    const size_t colon = m.find(" : ");
    if (m.rfind("****", 0) == 0 && colon != std::string::npos) m.erase(0, colon + 3);
    const size_t end = m.find_last_not_of(" *");
    first_failure_ = m.substr(0, end == std::string::npos ? 0 : end + 1);
  }

 private:
  mutable std::string first_failure_;
};

/// Swaps the default messenger's printers for a collector while alive (under occt_mutex).
class QuietMessenger {
 public:
  QuietMessenger() : messenger_(Message::DefaultMessenger()), saved_(messenger_->Printers()) {
    collector_ = new MessageCollector;
    messenger_->ChangePrinters().Clear();
    messenger_->AddPrinter(collector_);
  }
  ~QuietMessenger() { messenger_->ChangePrinters() = saved_; }
  QuietMessenger(const QuietMessenger&) = delete;
  QuietMessenger& operator=(const QuietMessenger&) = delete;
  /// " (OpenCASCADE: <first failure>)" or "".
  [[nodiscard]] std::string detail() const {
    const std::string& m = collector_->first_failure();
    return m.empty() ? "" : " (OpenCASCADE: " + m + ")";
  }

 private:
  Handle(Message_Messenger) messenger_;
  Message_SequenceOfPrinters saved_;
  Handle(MessageCollector) collector_;
};

void check_params(const std::string& file, const StepParams& p) {
  if (!std::isfinite(p.chordal_tolerance_mm) || p.chordal_tolerance_mm <= 0)
    throw input_error(file, "chordal_tolerance_mm",
                      format_number(p.chordal_tolerance_mm) + " is not a positive number");
  if (!std::isfinite(p.angular_tolerance_rad) || p.angular_tolerance_rad <= 0)
    throw input_error(file, "angular_tolerance_rad",
                      format_number(p.angular_tolerance_rad) + " is not a positive number");
  if (p.max_refinements < 0 || p.max_refinements > 10)
    throw input_error(file, "max_refinements",
                      std::to_string(p.max_refinements) + " is outside 0..10");
}

const char* status_name(IFSelect_ReturnStatus s) {
  switch (s) {
    case IFSelect_RetVoid:
      return "nothing to read (RetVoid)";
    case IFSelect_RetError:
      return "not a STEP file or unreadable (RetError)";
    case IFSelect_RetFail:
      return "cannot parse the STEP data (RetFail)";
    case IFSelect_RetStop:
      return "reading stopped (RetStop)";
    default:
      return "read failed";
  }
}

/// Parses the file and transfers all roots, lengths in mm.
TopoDS_Shape read_shape(const fs::path& path, const QuietMessenger& quiet,
                        std::vector<std::string>& length_units) {
  const std::string file = path.string();
  STEPControl_Reader reader;
  const IFSelect_ReturnStatus status = reader.ReadFile(file.c_str());
  // After a failed read the reader has no model: any further call on it dereferences null.
  if (status != IFSelect_RetDone) throw input_error(file, "", status_name(status) + quiet.detail());
  // Target unit mm (1 mm per unit), whatever "xstep.cascade.unit" another user has set; only
  // possible once the model exists.
  reader.SetSystemLengthUnit(1.0);
  TColStd_SequenceOfAsciiString lengths, angles, solid_angles;
  reader.FileUnits(lengths, angles, solid_angles);
  for (int i = 1; i <= lengths.Length(); ++i) length_units.emplace_back(lengths(i).ToCString());
  if (reader.NbRootsForTransfer() <= 0)
    throw input_error(file, "", "no shape to transfer (no product or shape representation)");
  reader.TransferRoots();
  if (reader.NbShapes() <= 0) throw input_error(file, "", "no shape transferred" + quiet.detail());
  TopoDS_Shape shape = reader.OneShape();
  if (shape.IsNull()) throw input_error(file, "", "no shape transferred" + quiet.detail());
  return shape;
}

/// Tessellation of one face in world coordinates (mm), winding already outward.
struct FaceTriangles {
  std::vector<gp_Pnt> nodes;
  std::vector<gp_Pnt2d> uv;  ///< empty when BRepMesh stored none
  std::vector<std::array<int, 3>> triangles;
  double occt_deflection = 0;
};

FaceTriangles face_triangles(const TopoDS_Face& face) {
  FaceTriangles out;
  TopLoc_Location location;
  const Handle(Poly_Triangulation) tri = BRep_Tool::Triangulation(face, location);
  if (tri.IsNull() || tri->NbTriangles() == 0) return out;
  const gp_Trsf trsf = location.Transformation();
  // A mirroring location turns the surface inside out, as RWMesh_FaceIterator accounts for.
  const bool mirrored = trsf.VectorialPart().Determinant() < 0;
  const bool flip = (face.Orientation() == TopAbs_REVERSED) != mirrored;
  out.nodes.reserve(tri->NbNodes());
  for (int i = 1; i <= tri->NbNodes(); ++i) out.nodes.push_back(tri->Node(i).Transformed(trsf));
  if (tri->HasUVNodes())
    for (int i = 1; i <= tri->NbNodes(); ++i) out.uv.push_back(tri->UVNode(i));
  for (int t = 1; t <= tri->NbTriangles(); ++t) {
    int a = 0, b = 0, c = 0;
    tri->Triangle(t).Get(a, b, c);
    if (flip) std::swap(b, c);
    out.triangles.push_back({a - 1, b - 1, c - 1});
  }
  out.occt_deflection = tri->Deflection();
  return out;
}

/// Distance from p to the face's surface, as far as it could raise `current_max` (the measure
/// only needs the largest value): the surface point at the same (u, v); if that is farther, a
/// local minimization of the distance from there; if still farther (it stalls where the
/// parametrization is singular, at a sphere's poles), the global projection.
double surface_distance(const BRepAdaptor_Surface& surface, Extrema_GenLocateExtPS& projector,
                        const gp_Pnt& p, const gp_Pnt2d& uv, double current_max) {
  double d = p.Distance(surface.Value(uv.X(), uv.Y()));
  if (d <= current_max) return d;
  projector.Perform(p, uv.X(), uv.Y(), /*isDistanceCriteria=*/true);
  if (projector.IsDone()) d = std::min(d, std::sqrt(projector.SquareDistance()));
  if (d <= current_max) return d;
  const Extrema_ExtPS global(p, surface, Precision::PConfusion(), Precision::PConfusion());
  if (global.IsDone())
    for (int i = 1; i <= global.NbExt(); ++i) d = std::min(d, std::sqrt(global.SquareDistance(i)));
  return d;
}

/// Largest chordal error of the face's triangles at their centroids and edge midpoints
/// (StepMesh::max_chordal_error_mm).
double face_chordal_error(const TopoDS_Face& face, const FaceTriangles& ft) {
  if (ft.uv.empty()) return 0;
  const BRepAdaptor_Surface surface(face);  // with the face's location: world coordinates
  if (surface.GetType() == GeomAbs_Plane) return 0;
  Extrema_GenLocateExtPS projector(surface);
  double worst = 0;
  for (const auto& t : ft.triangles) {
    const gp_XYZ c = (ft.nodes[t[0]].XYZ() + ft.nodes[t[1]].XYZ() + ft.nodes[t[2]].XYZ()) / 3;
    const gp_XY cuv = (ft.uv[t[0]].XY() + ft.uv[t[1]].XY() + ft.uv[t[2]].XY()) / 3;
    worst = std::max(worst, surface_distance(surface, projector, gp_Pnt(c), gp_Pnt2d(cuv), worst));
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      const gp_Pnt mid((ft.nodes[a].XYZ() + ft.nodes[b].XYZ()) / 2);
      const gp_Pnt2d muv((ft.uv[a].XY() + ft.uv[b].XY()) / 2);
      worst = std::max(worst, surface_distance(surface, projector, mid, muv, worst));
    }
  }
  return worst;
}

/// Appends faces to a mesh, merging nodes at identical positions.
class MeshCollector {
 public:
  void add(const FaceTriangles& ft) {
    std::vector<int> index(ft.nodes.size());
    for (size_t i = 0; i < ft.nodes.size(); ++i) {
      const gp_Pnt& p = ft.nodes[i];
      const auto [it, inserted] = ids_.try_emplace({p.X(), p.Y(), p.Z()}, 0);
      if (inserted) {
        it->second = static_cast<int>(mesh_.vertices.size());
        mesh_.vertices.emplace_back(static_cast<float>(p.X()), static_cast<float>(p.Y()),
                                    static_cast<float>(p.Z()));
      }
      index[i] = it->second;
    }
    for (const auto& t : ft.triangles) {
      const Eigen::Vector3i tri(index[t[0]], index[t[1]], index[t[2]]);
      // Merging collapses the triangles at poles and along degenerate edges: no area, dropped.
      if (tri[0] != tri[1] && tri[1] != tri[2] && tri[2] != tri[0]) mesh_.triangles.push_back(tri);
    }
  }
  TriangleMesh take() { return std::move(mesh_); }

 private:
  std::map<std::array<double, 3>, int> ids_;
  TriangleMesh mesh_;
};

/// Meshes `shape` with `deflection` (dropping an earlier tessellation) and collects it.
void tessellate(const TopoDS_Shape& shape, double deflection, const StepParams& params,
                StepMesh& out) {
  BRepTools::Clean(shape);
  const BRepMesh_IncrementalMesh mesher(shape, deflection, params.relative,
                                        params.angular_tolerance_rad, params.parallel);
  out.meshing_deflection_mm = deflection;
  out.mesher_status = mesher.GetStatusFlags();
  out.faces = out.untriangulated_faces = 0;
  out.max_chordal_error_mm = out.occt_deflection_mm = 0;
  MeshCollector collector;
  for (TopExp_Explorer it(shape, TopAbs_FACE); it.More(); it.Next()) {
    const TopoDS_Face& face = TopoDS::Face(it.Current());
    ++out.faces;
    const FaceTriangles ft = face_triangles(face);
    if (ft.triangles.empty()) {
      ++out.untriangulated_faces;
      continue;
    }
    out.occt_deflection_mm = std::max(out.occt_deflection_mm, ft.occt_deflection);
    out.max_chordal_error_mm = std::max(out.max_chordal_error_mm, face_chordal_error(face, ft));
    collector.add(ft);
  }
  out.mesh = collector.take();
}

StepMesh read_step_locked(const fs::path& path, const StepParams& params) {
  const std::string file = path.string();
  check_params(file, params);
  std::error_code ec;
  if (!fs::exists(path, ec)) throw input_error(file, "", "no such file");
  if (!fs::is_regular_file(path, ec)) throw input_error(file, "", "not a regular file");
  StepMesh out;
  out.chordal_tolerance_mm = params.chordal_tolerance_mm;
  out.angular_tolerance_rad = params.angular_tolerance_rad;
  out.relative = params.relative;
  const QuietMessenger quiet;
  try {
    const TopoDS_Shape shape = read_shape(path, quiet, out.file_length_units);
    for (TopExp_Explorer it(shape, TopAbs_SOLID); it.More(); it.Next()) ++out.solids;
    double deflection = params.chordal_tolerance_mm;
    tessellate(shape, deflection, params, out);
    if (out.faces == 0) throw input_error(file, "", "the STEP data has no faces");
    // BRepMesh's deflection is a goal, not a bound: mesh again, finer, until the measured error
    // meets the tolerance (it scales about linearly with the deflection requested). Each step
    // shrinks the deflection 4x at most (triangles grow as 1 / deflection), and refining stops
    // when the error no longer falls.
    double last_error = HUGE_VAL;
    while (!params.relative && out.refinements < params.max_refinements &&
           out.max_chordal_error_mm > params.chordal_tolerance_mm &&
           out.max_chordal_error_mm < last_error) {
      last_error = out.max_chordal_error_mm;
      deflection *= std::max(0.25, 0.9 * params.chordal_tolerance_mm / last_error);
      ++out.refinements;
      tessellate(shape, deflection, params, out);
    }
  } catch (const Standard_Failure& e) {
    throw input_error(file, "", std::string("OpenCASCADE failed: ") + e.GetMessageString());
  }
  if (out.mesh.empty())
    throw input_error(file, "",
                      "the tessellation has no triangles (" + std::to_string(out.faces) +
                          " faces)" + quiet.detail());
  return out;
}

}  // namespace

StepMesh read_step(const fs::path& path, const StepParams& params) {
  const std::lock_guard lock(occt_mutex);
  return io_detail::reader_boundary(path.string(), [&] { return read_step_locked(path, params); });
}

}  // namespace inspect3d
