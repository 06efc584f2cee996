#include "inspect3d/core/step_io.hpp"

#include <gtest/gtest.h>

#include <BRepBuilderAPI_MakeEdge.hxx>
#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepBuilderAPI_MakePolygon.hxx>
#include <BRepBuilderAPI_MakeWire.hxx>
#include <BRepBuilderAPI_Transform.hxx>
#include <BRepCheck_Analyzer.hxx>
#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeCylinder.hxx>
#include <BRepPrimAPI_MakePrism.hxx>
#include <BRepPrimAPI_MakeSphere.hxx>
#include <BRep_Builder.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <STEPControl_Writer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>
#include <cmath>
#include <fstream>
#include <gp_Circ.hxx>
#include <map>
#include <numbers>
#include <sstream>

#include "core/io_test_util.hpp"
#include "inspect3d/core/mesh_io.hpp"

using namespace inspect3d;
using inspect3d::test::expect_input_error;

namespace {

constexpr double kPi = std::numbers::pi;

class StepIo : public inspect3d::test::ScratchDir {
 protected:
  /// Writes `shape` as STEP in `unit` ("MM", "M", "INCH"); the writer's console output is muted.
  std::filesystem::path write_step(const TopoDS_Shape& shape, const std::string& name,
                                   const char* unit = "MM") const {
    const Handle(Message_Messenger) messenger = Message::DefaultMessenger();
    const Message_SequenceOfPrinters printers = messenger->Printers();
    messenger->ChangePrinters().Clear();
    Interface_Static::SetCVal("write.step.unit", unit);
    STEPControl_Writer writer;
    const bool ok = writer.Transfer(shape, STEPControl_AsIs) == IFSelect_RetDone &&
                    writer.Write(path(name).string().c_str()) == IFSelect_RetDone;
    Interface_Static::SetCVal("write.step.unit", "MM");
    messenger->ChangePrinters() = printers;
    EXPECT_TRUE(ok) << name;
    return path(name);
  }
};

/// Enclosed volume by the divergence theorem (sum of signed tetrahedra from an apex): > 0 when
/// the triangles are CCW seen from outside. The apex lies on no face plane of the test shapes
/// (faces through it would add 0 whatever their winding, as the origin does for a box's faces).
double volume(const TriangleMesh& m) {
  const Eigen::Vector3d apex(-13.7, 5.3, -29.1);
  double v = 0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[0]].cast<double>() - apex,
                          b = m.vertices[t[1]].cast<double>() - apex,
                          c = m.vertices[t[2]].cast<double>() - apex;
    v += a.dot(b.cross(c)) / 6;
  }
  return v;
}

/// True when every undirected edge is used by exactly two triangles, in opposite directions.
bool closed_and_consistent(const TriangleMesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  for (const auto& [edge, n] : directed) {
    const auto back = directed.find({edge.second, edge.first});
    if (n != 1 || back == directed.end() || back->second != 1) return false;
  }
  return true;
}

Eigen::Vector3d corner(const TriangleMesh& m, const Eigen::Vector3i& t, int k) {
  return m.vertices[t[k]].cast<double>();
}

Eigen::Vector3d normal(const TriangleMesh& m, const Eigen::Vector3i& t) {
  return (corner(m, t, 1) - corner(m, t, 0)).cross(corner(m, t, 2) - corner(m, t, 0)).normalized();
}

/// Largest radial sagitta (r - distance to the axis, or to the centre) over the centroids and
/// edge midpoints of the triangles `use` selects: the exact distance to a cylinder / sphere.
template <typename Radius, typename Use>
double max_sagitta(const TriangleMesh& m, double r, Radius radius_of, Use use) {
  double worst = 0;
  for (const auto& t : m.triangles) {
    if (!use(t)) continue;
    worst =
        std::max(worst, r - radius_of((corner(m, t, 0) + corner(m, t, 1) + corner(m, t, 2)) / 3));
    for (int k = 0; k < 3; ++k)
      worst = std::max(worst, r - radius_of((corner(m, t, k) + corner(m, t, (k + 1) % 3)) / 2));
  }
  return worst;
}

double axis_distance(const Eigen::Vector3d& p) { return std::hypot(p.x(), p.y()); }
double centre_distance(const Eigen::Vector3d& p) { return p.norm(); }

