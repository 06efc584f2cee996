#pragma once
// A part turned by hand in front of the binned default rig, as the inspection tests load it: the
// true pose of each view and a loader that renders view k (640x480, 45 um noise) with it.
#include <functional>
#include <string>
#include <vector>

#include "inspect3d/core/rig.hpp"
#include "inspect3d/register/view.hpp"
#include "inspect3d/sim/motion.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect3d/sim/view.hpp"

namespace inspect3d::test {

struct HandTurnedViews {
  Rig rig = sim::binned_rig(default_rig(), 2);
  std::vector<Eigen::Isometry3d> world_from_part;  ///< the true pose of each view

  /// `coverage` as sim::HandTurnedParams (0.5 = the upper hemisphere, 1 = all sides).
  HandTurnedViews(const sim::Scene& part, int views, double coverage) {
    sim::HandTurnedParams hp;
    hp.views = views;
    hp.coverage = coverage;
    hp.part_centre = part.merged_mesh().bounds().center().cast<double>();
    world_from_part = sim::hand_turned_poses(hp);
  }

  /// Renders view k of `part` with noise seed `seed_base + k`; the view carries its camera (the
  /// viewpoint that orients its normals) and its true pose. `part` must outlive the loader.
  [[nodiscard]] std::function<reg::View(int)> loader(const sim::Scene& part,
                                                     unsigned seed_base) const {
    return [this, &part, seed_base](int k) {
      const Eigen::Isometry3d& pose = world_from_part[static_cast<size_t>(k)];
      sim::ViewParams vp;
      vp.render.rays_per_pixel = 1;
      vp.render.seed = seed_base + static_cast<unsigned>(k);
      reg::View v;
      v.name = "view " + std::to_string(k);
      v.cloud = sim::render_view(sim::posed_scene(part, pose), rig, vp);
      v.camera = rig.cameras.front().device;
      v.true_world_from_part = pose;
      return v;
    };
  }
};

}  // namespace inspect3d::test
