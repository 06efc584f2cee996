// find_reference_symmetry on meshes whose symmetries are known by construction: the end cover
// (4-fold, or n-fold with n bolt holes, a solid of revolution without them), a box with three
// different sides (three half-turns), and the same cover with a pasted patch (none).
#include "inspect3d/inspect/symmetry.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "inspect3d/core/error.hpp"
#include "inspect3d/sim/primitives.hpp"
#include "inspect3d/sim/scenes.hpp"

namespace inspect3d::inspect {
namespace {

reg::SymmetryGroup symmetry_of(const TriangleMesh& mesh, const SymmetrySearchParams& p = {}) {
  const sim::MeshDistance distance(mesh);
  return find_reference_symmetry(mesh, distance, p);
}

TriangleMesh cover(int bolt_holes) {
  sim::EndCoverParams p;
  p.bolt_holes = bolt_holes;
  p.segments = 480;  // a multiple of 4, 5 and 6 (the rim's tessellation keeps the symmetry)
  return sim::make_end_cover_scene(p).merged_mesh();
}

double rotation_deg(const Eigen::Isometry3d& m) {
  return Eigen::AngleAxisd(m.linear()).angle() * 180.0 / std::numbers::pi;
}

TEST(ReferenceSymmetry, EndCoverIsFourFoldAboutItsAxis) {
  const TriangleMesh mesh = cover(4);
  const reg::SymmetryGroup g = symmetry_of(mesh);
  ASSERT_EQ(g.motions.size(), 3u) << g.description;
  EXPECT_FALSE(g.continuous_axis);
  EXPECT_NE(g.description.find("4-fold"), std::string::npos) << g.description;
  std::vector<double> angles;
  for (const Eigen::Isometry3d& m : g.motions) {
    angles.push_back(rotation_deg(m));
    // The cover is centred on the z axis: each motion turns about it and fixes it.
    const Eigen::AngleAxisd aa(m.linear());
    EXPECT_GT(std::abs(aa.axis().z()), 1 - 1e-6);
    EXPECT_LT((m * Eigen::Vector3d(0, 0, 2) - Eigen::Vector3d(0, 0, 2)).norm(), 1e-3);
  }
  std::sort(angles.begin(), angles.end());
  EXPECT_NEAR(angles[0], 90.0, 1e-6);
  EXPECT_NEAR(angles[1], 90.0, 1e-6);  // +90 and -90 (270) both have angle 90
  EXPECT_NEAR(angles[2], 180.0, 1e-6);
}

TEST(ReferenceSymmetry, OrderFollowsTheBoltHolesAndNoneMakesASolidOfRevolution) {
  EXPECT_EQ(symmetry_of(cover(5)).motions.size(), 4u);
  EXPECT_EQ(symmetry_of(cover(6)).motions.size(), 5u);
  const reg::SymmetryGroup plain = symmetry_of(cover(0));
  ASSERT_TRUE(plain.continuous_axis) << plain.description;
  EXPECT_GT(std::abs(plain.continuous_axis->direction.z()), 1 - 1e-6);
  EXPECT_NE(plain.description.find("revolution"), std::string::npos);
}

TEST(ReferenceSymmetry, BoxWithThreeDifferentSidesHasThreeHalfTurns) {
  const reg::SymmetryGroup g = symmetry_of(sim::make_box(Eigen::Vector3d(30, 20, 10)));
  ASSERT_EQ(g.motions.size(), 3u) << g.description;
  for (const Eigen::Isometry3d& m : g.motions) EXPECT_NEAR(rotation_deg(m), 180.0, 1e-6);
}

TEST(ReferenceSymmetry, AnAsymmetryLargerThanTheMismatchAreaBreaksIt) {
  // end_cover_defect: the cover with a pasted 0.1 mm patch and a dent on the top face.
  const TriangleMesh mesh = sim::build_scene("end_cover_defect").merged_mesh();
  EXPECT_TRUE(symmetry_of(mesh).empty()) << symmetry_of(mesh).description;
  // ... unless the distance tolerance is above their 0.1 mm height. (A larger mismatch area
  // alone would not do: the 15 mm^2 patch and 7 mm^2 dent also move the surface centroid, and
  // with it the tested axis, by ~0.05 mm, more than tolerance_mm.)
  SymmetrySearchParams far;
  far.tolerance_mm = 0.15;
  EXPECT_EQ(symmetry_of(mesh, far).motions.size(), 3u);
}

TEST(ReferenceSymmetry, DisabledSearchAndBadParams) {
  SymmetrySearchParams off;
  off.enabled = false;
  EXPECT_TRUE(symmetry_of(cover(4), off).empty());
  SymmetrySearchParams bad;
  bad.tolerance_mm = 0;
  EXPECT_THROW((void)symmetry_of(cover(4), bad), InputError);
}

}  // namespace
}  // namespace inspect3d::inspect
