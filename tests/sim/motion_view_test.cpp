#include <gtest/gtest.h>

#include <cmath>

#include "inspect3d/core/error.hpp"
#include "inspect3d/sim/motion.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect3d/sim/view.hpp"

namespace inspect3d::sim {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// The part direction that faces the camera in view k: part_from_world * towards_camera.
Eigen::Vector3d facing(const Eigen::Isometry3d& world_from_part) {
  return world_from_part.linear().transpose() * Eigen::Vector3d::UnitZ();
}

TEST(HandTurned, PosesAreRigidDeterministicAndCoverAllSides) {
  HandTurnedParams p;
  p.views = 36;
  const auto poses = hand_turned_poses(p);
  ASSERT_EQ(poses.size(), 36u);
  const auto again = hand_turned_poses(p);
  for (size_t k = 0; k < poses.size(); ++k) {
    const Eigen::Matrix3d R = poses[k].linear();
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    EXPECT_LE(poses[k].translation().cwiseAbs().maxCoeff(), p.drift_mm + 1e-12);
    EXPECT_TRUE(poses[k].isApprox(again[k], 0.0));
  }
  // Every direction of the part's sphere is within 40 deg of a view direction (36 views spread
  // evenly are ~34 deg apart; a side seen within 40 deg is well inside a 30-60 deg camera cone).
  double worst = 0.0;
  for (int i = 0; i < 400; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / 400.0, phi = i * 2.399963;
    const Eigen::Vector3d d(std::sqrt(1 - z * z) * std::cos(phi),
                            std::sqrt(1 - z * z) * std::sin(phi), z);
    double best = 3.2;
    for (const auto& T : poses)
      best = std::min(best, std::acos(std::clamp(d.dot(facing(T)), -1.0, 1.0)));
    worst = std::max(worst, best);
  }
  EXPECT_LT(worst, 40.0 * kDeg);
  // A hand turns smoothly: consecutive views stay within reach of each other.
  for (size_t k = 1; k < poses.size(); ++k) {
    const double step = rotation_angle((poses[k - 1].inverse() * poses[k]).linear());
    EXPECT_LT(step, 60.0 * kDeg) << "view " << k;
  }
  p.views = 0;
  EXPECT_THROW((void)hand_turned_poses(p), InputError);
}

TEST(HandTurned, RotationAngleIsAccurateNearZeroAndPi) {
  for (double a : {1e-9, 1e-4, 0.3, 3.0, 3.14159}) {
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(a, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    EXPECT_NEAR(rotation_angle(R), a, 1e-12 + 1e-9 * a);
  }
}

// The fast view of an analytic sphere: valid points lie on it, off by the stated noise only.
TEST(RenderView, SphereViewMatchesTheSurfaceWithinTheStatedNoise) {
  const Scene scene = make_sphere_scene({});
  const Rig rig = binned_rig(default_rig(), 4);
  ViewParams vp;
  vp.render.rays_per_pixel = 1;
  vp.render.noise = false;
  const PointCloud exact = render_view(scene, rig, vp);
  ASSERT_EQ(exact.width, 320);
  ASSERT_EQ(exact.height, 240);
  ASSERT_GT(exact.count_valid(), 10000u);
  double max_err = 0.0;
  for (size_t i = 0; i < exact.size(); ++i)
    if (exact.is_valid(i))
      max_err = std::max(max_err, std::abs(exact.positions[i].cast<double>().norm() - 15.0));
  EXPECT_LT(max_err, 1e-5);  // float storage of ~15 mm coordinates
  vp.render.noise = true;
  const PointCloud noisy = render_view(scene, rig, vp);
  const auto* sigma = noisy.scalar("uncertainty");
  ASSERT_NE(sigma, nullptr);
  double sum_sq = 0.0, sum_sigma_sq = 0.0;
  size_t n = 0;
  for (size_t i = 0; i < noisy.size(); ++i) {
    if (!noisy.is_valid(i)) continue;
    const double r = noisy.positions[i].cast<double>().norm() - 15.0;
    sum_sq += r * r;
    sum_sigma_sq += sigma->values[i] * sigma->values[i];
    ++n;
  }
  // Noise is along the camera ray; its radial part is smaller (cos of the incidence), so the
  // radial RMS is at most the stated RMS and not much below it near the centre of the view.
  const double rms = std::sqrt(sum_sq / n), stated = std::sqrt(sum_sigma_sq / n);
  EXPECT_LE(rms, stated * 1.05);
  EXPECT_GT(rms, stated * 0.5);
}

TEST(RenderView, SolidTextureMovesWithThePart) {
  // A textured sphere turned by 180 deg about the optical axis: pixel j = (W-1-x, H-1-y) of the
  // turned view sees the part point that pixel i = (x, y) saw before. Dividing by an untextured
  // render removes the shading (the sphere is symmetric, the lighting is not), leaving the albedo
  // factor of the texture, which must have turned with the part.
  Scene plain = make_sphere_scene({});
  Scene scene = plain;
  apply_solid_texture(scene, {SolidTexture::Kind::Speckle, 1.0, 0.8, 3, 11});
  Rig rig = binned_rig(default_rig(), 4);
  rig.cameras[0].device.dev_from_world =
      look_at(Eigen::Vector3d(0, 0, 150), Eigen::Vector3d::Zero(), Eigen::Vector3d(0, -1, 0));
  rig.cameras[0].device.model.K(0, 2) = 159.5;
  rig.cameras[0].device.model.K(1, 2) = 119.5;
  ViewParams vp;
  vp.render.rays_per_pixel = 1;
  vp.render.noise = false;
  vp.render.blur = false;
  vp.render.gamma = false;  // DN proportional to radiance, so ratios are albedo ratios
  const Eigen::Isometry3d turn(Eigen::AngleAxisd(3.14159265358979323846, Eigen::Vector3d::UnitZ()));
  const PointCloud a = render_view(scene, rig, vp);
  const PointCloud b = render_view(posed_scene(scene, turn), rig, vp);
  const PointCloud c = render_view(plain, rig, vp);
  const auto& ta = a.scalar("texture")->values;
  const auto& tb = b.scalar("texture")->values;
  const auto& shade = c.scalar("texture")->values;
  double diff_turned = 0.0, diff_fixed = 0.0;
  int n = 0;
  for (int y = 80; y < 160; ++y)
    for (int x = 120; x < 200; ++x) {
      const size_t i = static_cast<size_t>(y) * 320 + x;
      const size_t j = static_cast<size_t>(239 - y) * 320 + (319 - x);
      if (shade[i] < 40 || shade[j] < 40) continue;
      const double fa = ta[i] / shade[i], fb_turned = tb[j] / shade[j], fb_fixed = tb[i] / shade[i];
      diff_turned += std::abs(fa - fb_turned);
      diff_fixed += std::abs(fa - fb_fixed);
      ++n;
    }
  ASSERT_GT(n, 3000);
  // Left: DN quantization only (~1 %); right: two unrelated patches of a 0.8-contrast texture.
  EXPECT_LT(diff_turned / n, 0.02);
  EXPECT_GT(diff_fixed / n, 0.1);
}

}  // namespace
}  // namespace inspect3d::sim