/// A 40 x 30 x 10 plate with a through hole of radius 5 at (20, 15), made by extrusion (the
/// boolean-operation library TKBO is not linked).
TopoDS_Shape plate_with_hole() {
  BRepBuilderAPI_MakePolygon outer(gp_Pnt(0, 0, 0), gp_Pnt(40, 0, 0), gp_Pnt(40, 30, 0),
                                   gp_Pnt(0, 30, 0), true);
  const gp_Circ circle(gp_Ax2(gp_Pnt(20, 15, 0), gp_Dir(0, 0, 1)), 5);
  const TopoDS_Wire hole = BRepBuilderAPI_MakeWire(BRepBuilderAPI_MakeEdge(circle).Edge()).Wire();
  BRepBuilderAPI_MakeFace face(outer.Wire(), true);
  face.Add(TopoDS::Wire(hole.Reversed()));  // inner wires run clockwise
  return BRepPrimAPI_MakePrism(face.Face(), gp_Vec(0, 0, 10)).Shape();
}

}  // namespace

TEST_F(StepIo, BoxIsExactClosedAndOutward) {
  const StepMesh s = read_step(write_step(BRepPrimAPI_MakeBox(40, 30, 20).Shape(), "box.step"));
  EXPECT_EQ(s.faces, 6u);
  EXPECT_EQ(s.solids, 1u);
  EXPECT_EQ(s.untriangulated_faces, 0u);
  EXPECT_EQ(s.mesh.vertices.size(), 8u);  // 24 face nodes merged into the 8 corners
  EXPECT_EQ(s.mesh.triangles.size(), 12u);
  EXPECT_EQ(s.max_chordal_error_mm, 0);  // planes are exact
  EXPECT_TRUE(closed_and_consistent(s.mesh));
  // Corners are integers, exact in float: area and volume to rounding of the sums.
  EXPECT_NEAR(s.mesh.area(), 2 * (40 * 30 + 40 * 20 + 30 * 20), 1e-9);
  EXPECT_NEAR(volume(s.mesh), 40 * 30 * 20, 1e-9 * 24000);
  const Eigen::Vector3d centre(20, 15, 10);
  for (const auto& t : s.mesh.triangles) {
    const Eigen::Vector3d c =
        (corner(s.mesh, t, 0) + corner(s.mesh, t, 1) + corner(s.mesh, t, 2)) / 3;
    EXPECT_GT(normal(s.mesh, t).dot(c - centre), 0);
  }
  EXPECT_EQ(s.chordal_tolerance_mm, StepParams{}.chordal_tolerance_mm);
}

TEST_F(StepIo, CylinderVerticesOnSurfaceAndSagittaWithinTolerance) {
  const double r = 10, h = 25;
  const auto file = write_step(BRepPrimAPI_MakeCylinder(r, h).Shape(), "cylinder.step");
  for (double tol : {0.01, 0.001}) {
    SCOPED_TRACE(tol);
    StepParams params;
    params.chordal_tolerance_mm = tol;
    const StepMesh s = read_step(file, params);
    EXPECT_EQ(s.faces, 3u);
    EXPECT_TRUE(closed_and_consistent(s.mesh));
    const auto lateral = [&](const Eigen::Vector3i& t) {
      return std::abs(normal(s.mesh, t).z()) < 0.5;
    };
    for (const auto& t : s.mesh.triangles) {
      if (!lateral(t)) continue;
      // Nodes lie on the surface; float rounds |x|, |y| <= 10 by <= 4.8e-7, so r by < 1e-6.
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(axis_distance(corner(s.mesh, t, k)), r, 1e-6);
      // Outward: the normal points away from the axis.
      const Eigen::Vector3d c = corner(s.mesh, t, 0);
      EXPECT_GT(normal(s.mesh, t).dot(Eigen::Vector3d(c.x(), c.y(), 0)), 0);
    }
    const double sagitta = max_sagitta(s.mesh, r, axis_distance, lateral);
    EXPECT_LE(sagitta, tol);
    EXPECT_GT(sagitta, 0);
    // The reported error is an upper bound of the exact one (1e-6: float nodes).
    EXPECT_GE(s.max_chordal_error_mm, sagitta - 1e-6);
    EXPECT_LE(s.max_chordal_error_mm, tol);
    // An inscribed polygon of sagitta s loses a fraction ~s / (3 r) of the perimeter and
    // ~4 s / (3 r) of the disc area; 2 tol / r bounds both, and the loss is never negative.
    const double area = 2 * kPi * r * h + 2 * kPi * r * r, vol = kPi * r * r * h;
    EXPECT_GT(area - s.mesh.area(), 0);
    EXPECT_LT(area - s.mesh.area(), 2 * tol / r * area);
    EXPECT_GT(vol - volume(s.mesh), 0);
    EXPECT_LT(vol - volume(s.mesh), 2 * tol / r * vol);
  }
}

