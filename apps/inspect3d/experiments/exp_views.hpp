#pragma once
// Hand-turned view sets for the registration and model experiments: a part (bunny or end cover,
// with or without a printed texture) turned by hand in front of a 640x480 structured-light view,
// every view an organized cloud (sim::render_view) with its true pose.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "experiment.hpp"
#include "inspect3d/core/rig.hpp"
#include "inspect3d/register/view.hpp"
#include "inspect3d/sim/scene.hpp"

namespace inspect3d::cli::exp {

struct PartSpec {
  std::string part;  ///< "bunny" | "end_cover"
  bool textured = false;
  [[nodiscard]] std::string label() const { return part + (textured ? "_textured" : "_plain"); }
};

/// The part's scene (bunny from the shared data folder of `o`), textured if asked.
[[nodiscard]] sim::Scene part_scene(const PartSpec& spec, const ExperimentOptions& o);

/// The experiments' rig: the default rig binned 2x (640x480 camera, ~0.08 mm pixels at 150 mm).
[[nodiscard]] Rig view_rig();

struct ViewSet {
  std::vector<reg::View> views;  ///< organized clouds with camera and true pose
  std::vector<Eigen::Isometry3d> world_from_part;
};

/// `n` hand-turned views (motion seed `motion_seed`), noise seeds from `render_seed`.
[[nodiscard]] ViewSet hand_turned_views(const sim::Scene& scene, const Rig& rig, int n,
                                        std::uint64_t motion_seed, std::uint64_t render_seed,
                                        int rays_per_pixel);

/// A uniformly random rotation (Shoemake: normalized 4-D Gaussian) and a uniform offset in
/// [-offset_mm, offset_mm]^3, about the world origin.
[[nodiscard]] Eigen::Isometry3d random_rigid(std::uint64_t seed, std::uint64_t k, double offset_mm);

/// Errors of an estimate against the truth: rotation angle of est * truth^-1 (deg) and the
/// displacement error at `at` (the source centroid: frame-independent), um.
struct PoseError {
  double rotation_deg = 0.0;
  double translation_um = 0.0;
};
[[nodiscard]] PoseError pose_error(const Eigen::Isometry3d& est, const Eigen::Isometry3d& truth,
                                   const Eigen::Vector3d& at);

}  // namespace inspect3d::cli::exp
