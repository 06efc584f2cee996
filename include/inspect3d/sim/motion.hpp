#pragma once
// A part turned by hand in front of the scanner: no turntable gives its pose, so the simulator
// makes one up that a person would plausibly produce: the side facing the camera sweeps a spiral
// over the part's whole sphere of directions (top first), with a wandering roll about the
// viewing axis, a small wobble and a drift of the held position. Every pose is exact ground truth.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "inspect3d/sim/scene.hpp"

namespace inspect3d::sim {

struct HandTurnedParams {
  int views = 24;                                         ///< >= 1
  std::uint64_t seed = 1;                                 ///< wobble, roll walk and drift
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();        ///< world point the part is held at
  Eigen::Vector3d part_centre = Eigen::Vector3d::Zero();  ///< part point held at the pivot
  /// World direction from the pivot towards the camera; the default rig looks down +z.
  Eigen::Vector3d towards_camera = Eigen::Vector3d::UnitZ();
  double wobble_deg = 4.0;      ///< random tilt of each view direction
  double roll_step_deg = 20.0;  ///< largest change of roll between consecutive views
  double drift_mm = 1.5;        ///< largest offset of the part centre from the pivot, per axis
  /// Fraction of the sphere of directions covered, from the top (+z of the part) down:
  /// 1 = all sides including the bottom, 0.5 = the upper hemisphere.
  double coverage = 1.0;
};

/// world_from_part of every view, in capture order. Throws InputError for views < 1,
/// coverage outside (0, 1] or negative angles/offsets.
[[nodiscard]] std::vector<Eigen::Isometry3d> hand_turned_poses(const HandTurnedParams& p);

/// The scene with every mesh, sphere and texture frame moved by world_from_part. truth_json keeps
/// describing the part in its own frame and gains "world_from_part" (4x4 row-major), so every
/// capture of a posed part carries its true pose.
[[nodiscard]] Scene posed_scene(const Scene& scene, const Eigen::Isometry3d& world_from_part);

/// Gives every material of the scene the solid texture (a printed/painted part).
void apply_solid_texture(Scene& scene, const SolidTexture& texture);

/// Rotation angle (rad) of a rotation matrix, robust near 0 and pi.
[[nodiscard]] double rotation_angle(const Eigen::Matrix3d& R);

}  // namespace inspect3d::sim