TEST_F(StepIo, SphereMeetsToleranceAfterRefinementAndFinerMeansMoreTriangles) {
  const double r = 10;
  const auto file = write_step(BRepPrimAPI_MakeSphere(r).Shape(), "sphere.step");
  size_t previous_triangles = 0;
  double previous_error = 1e9;
  for (double tol : {0.1, 0.03, 0.01}) {
    SCOPED_TRACE(tol);
    StepParams params;
    params.chordal_tolerance_mm = tol;
    params.angular_tolerance_rad = 0.5;  // so the chordal tolerance alone sets the size
    const StepMesh s = read_step(file, params);
    EXPECT_TRUE(closed_and_consistent(s.mesh));
    for (const auto& v : s.mesh.vertices) EXPECT_NEAR(v.cast<double>().norm(), r, 1e-6);
    const double sagitta =
        max_sagitta(s.mesh, r, centre_distance, [](const auto&) { return true; });
    EXPECT_LE(sagitta, tol);
    EXPECT_GE(s.max_chordal_error_mm, sagitta - 1e-6);
    EXPECT_LE(s.max_chordal_error_mm, tol);
    EXPECT_GT(s.mesh.triangles.size(), previous_triangles);
    EXPECT_LT(s.max_chordal_error_mm, previous_error);
    previous_triangles = s.mesh.triangles.size();
    previous_error = s.max_chordal_error_mm;
    const double area = 4 * kPi * r * r, vol = 4.0 / 3 * kPi * r * r * r;
    EXPECT_GT(area - s.mesh.area(), 0);
    EXPECT_LT(area - s.mesh.area(), 2 * tol / r * area);
    EXPECT_GT(vol - volume(s.mesh), 0);
    EXPECT_LT(vol - volume(s.mesh), 2 * tol / r * vol);
  }
}

TEST_F(StepIo, PlateWithHoleIsClosedAndTheHoleFacesInward) {
  const TopoDS_Shape plate = plate_with_hole();
  ASSERT_TRUE(BRepCheck_Analyzer(plate).IsValid());
  const StepMesh s = read_step(write_step(plate, "plate.stp"));
  EXPECT_EQ(s.solids, 1u);
  EXPECT_TRUE(closed_and_consistent(s.mesh));
  const double r = 5, tol = s.chordal_tolerance_mm;
  const double area = 2 * (40 * 30 - kPi * r * r) + 2 * (40 + 30) * 10 + 2 * kPi * r * 10;
  const double vol = (40 * 30 - kPi * r * r) * 10;
  // The hole is an inscribed polygon: smaller, so the plate has more material and less hole
  // wall; the differences are bounded by 2 tol / r of the hole's area and volume (see above).
  EXPECT_GT(volume(s.mesh) - vol, 0);
  EXPECT_LT(volume(s.mesh) - vol, 2 * tol / r * kPi * r * r * 10);
  EXPECT_LT(std::abs(s.mesh.area() - area), 2 * tol / r * 4 * kPi * r * r * 10);
  size_t hole_triangles = 0;
  for (const auto& t : s.mesh.triangles) {
    const Eigen::Vector3d c = corner(s.mesh, t, 0) - Eigen::Vector3d(20, 15, 0);
    if (std::abs(normal(s.mesh, t).z()) > 0.5 || std::hypot(c.x(), c.y()) > r + 1e-3) continue;
    ++hole_triangles;
    EXPECT_LT(normal(s.mesh, t).dot(Eigen::Vector3d(c.x(), c.y(), 0)), 0);  // into the hole
  }
  EXPECT_GT(hole_triangles, 10u);
}

TEST_F(StepIo, LengthsInMetresAndInchesReadAsMillimetres) {
  const TopoDS_Shape box = BRepPrimAPI_MakeBox(40, 30, 20).Shape();
  for (const char* unit : {"M", "INCH", "MM"}) {
    SCOPED_TRACE(unit);
    const StepMesh s = read_step(write_step(box, std::string("box_") + unit + ".step", unit));
    const Eigen::AlignedBox3f b = s.mesh.bounds();
    // The file stores 0.04 m or 1.5748... in: converted back, the corner is within float and
    // the writer's decimal rounding (~1e-5 mm) of (40, 30, 20).
    EXPECT_NEAR(b.max().x(), 40, 1e-4);
    EXPECT_NEAR(b.max().y(), 30, 1e-4);
    EXPECT_NEAR(b.max().z(), 20, 1e-4);
    EXPECT_NEAR(b.min().norm(), 0, 1e-4);
    ASSERT_FALSE(s.file_length_units.empty());
  }
  // A session unit set to metres by someone else does not change what read_step returns.
  const std::string saved = Interface_Static::CVal("xstep.cascade.unit");
  Interface_Static::SetCVal("xstep.cascade.unit", "M");
  const StepMesh s = read_step(path("box_M.step"));
  Interface_Static::SetCVal("xstep.cascade.unit", saved.c_str());
  EXPECT_NEAR(s.mesh.bounds().max().x(), 40, 1e-4);
}

