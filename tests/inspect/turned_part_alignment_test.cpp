// A CAD-only user with a turned part: the plain (untextured) end cover, turned by hand all
// around, side and bottom views included, is aligned onto its CAD mesh with no library. Its rim
// and underside carry no feature that FPFH can tell apart, so geometry matching alone fails on
// such views; the part's revolution axis, seen in the view and known on the CAD, still places
// them up to the turn about it, which the near-axis starts then resolve or call ambiguous.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>

#include "hand_turned_views.hpp"
#include "inspect3d/core/rig.hpp"
#include "inspect3d/inspect/pipeline.hpp"
#include "inspect3d/inspect/reference.hpp"
#include "inspect3d/sim/motion.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect3d/sim/view.hpp"

namespace inspect3d::inspect {
namespace {

TEST(TurnedPartAlignment, AllAroundPlainCoverViewsAreRightOrNotTrusted) {
  constexpr int kViews = 8;
  const sim::Scene part = sim::make_end_cover_scene({});
  const test::HandTurnedViews views(part, kViews, 1.0);  // all sides: top, rim and underside
  const std::vector<Eigen::Isometry3d>& poses = views.world_from_part;
  const std::function<reg::View(int)> load = views.loader(part, 40);
  const InspectionReference ref = reference_from_mesh(part.merged_mesh());
  const InspectionResult r = inspect_views(load, kViews, ref, InspectParams{});
  int trusted = 0, by_axes = 0;
  for (const ViewInspection& v : r.views) {
    const reg::RegistrationResult& a = v.alignment.result;
    if (v.alignment.method == "axes") {
      // Placed by the axes: right but for the turn about the part's axis (z through the origin),
      // which a bare rim cannot fix. Points on the true axis must map onto the CAD's axis at
      // their own height: the axis, its direction and the offset along it from the profile.
      ++by_axes;
      const Eigen::Isometry3d& world_from_part = poses[static_cast<size_t>(v.index)];
      for (double z : {0.0, 6.0}) {
        const Eigen::Vector3d on_axis =
            a.target_from_source * (world_from_part * Eigen::Vector3d(0, 0, z));
        // 0.3 mm: the view's own axis is good to 0.1-0.3 mm and ~1 deg (revolution_axis_test).
        EXPECT_LT(on_axis.head<2>().norm(), 0.3) << v.name << ", z " << z;
        EXPECT_NEAR(on_axis.z(), z, 0.3) << v.name;
      }
    }
    std::cout << v.name << ": " << reg::to_string(v.alignment.result.status) << ", error "
              << v.true_rotation_error_deg << " deg, " << 1000 * v.true_translation_error_mm
              << " um; " << v.alignment.result.reason << "\n";
    if (!a.trustworthy()) continue;
    ++trusted;
    // Right up to the symmetry: the 0.05 deg / 0.02 mm.
    EXPECT_LT(v.true_rotation_error_deg, 0.05) << v.name;
    EXPECT_LT(v.true_translation_error_mm, 0.02) << v.name;
  }
  std::cout << "trusted " << trusted << "/" << kViews << ", placed by the axes " << by_axes << "\n";
  EXPECT_GE(trusted, 1);
  // The rim views: FPFH finds no pose there (this test failed them all before the axis stage).
  EXPECT_GE(by_axes, 1);
}

}  // namespace
}  // namespace inspect3d::inspect
