// load_reference of each kind; the STEP file is a 20 x 10 x 5 mm box centred at the origin,
// written by OpenCASCADE 7.6 (tests/data/box_20x10x5.step).
#include "inspect3d/inspect/reference.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "inspect3d/core/error.hpp"
#include "inspect3d/inspect/deviation.hpp"

namespace inspect3d::inspect {
namespace {

namespace fs = std::filesystem;

fs::path box_step() { return fs::path(INSPECT3D_SOURCE_DIR) / "tests/data/box_20x10x5.step"; }

TEST(InspectReference, StepBoxIsTessellatedSampledAndMeasuresSignedDeviation) {
  const InspectionReference ref = load_reference(box_step());
  EXPECT_EQ(ref.kind, "step");
  EXPECT_TRUE(ref.part_frame);
  EXPECT_DOUBLE_EQ(ref.chordal_tolerance_mm, 0.01);
  ASSERT_TRUE(ref.mesh);
  EXPECT_NEAR(ref.mesh->area(), 2 * (20 * 10 + 20 * 5 + 10 * 5), 1e-3);
  // Area-uniform sample at 0.25 mm: 700 / 0.0625 = 11200 points, within 3 %.
  EXPECT_NEAR(static_cast<double>(ref.fit_cloud.size()), 11200.0, 0.03 * 11200.0);
  // A point 0.1 mm above the top face and one 0.05 mm inside the side wall.
  PointCloud scan;
  scan.positions = {Eigen::Vector3f(1, 1, 2.6f), Eigen::Vector3f(9.95f, 0, 0)};
  scan.width = 2;
  DeviationParams dp;
  dp.scan_sigma_mm = 0.01;
  const DeviationResult d = compute_deviation(scan, Reference::from_mesh(*ref.mesh), dp);
  EXPECT_NEAR(d.deviation[0], 0.1, 1e-5);
  EXPECT_NEAR(d.deviation[1], -0.05, 1e-5);
}

TEST(InspectReference, BadReferencesNameThePath) {
  EXPECT_THROW((void)load_reference("/nonexistent/part.stl"), InputError);
  try {
    (void)load_reference(box_step().replace_extension(".xyz"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("box_20x10x5"), std::string::npos) << e.what();
  }
  ReferenceParams metres;
  metres.scale = 1000.0;
  EXPECT_THROW((void)load_reference(box_step(), metres), InputError) << "STEP is read in mm";
  ReferenceParams tiny;
  tiny.scale = 0.001;  // a mesh in metres given as mm: 22 um across
  EXPECT_THROW((void)reference_from_mesh(*load_reference(box_step()).mesh, tiny), InputError);
}

}  // namespace
}  // namespace inspect3d::inspect
