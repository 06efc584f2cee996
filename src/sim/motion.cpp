#include "inspect3d/sim/motion.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/json_util.hpp"
#include "seeding.hpp"

namespace inspect3d::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

double uniform(std::uint64_t seed, std::uint64_t k, std::uint64_t stream) {
  return 2.0 * detail::unit_from_bits(detail::mix_seed(seed, {k, stream})) - 1.0;  // [-1, 1)
}

// Spiral of directions over the part's sphere (Saff & Kuijlaars, "Distributing many points on a
// sphere", 1997): equal-area steps in z, azimuth advanced so neighbours along the path and
// between turns are about equally far apart, which is what makes consecutive views overlap.
std::vector<Eigen::Vector3d> spiral_directions(int n, double coverage) {
  std::vector<Eigen::Vector3d> d(static_cast<size_t>(n));
  double phi = 0.0;
  for (int k = 0; k < n; ++k) {
    const double z = 1.0 - 2.0 * coverage * (k + 0.5) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    if (k > 0) phi += 3.6 / std::sqrt(n / coverage * std::max(1e-6, 1.0 - z * z));
    d[static_cast<size_t>(k)] = Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
  }
  return d;
}

// Rotation taking part direction `dir` to +z and `x_hint` (made orthogonal to it) to +x.
Eigen::Matrix3d facing_rotation(const Eigen::Vector3d& dir, const Eigen::Vector3d& x_hint) {
  Eigen::Vector3d x = x_hint - x_hint.dot(dir) * dir;
  if (x.norm() < 1e-9) x = dir.unitOrthogonal();
  x.normalize();
  Eigen::Matrix3d R;
  R.row(0) = x.transpose();
  R.row(1) = dir.cross(x).transpose();
  R.row(2) = dir.transpose();
  return R;
}

void check(const HandTurnedParams& p) {
  if (p.views < 1) throw input_error("hand-turned motion", "views", "must be >= 1");
  if (!(p.coverage > 0.0 && p.coverage <= 1.0))
    throw input_error("hand-turned motion", "coverage", "must be in (0, 1]");
  if (!(p.wobble_deg >= 0.0) || !(p.roll_step_deg >= 0.0) || !(p.drift_mm >= 0.0))
    throw input_error("hand-turned motion", "wobble_deg/roll_step_deg/drift_mm",
                      "must be finite and >= 0");
  if (!(p.towards_camera.norm() > 0.0) || !p.pivot.allFinite() || !p.part_centre.allFinite())
    throw input_error("hand-turned motion", "pivot/part_centre/towards_camera", "must be finite");
}

}  // namespace

std::vector<Eigen::Isometry3d> hand_turned_poses(const HandTurnedParams& p) {
  check(p);
  const int n = p.views;
  const auto dirs = spiral_directions(n, p.coverage);
  // The world rotation that takes +z to the direction of the camera.
  const Eigen::Matrix3d world_from_facing =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), p.towards_camera.normalized())
          .toRotationMatrix();
  std::vector<Eigen::Isometry3d> poses;
  double roll = 0.0;
  // The in-image "x" axis is carried along the path by parallel transport (projected onto each
  // new view plane), so the part does not spin about the viewing axis where the spiral turns
  // tightly near the poles; the roll walk adds the twist a hand gives.
  Eigen::Vector3d x_axis = dirs[0].unitOrthogonal();
  for (int k = 0; k < n; ++k) {
    const size_t i = static_cast<size_t>(k);
    x_axis = (x_axis - x_axis.dot(dirs[i]) * dirs[i]);
    x_axis = x_axis.norm() > 1e-9 ? x_axis.normalized() : dirs[i].unitOrthogonal();
    const auto uk = static_cast<std::uint64_t>(k);
    roll += p.roll_step_deg * kPi / 180.0 * uniform(p.seed, uk, 1);
    const Eigen::Vector3d wobble_axis(uniform(p.seed, uk, 2), uniform(p.seed, uk, 3), 0.0);
    const double wobble = p.wobble_deg * kPi / 180.0 * std::abs(uniform(p.seed, uk, 4));
    Eigen::Matrix3d R = Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                        facing_rotation(dirs[i], x_axis);
    if (wobble_axis.norm() > 1e-12)
      R = Eigen::AngleAxisd(wobble, wobble_axis.normalized()).toRotationMatrix() * R;
    const Eigen::Vector3d drift(uniform(p.seed, uk, 5), uniform(p.seed, uk, 6),
                                uniform(p.seed, uk, 7));
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = world_from_facing * R;
    T.translation() = p.pivot + p.drift_mm * drift - T.linear() * p.part_centre;
    poses.push_back(T);
  }
  return poses;
}

Scene posed_scene(const Scene& scene, const Eigen::Isometry3d& world_from_part) {
  Scene out = scene;
  nlohmann::json truth = nlohmann::json::parse(scene.truth_json, nullptr, false);
  if (truth.is_object()) {
    truth["world_from_part"] = json_util::to_json(world_from_part);
    out.truth_json = truth.dump();
  }
  const Eigen::Isometry3d part_from_world = world_from_part.inverse();
  for (auto& m : out.meshes) {
    m.mesh.transform(world_from_part);
    m.material.texture_from_world = m.material.texture_from_world * part_from_world;
  }
  for (auto& s : out.spheres) {
    s.centre = world_from_part * s.centre;
    s.material.texture_from_world = s.material.texture_from_world * part_from_world;
  }
  return out;
}

void apply_solid_texture(Scene& scene, const SolidTexture& texture) {
  for (auto& m : scene.meshes) m.material.solid = texture;
  for (auto& s : scene.spheres) s.material.solid = texture;
}

double rotation_angle(const Eigen::Matrix3d& R) {
  // atan2 of |axis * sin| and cos: accurate everywhere, unlike acos((tr - 1) / 2) near 0.
  const Eigen::Vector3d s(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return std::atan2(0.5 * s.norm(), 0.5 * (R.trace() - 1.0));
}

}  // namespace inspect3d::sim