TEST_F(StepIo, ReadMeshDispatchesStepAndStpCaseInsensitively) {
  const TopoDS_Shape box = BRepPrimAPI_MakeBox(40, 30, 20).Shape();
  for (const char* name : {"a.step", "b.STP", "c.Step"}) {
    const TriangleMesh m = read_mesh(write_step(box, name));
    EXPECT_EQ(m.triangles.size(), 12u) << name;
    EXPECT_NEAR(volume(m), 24000, 1e-9 * 24000) << name;
  }
}

TEST_F(StepIo, SerialAndParallelMeshingAgree) {
  const auto file = write_step(BRepPrimAPI_MakeSphere(10).Shape(), "sphere.step");
  StepParams serial;
  serial.parallel = false;
  const StepMesh a = read_step(file), b = read_step(file, serial);
  EXPECT_EQ(a.mesh.vertices, b.mesh.vertices);
  EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
}

TEST_F(StepIo, TwoPlacedBoxesKeepTheirLocationsAndOrientation) {
  gp_Trsf moved;
  moved.SetRotation(gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), kPi / 2);
  moved.SetTranslationPart(gp_Vec(100, 0, 0));
  const TopoDS_Shape box = BRepPrimAPI_MakeBox(40, 30, 20).Shape();
  TopoDS_Compound both;
  BRep_Builder builder;
  builder.MakeCompound(both);
  builder.Add(both, box);
  builder.Add(both, box.Moved(TopLoc_Location(moved)));
  const StepMesh s = read_step(write_step(both, "two.step"));
  EXPECT_EQ(s.solids, 2u);
  EXPECT_TRUE(closed_and_consistent(s.mesh));
  EXPECT_NEAR(volume(s.mesh), 2 * 24000, 1e-6);
  // The rotated copy spans x in [70, 100] (its 30 mm side along -x), y in [0, 40].
  EXPECT_NEAR(s.mesh.bounds().max().x(), 100, 1e-4);
  EXPECT_NEAR(s.mesh.bounds().max().y(), 40, 1e-4);
}

TEST_F(StepIo, BadFilesThrowInputErrorNamingTheFile) {
  expect_input_error([&] { (void)read_step(path("missing.step")); }, path("missing.step"),
                     "no such file");
  const auto garbage = write_raw("garbage.step", "hello\nthis is not a STEP file\n");
  expect_input_error([&] { (void)read_step(garbage); }, garbage, "Incorrect syntax");
  const auto empty = write_raw("empty.step", "");
  expect_input_error([&] { (void)read_step(empty); }, empty, "end of file");
  // A valid file cut in the middle of its DATA section.
  std::ifstream in(write_step(BRepPrimAPI_MakeBox(40, 30, 20).Shape(), "box.step"));
  std::stringstream text;
  text << in.rdbuf();
  const auto truncated = write_raw("truncated.step", text.str().substr(0, text.str().size() / 2));
  // Where the cut falls (the header holds a time stamp) decides OpenCASCADE's complaint ("end of
  // file", "unexpected ..."), so only the file's name is required in the message.
  expect_input_error([&] { (void)read_step(truncated); }, truncated, "truncated.step");
  // An empty compound: a valid STEP file with no shape in it.
  TopoDS_Compound nothing;
  BRep_Builder().MakeCompound(nothing);
  const auto no_geometry = write_step(nothing, "nothing.step");
  expect_input_error([&] { (void)read_step(no_geometry); }, no_geometry, "no shape");
  expect_input_error([&] { (void)read_mesh(no_geometry); }, no_geometry, "no shape");
  expect_input_error([&] { (void)read_step(path("")); }, path(""), "not a regular file");
}

TEST_F(StepIo, BadTolerancesThrowInputErrorNamingTheField) {
  const auto file = write_step(BRepPrimAPI_MakeBox(1, 1, 1).Shape(), "box.step");
  for (double bad : {0.0, -0.01, std::nan(""), HUGE_VAL}) {
    StepParams p;
    p.chordal_tolerance_mm = bad;
    expect_input_error([&] { (void)read_step(file, p); }, file, "chordal_tolerance_mm");
    p = {};
    p.angular_tolerance_rad = bad;
    expect_input_error([&] { (void)read_step(file, p); }, file, "angular_tolerance_rad");
  }
}
