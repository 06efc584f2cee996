#include "exp_views.hpp"

#include <random>

#include "inspect3d/sim/motion.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect3d/sim/view.hpp"

namespace inspect3d::cli::exp {

sim::Scene part_scene(const PartSpec& spec, const ExperimentOptions& o) {
  sim::Scene scene;
  if (spec.part == "bunny") {
    const std::string path = data_file(o.data, "meshes/stanford-bunny.obj", "experiment").string();
    scene = sim::build_named_scene("bunny", {{"path", path}, {"size", 36.0}});
  } else {
    scene = sim::build_named_scene(spec.part);
  }
  if (spec.textured) sim::apply_solid_texture(scene, {sim::SolidTexture::Kind::Speckle});
  return scene;
}

Rig view_rig() { return sim::binned_rig(default_rig(), 2); }

ViewSet hand_turned_views(const sim::Scene& scene, const Rig& rig, int n, std::uint64_t motion_seed,
                          std::uint64_t render_seed, int rays_per_pixel) {
  sim::HandTurnedParams hp;
  hp.views = n;
  hp.seed = motion_seed;
  hp.part_centre = scene.merged_mesh().bounds().center().cast<double>();
  ViewSet set;
  set.world_from_part = sim::hand_turned_poses(hp);
  for (size_t k = 0; k < set.world_from_part.size(); ++k) {
    sim::ViewParams vp;
    vp.render.seed = render_seed * 1000003ull + k;
    vp.render.rays_per_pixel = rays_per_pixel;
    reg::View v;
    v.name = "view_" + std::to_string(k);
    v.cloud = sim::render_view(sim::posed_scene(scene, set.world_from_part[k]), rig, vp);
    v.camera = rig.cameras[0].device;
    v.true_world_from_part = set.world_from_part[k];
    set.views.push_back(std::move(v));
  }
  return set;
}

Eigen::Isometry3d random_rigid(std::uint64_t seed, std::uint64_t k, double offset_mm) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + k);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(-offset_mm, offset_mm);
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  q.normalize();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return T;
}

PoseError pose_error(const Eigen::Isometry3d& est, const Eigen::Isometry3d& truth,
                     const Eigen::Vector3d& at) {
  const Eigen::Matrix3d D = est.linear() * truth.linear().transpose();
  return {sim::rotation_angle(D) * 180.0 / 3.14159265358979323846,
          (est * at - truth * at).norm() * 1000.0};
}

}  // namespace inspect3d::cli::exp
