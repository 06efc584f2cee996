// Voxel down-sampling for the geometry coarse registration. Private: the cloud module's voxel
// filter can replace it once it exists; this one only needs centroids and mean normals.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include "inspect3d/core/error.hpp"
#include "register/coarse_geometry_detail.hpp"

namespace inspect3d::reg::detail {
namespace {

// 21 bits per axis: +-1 M voxels, i.e. a 1 m part at 0.001 mm voxels or 20 m at 0.01 mm.
constexpr std::int64_t kAxisLimit = (1 << 20) - 1;

std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
  const auto u = [](std::int64_t v) { return static_cast<std::uint64_t>(v + kAxisLimit + 1); };
  return (u(x) << 42) | (u(y) << 21) | u(z);
}

struct Accumulator {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  int count = 0;
};

void check_input(const PointCloud& cloud, float voxel_mm, const char* which) {
  const std::string w(which);
  if (!(voxel_mm > 0.0f) || !std::isfinite(voxel_mm)) {
    throw InputError("coarse_from_geometry: voxel_mm must be > 0 (got " + std::to_string(voxel_mm) +
                     ")");
  }
  if (cloud.empty()) throw InputError("coarse_from_geometry: " + w + " cloud is empty");
  if (cloud.normals.size() != cloud.size()) {
    throw InputError("coarse_from_geometry: " + w +
                     " cloud has no normals (run cloud::estimate_normals first)");
  }
}

}  // namespace

Samples voxel_samples(const PointCloud& cloud, float voxel_mm, const char* which) {
  check_input(cloud, voxel_mm, which);
  const double inv = 1.0 / voxel_mm;
  std::unordered_map<std::uint64_t, Accumulator> cells;
  cells.reserve(cloud.size() / 16 + 16);
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.is_valid(i)) continue;
    const Eigen::Vector3f& p = cloud.positions[i];
    if (!p.allFinite()) {
      throw InputError("coarse_from_geometry: " + std::string(which) + " point " +
                       std::to_string(i) + " is valid but not finite");
    }
    const Eigen::Vector3f& n = cloud.normals[i];
    if (!n.allFinite()) continue;  // NaN normal = no neighbourhood (estimate_normals): skip
    const Eigen::Vector3d pd = p.cast<double>();
    const Eigen::Array3d c = (pd * inv).array().floor();
    if ((c.abs() > static_cast<double>(kAxisLimit)).any()) {
      throw InputError("coarse_from_geometry: " + std::string(which) +
                       " cloud spans more than 2^21 voxels of " + std::to_string(voxel_mm) +
                       " mm per axis");
    }
    Accumulator& a = cells[pack(static_cast<std::int64_t>(c.x()), static_cast<std::int64_t>(c.y()),
                                static_cast<std::int64_t>(c.z()))];
    a.sum += pd;
    a.normal += n.cast<double>();
    ++a.count;
  }
  std::vector<std::pair<std::uint64_t, const Accumulator*>> order;
  order.reserve(cells.size());
  for (const auto& [key, acc] : cells) order.emplace_back(key, &acc);
  std::sort(order.begin(), order.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  Samples s;
  std::vector<Eigen::Vector3d> centroids;
  for (const auto& [key, acc] : order) {
    const double nn = acc->normal.norm();
    if (nn <= 1e-9) continue;  // opposite normals cancelled: no usable orientation
    centroids.push_back(acc->sum / acc->count);
    s.normals.push_back((acc->normal / nn).cast<float>());
  }
  if (centroids.empty()) {
    throw InputError("coarse_from_geometry: " + std::string(which) +
                     " cloud has no valid point with a finite normal");
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& c : centroids) mean += c;
  mean /= static_cast<double>(centroids.size());
  for (const auto& c : centroids) s.points.push_back((c - mean).cast<float>());
  s.centre = cloud.origin + mean;
  return s;
}

}  // namespace inspect3d::reg::detail
