// register_model_edge, the pose-graph edge of build_model, on neighbouring views of the
// speckle-printed end cover: a turned part whose surface leaves its turn about the axis nearly
// free, so bare point-to-plane ICP from the chained pose keeps (or makes) a spin about the axis
// that the printed texture rules out. The edge must take the pose from the pair's texture, reject
// a texture pose that contradicts the chain, and not trust ICP alone on an unprinted cover.
#include <gtest/gtest.h>

#include <numbers>

#include "inspect3d/core/rig.hpp"
#include "inspect3d/register/model.hpp"
#include "inspect3d/sim/motion.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect3d/sim/view.hpp"

namespace inspect3d::reg {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Pair {
  View source, target;
  Eigen::Isometry3d truth;               ///< target_from_source
  Eigen::Vector3d axis_point, axis_dir;  ///< the cover's axis in the target frame
};

// Views 40 and 41 of the 96-view hand-turned sequence of `experiment model360` (consecutive
// keyframes there): a side view, where bare ICP's edges drifted by 1.5-7 deg about the axis.
Pair neighbours(const sim::Scene& scene) {
  constexpr int k = 40;
  sim::HandTurnedParams hp;
  hp.views = 96;
  hp.part_centre = scene.merged_mesh().bounds().center().cast<double>();
  const std::vector<Eigen::Isometry3d> poses = sim::hand_turned_poses(hp);
  const Rig rig = sim::binned_rig(default_rig(), 2);
  Pair out;
  View* views[2] = {&out.source, &out.target};
  for (int j = 0; j < 2; ++j) {
    sim::ViewParams vp;
    vp.render.seed = 1000003ull + static_cast<std::uint64_t>(k + 1 - j);
    vp.render.rays_per_pixel = 1;
    views[j]->cloud = sim::render_view(sim::posed_scene(scene, poses[k + 1 - j]), rig, vp);
    views[j]->camera = rig.cameras[0].device;
    views[j]->name = "view" + std::to_string(k + 1 - j);
    ensure_normals(*views[j]);  // build_model gives every view normals before its threads run
  }
  out.truth = poses[k] * poses[k + 1].inverse();
  out.axis_point = poses[k].translation();
  out.axis_dir = poses[k].linear() * Eigen::Vector3d::UnitZ();
  return out;
}

// `T` followed by a turn of `angle` about the axis (target frame).
Eigen::Isometry3d turned(const Pair& pr, double angle) {
  Eigen::Isometry3d R = Eigen::Isometry3d::Identity();
  R.linear() = Eigen::AngleAxisd(angle, pr.axis_dir).toRotationMatrix();
  R.translation() = pr.axis_point - R.linear() * pr.axis_point;
  return R * pr.truth;
}

double angle_between(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd((a * b.inverse()).linear()).angle();
}

const Pair& textured_pair() {
  static const Pair p = [] {
    sim::Scene scene = sim::make_end_cover_scene({});
    sim::apply_solid_texture(scene, {sim::SolidTexture::Kind::Speckle});
    return neighbours(scene);
  }();
  return p;
}

TEST(ModelEdge, TexturedCoverIsHeldByItsPrintWhereBareIcpSpinsIt) {
  Pair pr = textured_pair();
  // 1 deg about the axis: a chained pose well inside the chain check (3 deg).
  const Eigen::Isometry3d predicted = turned(pr, -1.0 * kDeg);
  // What build_model's edges were before: bare ICP from the chained pose. Its own checks trust
  // it (status Ok), but it settles 3.7 deg off about the axis (from -2, -3, 1 deg: 3.8, 4.7,
  // 1.5 deg): the few bolt holes and the boss do not hold the turn, so the assertions on the
  // edge below fail for it.
  const RegistrationResult bare =
      icp(pr.source.cloud, pr.target.cloud, predicted, default_pairwise_icp());
  EXPECT_EQ(bare.status, RegistrationStatus::Ok) << bare.reason;
  EXPECT_GT(angle_between(bare.target_from_source, pr.truth), 0.5 * kDeg);

  const ModelEdge e = register_model_edge(pr.source, pr.target, 1, 0, predicted);
  ASSERT_EQ(e.registration.status, RegistrationStatus::Ok) << e.registration.reason;
  EXPECT_EQ(e.method, "texture");
  EXPECT_EQ(e.from, 1);
  EXPECT_EQ(e.to, 0);
  EXPECT_TRUE(e.to_from_from.isApprox(e.registration.target_from_source));
  // experiment registration's success bound is 0.05 deg; the photometric step reaches ~0.01
  // deg on this part (photometric_test.cpp), so 0.02 deg leaves room for the second view's noise.
  EXPECT_LT(angle_between(e.to_from_from, pr.truth), 0.02 * kDeg);
  EXPECT_GT(e.information.trace(), 0.0);
}

TEST(ModelEdge, TexturePoseThatContradictsTheChainIsAmbiguous) {
  Pair pr = textured_pair();
  // 20 deg about the axis: the pair (right) and the chain (wrong) cannot both be right; the
  // edge must say so rather than pick one.
  const ModelEdge e = register_model_edge(pr.source, pr.target, 1, 0, turned(pr, 20.0 * kDeg));
  EXPECT_EQ(e.registration.status, RegistrationStatus::Ambiguous);
  EXPECT_NE(e.registration.reason.find("coarse chain"), std::string::npos) << e.registration.reason;
  EXPECT_EQ(e.method, "texture");
}

TEST(ModelEdge, UnprintedCoverIsNotTrustedToBareIcp) {
  Pair pr = neighbours(sim::make_end_cover_scene({}));
  // No print: the texture stage gives no pose that the print holds (its image is shading), so the
  // edge falls back to ICP from the chained pose, whose surface leaves the turn nearly free
  // (condition ratio ~0.005 on these side views, below min_condition_ratio_untextured = 0.01).
  const ModelEdge e = register_model_edge(pr.source, pr.target, 1, 0, turned(pr, 2.0 * kDeg));
  EXPECT_EQ(e.method, "chain icp");
  EXPECT_EQ(e.registration.status, RegistrationStatus::IllConditioned) << e.registration.reason;
  EXPECT_NE(e.registration.reason.find("condition ratio"), std::string::npos)
      << e.registration.reason;
}

}  // namespace
}  // namespace inspect3d::reg
