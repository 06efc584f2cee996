// refine_photometric on rendered 640x480 views of the speckle-textured end cover, a part whose
// surface leaves the turn about its axis nearly free: the texture must fix it to well under the
// 0.05 deg that keypoints give, from starts off the truth by about what ICP with keypoint anchors
// leaves. And the normalization that makes shading changes harmless.
#include "inspect3d/register/photometric.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "inspect3d/core/rig.hpp"
#include "inspect3d/register/pairwise.hpp"
#include "inspect3d/sim/motion.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect3d/sim/view.hpp"

namespace inspect3d::reg {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

const Rig& rig() {
  static const Rig r = sim::binned_rig(default_rig(), 2);
  return r;
}

struct Pair {
  View source, target;
  Eigen::Isometry3d truth;               ///< target_from_source
  Eigen::Vector3d axis_point, axis_dir;  ///< the cover's axis in the target frame
};

// Views k and k + 1 of a 48-view hand-turned sequence (neighbours ~30 deg apart), as
// `experiment registration` renders them.
Pair neighbours(const sim::Scene& scene, int k) {
  sim::HandTurnedParams hp;
  hp.views = 48;
  hp.part_centre = scene.merged_mesh().bounds().center().cast<double>();
  const std::vector<Eigen::Isometry3d> poses = sim::hand_turned_poses(hp);
  Pair out;
  View* views[2] = {&out.source, &out.target};
  for (int j = 0; j < 2; ++j) {
    sim::ViewParams vp;
    vp.render.seed = 1000003ull + static_cast<std::uint64_t>(k + j);
    vp.render.rays_per_pixel = 1;
    views[j]->cloud = sim::render_view(sim::posed_scene(scene, poses[k + j]), rig(), vp);
    views[j]->camera = rig().cameras[0].device;
  }
  out.truth = poses[k + 1] * poses[k].inverse();
  out.axis_point = poses[k + 1].translation();
  out.axis_dir = poses[k + 1].linear() * Eigen::Vector3d::UnitZ();
  return out;
}

Eigen::Isometry3d turned(const Eigen::Isometry3d& T, const Eigen::Vector3d& point,
                         const Eigen::Vector3d& dir, double angle, const Eigen::Vector3d& shift) {
  Eigen::Isometry3d R = Eigen::Isometry3d::Identity();
  R.linear() = Eigen::AngleAxisd(angle, dir).toRotationMatrix();
  R.translation() = point - R.linear() * point + shift;
  return R * T;
}

double angle_between(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd((a * b.inverse()).linear()).angle();
}

const sim::Scene& textured_cover() {
  static const sim::Scene s = [] {
    sim::Scene scene = sim::make_end_cover_scene({});
    sim::apply_solid_texture(scene, {sim::SolidTexture::Kind::Speckle});
    return scene;
  }();
  return s;
}

TEST(Photometric, TexturedEndCoverTurnAboutItsAxisIsFixedByTheTexture) {
  for (int k : {3, 17, 30}) {
    const Pair pr = neighbours(textured_cover(), k);
    // 0.1 deg about the axis and 15 um across: twice the worst near miss that ICP with keypoint
    // anchors left in `experiment registration` (0.08 deg p95).
    const Eigen::Isometry3d start = turned(pr.truth, pr.axis_point, pr.axis_dir, 0.1 * kDeg,
                                           Eigen::Vector3d(0.01, -0.01, 0.005));
    const PhotometricResult r = refine_photometric(pr.source, pr.target, start);
    const double rot = angle_between(r.target_from_source, pr.truth);
    const Eigen::Vector3d c = r.information_centre;
    const double disp = (r.target_from_source * pr.truth.inverse() * c - c).norm();
    EXPECT_TRUE(r.applied) << "pair " << k << ": " << r.reason;
    // The experiment's success bound is 0.05 deg / 20 um; the texture must do clearly better.
    EXPECT_LT(rot, 0.02 * kDeg) << "pair " << k;
    EXPECT_LT(disp, 0.010) << "pair " << k;
  }
}

TEST(Photometric, RegisterViewsRefinesTheTexturePoseOfTheEndCover) {
  for (int k : {3, 17, 30}) {
    Pair pr = neighbours(textured_cover(), k);
    // Thrown far, as `experiment registration` throws its sources: the texture stage must find
    // the pose, ICP refine it, the photometric step finish it.
    Eigen::Isometry3d throw_away = Eigen::Isometry3d::Identity();
    throw_away.linear() =
        Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -0.8, 0.5).normalized()).toRotationMatrix();
    throw_away.translation() = Eigen::Vector3d(20.0, -35.0, 12.0);
    for (auto& x : pr.source.cloud.positions) x = (throw_away.cast<float>() * x).eval();
    pr.source.camera->dev_from_world = pr.source.camera->dev_from_world * throw_away.inverse();
    const Eigen::Isometry3d truth = pr.truth * throw_away.inverse();
    const PairwiseResult r = register_views(pr.source, pr.target);
    ASSERT_EQ(r.result.status, RegistrationStatus::Ok) << "pair " << k << ": " << r.result.reason;
    EXPECT_EQ(r.coarse_method, "texture");
    EXPECT_TRUE(r.photometric.applied) << "pair " << k << ": " << r.photometric.reason;
    EXPECT_LT(angle_between(r.result.target_from_source, truth), 0.02 * kDeg) << "pair " << k;
  }
}

