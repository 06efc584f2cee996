// A CAD-only user with a symmetric part: the plain (untextured) end cover, turned by hand, is
// inspected against its CAD mesh with no library. The cover is 4-fold symmetric, so geometry
// alone finds twins 90 degrees apart; with the reference's symmetry known they are the same
// answer and the views are trusted, each within the accuracy of the true pose up to the
// symmetry. Without it the same views are called ambiguous.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>

#include "hand_turned_views.hpp"
#include "inspect3d/core/rig.hpp"
#include "inspect3d/inspect/pipeline.hpp"
#include "inspect3d/inspect/reference.hpp"
#include "inspect3d/sim/motion.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect3d/sim/view.hpp"

namespace inspect3d::inspect {
namespace {

constexpr int kViews = 6;

struct CoverRun {
  InspectionResult result;
  int trusted = 0;
  int modulo_symmetry = 0;
  double worst_deg = 0.0, worst_mm = 0.0;          ///< over trusted views, up to the symmetry
  std::vector<Eigen::Isometry3d> world_from_part;  ///< the true pose of each view
};

CoverRun inspect_plain_cover(bool use_symmetry,
                             const sim::Scene& part = sim::make_end_cover_scene({})) {
  // The top side: boss, bore and bolt holes in view.
  const test::HandTurnedViews views(part, kViews, 0.5);
  const std::function<reg::View(int)> load = views.loader(part, 20);
  InspectParams ip;
  ip.symmetry.enabled = use_symmetry;
  const InspectionReference ref = reference_from_mesh(sim::make_end_cover_scene({}).merged_mesh());
  CoverRun run;
  run.result = inspect_views(load, kViews, ref, ip);
  run.world_from_part = views.world_from_part;
  for (const ViewInspection& v : run.result.views) {
    std::cout << (use_symmetry ? "with" : "without") << " symmetry, " << v.name << ": "
              << reg::to_string(v.alignment.result.status) << ", error "
              << v.true_rotation_error_deg << " deg, " << 1000 * v.true_translation_error_mm
              << " um; " << v.alignment.result.reason << "\n";
    if (!v.alignment.result.trustworthy()) continue;
    ++run.trusted;
    run.modulo_symmetry += v.alignment.modulo_symmetry ? 1 : 0;
    run.worst_deg = std::max(run.worst_deg, v.true_rotation_error_deg);
    run.worst_mm = std::max(run.worst_mm, v.true_translation_error_mm);
  }
  return run;
}

TEST(SymmetricAlignment, PlainCoverIsTrustedUpToItsSymmetryAndOnlyWithIt) {
  const CoverRun with = inspect_plain_cover(true);
  const CoverRun without = inspect_plain_cover(false);
  EXPECT_NE(with.result.reference_symmetry.description.find("4-fold"), std::string::npos)
      << with.result.reference_symmetry.description;
  EXPECT_TRUE(without.result.reference_symmetry.empty());
  std::cout << "trusted with symmetry " << with.trusted << "/" << kViews << ", without "
            << without.trusted << "/" << kViews << "; worst trusted " << with.worst_deg << " deg, "
            << 1000 * with.worst_mm << " um\n";
  // Every trusted view must be right up to the symmetry: the 0.05 deg / 0.02 mm.
  EXPECT_LT(with.worst_deg, 0.05);
  EXPECT_LT(with.worst_mm, 0.02);
  EXPECT_EQ(with.modulo_symmetry, with.trusted);
  EXPECT_GT(with.trusted, without.trusted);
  EXPECT_GE(with.trusted, kViews / 2);
  // A clean part whose trusted views all fit: no defect, and never a false "does not conform".
  EXPECT_TRUE(with.result.defects.empty());
}

// Views posed on different twins see the defective cover's two flaws at different twin places;
// the part still has one patch and one dent, at their true distance apart.
TEST(SymmetricAlignment, FlawsSeenFromTwinPosesAreOnePartDefectEach) {
  const CoverRun run = inspect_plain_cover(true, sim::build_scene("end_cover_defect"));
  // Which twin each trusted view with defects took: its raw rotation error, 0 / 90 / 180 deg.
  std::vector<int> twins;
  for (const ViewInspection& v : run.result.views) {
    if (!v.alignment.result.trustworthy() || v.defects.empty()) continue;
    const Eigen::Isometry3d e =
        v.alignment.result.target_from_source * run.world_from_part[static_cast<size_t>(v.index)];
    twins.push_back(static_cast<int>(
        std::lround(Eigen::AngleAxisd(e.linear()).angle() / (std::numbers::pi / 2))));
  }
  std::sort(twins.begin(), twins.end());
  const auto distinct = std::unique(twins.begin(), twins.end()) - twins.begin();
  ASSERT_GE(distinct, 2) << "the views must land on different twins for this test to mean anything";
  ASSERT_EQ(run.result.defects.size(), 2u);
  const Defect& a = run.result.defects[0].defect;
  const Defect& b = run.result.defects[1].defect;
  EXPECT_NE(a.peak_deviation.value > 0, b.peak_deviation.value > 0) << "a patch and a dent";
  // Patch at (12.6, 0, 0), dent at (-12.6, 0, 0) of the part: 25.2 mm apart on any twin;
  // 0.6 mm = twice the centroid goal of the issue.
  EXPECT_NEAR((a.centroid - b.centroid).norm(), 25.2, 0.6);
}

}  // namespace
}  // namespace inspect3d::inspect
