// Fusion of registered keyframes into one model: an inverse-variance weighted mean per voxel.
// Averaging the ~2-6 observations of a surface cell lowers the noise by their square root, which
// is how a 45 um scanner can give a model good to ~20 um.
#include <cmath>
#include <unordered_map>

#include "inspect3d/core/error.hpp"
#include "model_internal.hpp"

namespace inspect3d::reg {
namespace {

struct Cell {
  Eigen::Vector3d weighted_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
  double weight = 0.0;
  int keyframes = 0;
  int last_keyframe = -1;
};

std::uint64_t cell_key(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, double voxel) {
  // 21 bits per axis: 2 M cells, i.e. 200 m at 0.1 mm; parts here are < 1 m.
  const auto q = ((p - lo) / voxel).array().floor().cast<std::int64_t>();
  constexpr std::int64_t mask = (1 << 21) - 1;
  return static_cast<std::uint64_t>((q[0] & mask) | (q[1] & mask) << 21 | (q[2] & mask) << 42);
}

}  // namespace

PointCloud fuse_clouds(const std::vector<const PointCloud*>& clouds,
                       const std::vector<Eigen::Isometry3d>& model_from_cloud, double voxel) {
  if (!(voxel > 0.0)) throw InputError("model: fuse_voxel_mm must be > 0");
  Eigen::AlignedBox3d box;
  std::vector<std::vector<Eigen::Vector3d>> moved(clouds.size());
  for (size_t k = 0; k < clouds.size(); ++k) {
    const PointCloud& c = *clouds[k];
    for (size_t i = 0; i < c.size(); ++i) {
      if (!c.is_valid(i) || !c.positions[i].allFinite()) continue;
      moved[k].push_back(model_from_cloud[k] * (c.origin + c.positions[i].cast<double>()));
      box.extend(moved[k].back());
    }
  }
  PointCloud out;
  if (box.isEmpty()) return out;
  if ((box.sizes() / voxel).maxCoeff() >= double(1 << 21))
    throw InputError("model: the fused extent exceeds 2^21 voxels of fuse_voxel_mm per axis");
  std::unordered_map<std::uint64_t, Cell> cells;
  std::vector<std::uint64_t> order;  // first-seen order: deterministic output
  for (size_t k = 0; k < clouds.size(); ++k) {
    const PointCloud& c = *clouds[k];
    const ScalarField* sigma = c.scalar("uncertainty");
    size_t j = 0;
    for (size_t i = 0; i < c.size(); ++i) {
      if (!c.is_valid(i) || !c.positions[i].allFinite()) continue;
      const Eigen::Vector3d& p = moved[k][j++];
      const double s =
          sigma && std::isfinite(sigma->values[i]) && sigma->values[i] > 0 ? sigma->values[i] : 1.0;
      const auto [it, fresh] = cells.try_emplace(cell_key(p, box.min(), voxel));
      if (fresh) order.push_back(it->first);
      Cell& cell = it->second;
      const double w = 1.0 / (s * s);
      cell.weighted_sum += w * p;
      cell.weight += w;
      if (c.has_normals() && c.normals[i].allFinite())
        cell.normal_sum += model_from_cloud[k].linear() * c.normals[i].cast<double>();
      if (cell.last_keyframe != static_cast<int>(k)) {
        cell.keyframes++;
        cell.last_keyframe = static_cast<int>(k);
      }
    }
  }
  // Positions relative to the box centre: float keeps ~0.01 um on a 1 m part there.
  out.origin = box.center();
  out.resize(order.size());
  out.normals.assign(order.size(), Eigen::Vector3f::Zero());
  // Both fields exist before either is referenced: add_scalar may reallocate the field list.
  out.add_scalar("confidence");
  out.add_scalar("uncertainty");
  auto& confidence = out.scalar("confidence")->values;
  auto& fused_sigma = out.scalar("uncertainty")->values;
  for (size_t i = 0; i < order.size(); ++i) {
    const Cell& cell = cells[order[i]];
    out.positions[i] = (cell.weighted_sum / cell.weight - out.origin).cast<float>();
    const double nn = cell.normal_sum.norm();
    out.normals[i] = nn > 0 ? (cell.normal_sum / nn).cast<float>() : Eigen::Vector3f(NAN, NAN, NAN);
    confidence[i] = static_cast<float>(cell.keyframes);
    fused_sigma[i] = static_cast<float>(std::sqrt(1.0 / cell.weight));
  }
  return out;
}

}  // namespace inspect3d::reg
