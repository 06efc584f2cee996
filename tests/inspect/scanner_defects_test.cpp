// End to end with the virtual scanner: the end_cover_defect scene (0.1 mm pasted paper patch and
// 0.1 mm dent, truth in its truth_json) seen by the default rig binned 2, against the clean end
// cover mesh. No pose change, so the view is already in the reference frame.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "inspect3d/core/rig.hpp"
#include "inspect3d/inspect/defects.hpp"
#include "inspect3d/inspect/deviation.hpp"
#include "inspect3d/inspect/verdict.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect3d/sim/view.hpp"

namespace inspect3d::inspect {
namespace {

Eigen::Vector3d vec3(const nlohmann::json& j) {
  return Eigen::Vector3d(j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>());
}

PointCloud defect_view(unsigned seed) {
  const sim::Scene scene = sim::build_scene("end_cover_defect");
  sim::ViewParams vp;
  vp.render.rays_per_pixel = 1;
  vp.render.seed = seed;
  return sim::render_view(scene, sim::binned_rig(default_rig(), 2), vp);
}

TEST(ScannerDefects, EndCoverPatchAndDentFoundAtTheirTruth) {
  const sim::Scene truth_scene = sim::build_scene("end_cover_defect");
  const nlohmann::json truth = nlohmann::json::parse(truth_scene.truth_json).at("defects");
  ASSERT_EQ(truth.size(), 2u);
  const Reference ref = Reference::from_mesh(sim::make_end_cover_scene({}).merged_mesh());
  for (unsigned seed : {1u, 2u}) {
    const PointCloud scan = defect_view(seed);
    const DeviationResult dev = compute_deviation(scan, ref);
    ASSERT_GT(dev.matched, scan.count_valid() * 9 / 10);
    const DefectResult r = find_defects(scan, dev, {});
    ASSERT_EQ(r.defects.size(), 2u) << "seed " << seed;  // both, and no false ones
    for (const nlohmann::json& t : truth) {
      const double height = t.at("height_mm").get<double>();
      const Eigen::Vector3d centre = vec3(t.at("centre"));
      const Defect* match = nullptr;
      for (const Defect& d : r.defects)
        if ((d.kind == DefectKind::Bump) == (height > 0)) match = &d;
      ASSERT_NE(match, nullptr) << t.dump();
      // The truth centre is on the nominal face; the region's centroid is on the displaced
      // surface, up to ~0.1 mm above/below it, so compare in the face plane (z is the normal).
      EXPECT_LE((match->centroid - centre).head<2>().norm(), 0.3) << t.dump();
      EXPECT_LE(std::abs(match->centroid.z() - centre.z()), 0.15) << t.dump();
      // Peak: the patch is a 0.1 mm plateau, the dent 0.1 mm deep at its centre; 5 um + 5 %
      // plus 4 sigma of the fit (the 5x5 window smooths the small dent's tip a little).
      EXPECT_NEAR(match->peak_deviation.value, height,
                  0.005 + 0.05 * std::abs(height) + 4 * match->peak_deviation.sigma)
          << t.dump();
      EXPECT_EQ(decide(*match, ToleranceBand::symmetric(0.05)), Verdict::DoesNotConform);
    }
  }
}

TEST(ScannerDefects, CleanEndCoverHasNoDefectAndConforms) {
  const sim::Scene scene = sim::make_end_cover_scene({});
  const Reference ref = Reference::from_mesh(scene.merged_mesh());
  sim::ViewParams vp;
  vp.render.rays_per_pixel = 1;
  vp.render.seed = 3;
  const PointCloud scan = sim::render_view(scene, sim::binned_rig(default_rig(), 2), vp);
  const DefectResult r = find_defects(scan, compute_deviation(scan, ref), {});
  EXPECT_TRUE(r.defects.empty()) << r.defects.size();
  EXPECT_EQ(
      judge_part(r.defects, reg::RegistrationStatus::Ok, ToleranceBand::symmetric(0.05)).verdict,
      Verdict::Conforms);
}

}  // namespace
}  // namespace inspect3d::inspect