TEST(Photometric, AnUnprintedCoverIsLeftToTheSurface) {
  // Without a print the texture is shading, which changes as the part turns under the scanner's
  // light: the step must not move a pose on it.
  const Pair pr = neighbours(sim::make_end_cover_scene({}), 17);
  const Eigen::Isometry3d start =
      turned(pr.truth, pr.axis_point, pr.axis_dir, 0.1 * kDeg, Eigen::Vector3d::Zero());
  const PhotometricResult r = refine_photometric(pr.source, pr.target, start);
  EXPECT_FALSE(r.applied) << "sigma " << r.photometric_sigma;
  EXPECT_TRUE(r.target_from_source.isApprox(start));
}

TEST(Photometric, ViewsItCannotUseAreReported) {
  Pair pr = neighbours(textured_cover(), 3);
  View no_camera = pr.target;
  no_camera.camera.reset();
  const PhotometricResult a = refine_photometric(pr.source, no_camera, pr.truth);
  EXPECT_FALSE(a.applied);
  EXPECT_NE(a.reason.find("camera"), std::string::npos) << a.reason;
  View flat = pr.source;
  flat.cloud = flat.cloud.valid_points();  // unorganized
  const PhotometricResult b = refine_photometric(flat, pr.target, pr.truth);
  EXPECT_FALSE(b.applied);
  EXPECT_NE(b.reason.find("texture"), std::string::npos) << b.reason;
}

TEST(Photometric, NormalizationIgnoresLocalGainAndOffset) {
  // A shading change is a smooth gain and offset on the print: inside a window where both are
  // constant the normalized value must not change. 64 x 48 grid, random print.
  PointCloud a;
  a.resize_organized(64, 48);
  a.add_scalar("texture");
  PointCloud b = a;
  std::uint64_t state = 12345;
  for (size_t i = 0; i < a.size(); ++i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    const float print = 100.0f + static_cast<float>(state >> 40) / 16777216.0f * 800.0f;
    a.positions[i] = b.positions[i] = Eigen::Vector3f(0, 0, 100);
    a.valid[i] = b.valid[i] = 1;
    a.scalar("texture")->values[i] = print;
    b.scalar("texture")->values[i] = 0.4f * print + 37.0f;  // darker, with an offset
  }
  const NormalizedTexture na = normalize_texture(a, 3, 0.02);
  const NormalizedTexture nb = normalize_texture(b, 3, 0.02);
  size_t compared = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(na.ok[i], nb.ok[i]);
    if (!na.ok[i]) continue;
    EXPECT_NEAR(na.value[i], nb.value[i], 1e-4) << i;
    ++compared;
  }
  EXPECT_GT(compared, a.size() * 9 / 10);
  // And it is a normalization: values of a random print spread about 0 with unit-order contrast.
  double sum = 0.0, sq = 0.0;
  for (size_t i = 0; i < a.size(); ++i) sum += na.value[i], sq += na.value[i] * na.value[i];
  const double mean = sum / compared, rms = std::sqrt(sq / compared);
  EXPECT_LT(std::abs(mean), 0.1);
  EXPECT_GT(rms, 0.7);
  EXPECT_LT(rms, 1.3);
}

// The texture's weight (pixels_per_observation) is what turns the cover about its axis: weighted
// down to nothing, the step is the projective surface term alone, which the bolt holes hold only
// loosely there (0.03 deg left from 0.1 deg), against 0.005 deg with the texture.
TEST(Photometric, TheTextureWeightIsWhatFixesTheTurn) {
  const Pair pr = neighbours(textured_cover(), 3);
  const Eigen::Isometry3d start =
      turned(pr.truth, pr.axis_point, pr.axis_dir, 0.1 * kDeg, Eigen::Vector3d::Zero());
  PhotometricParams surface_only;
  surface_only.pixels_per_observation = 1e6;
  const PhotometricResult s = refine_photometric(pr.source, pr.target, start, surface_only);
  const PhotometricResult t = refine_photometric(pr.source, pr.target, start);
  const double surface_error = angle_between(s.target_from_source, pr.truth);
  const double texture_error = angle_between(t.target_from_source, pr.truth);
  EXPECT_GT(surface_error, 2.0 * texture_error) << s.reason << " | " << t.reason;
}

// PairwiseParams::min_condition_ratio_untextured: below it a coarse pose is trusted only if the
// texture's pixels held it. With the bound above every possible ratio, the photometric step is
// what keeps the speckled cover trusted; without the step the same pose is IllConditioned.
TEST(Photometric, ANearlyFreeDirectionIsTrustedOnlyWhereTheTextureHeldIt) {
  Pair pr = neighbours(textured_cover(), 3);
  Eigen::Isometry3d throw_away = Eigen::Isometry3d::Identity();
  throw_away.linear() =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 0.9, -0.4).normalized()).toRotationMatrix();
  throw_away.translation() = Eigen::Vector3d(-15.0, 25.0, 8.0);
  for (auto& x : pr.source.cloud.positions) x = (throw_away.cast<float>() * x).eval();
  pr.source.camera->dev_from_world = pr.source.camera->dev_from_world * throw_away.inverse();
  PairwiseParams strict;
  strict.min_condition_ratio_untextured = 1.0;  // condition ratios are <= 1
  View s1 = pr.source, t1 = pr.target;
  const PairwiseResult held = register_views(s1, t1, strict);
  EXPECT_TRUE(held.photometric.applied) << held.photometric.reason;
  EXPECT_EQ(held.result.status, RegistrationStatus::Ok) << held.result.reason;
  strict.photometric.enabled = false;
  View s2 = pr.source, t2 = pr.target;
  const PairwiseResult loose = register_views(s2, t2, strict);
  EXPECT_EQ(loose.result.status, RegistrationStatus::IllConditioned) << loose.result.reason;
  EXPECT_NE(loose.result.reason.find("nearly free"), std::string::npos) << loose.result.reason;
  PairwiseParams lenient = strict;
  lenient.min_condition_ratio_untextured = 0.0;
  View s3 = pr.source, t3 = pr.target;
  EXPECT_EQ(register_views(s3, t3, lenient).result.status, RegistrationStatus::Ok);
}

}  // namespace

}  // namespace inspect3d::reg
