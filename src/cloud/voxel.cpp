#include "inspect3d/cloud/voxel.hpp"

#include <tbb/parallel_sort.h>

#include <cmath>
#include <limits>
#include <span>
#include <sstream>

#include "cloud/cloud_checks.hpp"

namespace inspect3d::cloud {
namespace {

struct Grid {
  Eigen::Vector3d min;
  double inv_voxel = 1.0;
  std::uint64_t nx = 1, ny = 1;
};

// The grid over the usable points' bounding box; refuses when nx * ny * nz overflows 64 bits.
Grid make_grid(const PointCloud& cloud, double voxel_mm) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!detail::usable(cloud, i)) continue;
    lo = lo.cwiseMin(cloud.positions[i].cast<double>());
    hi = hi.cwiseMax(cloud.positions[i].cast<double>());
  }
  if (!lo.allFinite()) throw InputError("voxel_downsample: the cloud has no valid point");
  Grid g{lo, 1.0 / voxel_mm};
  std::uint64_t total = 1;
  std::uint64_t n[3] = {1, 1, 1};
  for (int a = 0; a < 3; ++a) {
    const double cells = std::floor((hi[a] - lo[a]) * g.inv_voxel) + 1.0;
    const bool fits = cells < 0x1p63 && static_cast<std::uint64_t>(cells) <=
                                            std::numeric_limits<std::uint64_t>::max() / total;
    if (!fits) {
      std::ostringstream os;
      os << "voxel_downsample: voxel_mm = " << voxel_mm << " on a bounding box of "
         << (hi - lo).transpose() << " mm needs more than 2^64 voxels";
      throw InputError(os.str());
    }
    n[a] = static_cast<std::uint64_t>(cells);
    total *= n[a];
  }
  g.nx = n[0];
  g.ny = n[1];
  return g;
}

std::uint64_t key_of(const Grid& g, const Eigen::Vector3f& p) {
  const Eigen::Vector3d c = ((p.cast<double>() - g.min) * g.inv_voxel).array().floor();
  const auto ix = static_cast<std::uint64_t>(c.x()), iy = static_cast<std::uint64_t>(c.y()),
             iz = static_cast<std::uint64_t>(c.z());
  return ix + g.nx * (iy + g.ny * iz);
}

// Accumulates one voxel; offsets from the voxel's first point keep the sums small (double).
struct VoxelSum {
  const PointCloud& cloud;
  std::vector<double> scalar_sum;
  std::vector<std::uint32_t> scalar_n;

  void write(std::span<const std::pair<std::uint64_t, std::uint32_t>> members, VoxelMode mode,
             VoxelResult& out);
};

void VoxelSum::write(std::span<const std::pair<std::uint64_t, std::uint32_t>> members,
                     VoxelMode mode, VoxelResult& out) {
  const Eigen::Vector3d base = cloud.positions[members[0].second].cast<double>();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), nsum = Eigen::Vector3d::Zero();
  Eigen::Vector3d rgb = Eigen::Vector3d::Zero();
  std::fill(scalar_sum.begin(), scalar_sum.end(), 0.0);
  std::fill(scalar_n.begin(), scalar_n.end(), 0u);
  for (const auto& [key, i] : members) {
    sum += cloud.positions[i].cast<double>() - base;
    if (cloud.has_normals() && cloud.normals[i].allFinite())
      nsum += cloud.normals[i].cast<double>();
    if (cloud.has_colors())
      rgb += Eigen::Vector3d(cloud.colors[i][0], cloud.colors[i][1], cloud.colors[i][2]);
    for (size_t s = 0; s < cloud.scalars.size(); ++s) {
      const float v = cloud.scalars[s].values[i];
      if (std::isfinite(v)) {
        scalar_sum[s] += v;
        ++scalar_n[s];
      }
    }
  }
  const double n = static_cast<double>(members.size());
  const Eigen::Vector3d mean = base + sum / n;
  std::uint32_t nearest = members[0].second;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [key, i] : members) {
    const double d = (cloud.positions[i].cast<double>() - mean).squaredNorm();
    if (d < best) best = d, nearest = i;  // first on ties: deterministic
  }
  out.representative.push_back(nearest);
  out.count.push_back(static_cast<std::uint32_t>(members.size()));
  PointCloud& o = out.cloud;
  if (mode == VoxelMode::kBarycentric) {
    o.positions.push_back(cloud.positions[nearest]);
    if (cloud.has_normals()) o.normals.push_back(cloud.normals[nearest]);
    if (cloud.has_colors()) o.colors.push_back(cloud.colors[nearest]);
    for (size_t s = 0; s < cloud.scalars.size(); ++s) {
      o.scalars[s].values.push_back(cloud.scalars[s].values[nearest]);
    }
    return;
  }
  o.positions.push_back(mean.cast<float>());
  if (cloud.has_normals()) {
    const double len = nsum.norm();
    o.normals.push_back(len > 0.0 ? Eigen::Vector3f((nsum / len).cast<float>())
                                  : Eigen::Vector3f::Constant(std::nanf("")));
  }
  if (cloud.has_colors()) {
    const Eigen::Vector3d c = (rgb / n).array().round();
    o.colors.push_back({static_cast<std::uint8_t>(c[0]), static_cast<std::uint8_t>(c[1]),
                        static_cast<std::uint8_t>(c[2])});
  }
  for (size_t s = 0; s < cloud.scalars.size(); ++s) {
    o.scalars[s].values.push_back(scalar_n[s] ? static_cast<float>(scalar_sum[s] / scalar_n[s])
                                              : std::nanf(""));
  }
}

}  // namespace

VoxelResult voxel_downsample(const PointCloud& cloud, const VoxelParams& params) {
  detail::check_cloud(cloud, "voxel_downsample");
  detail::check_param("voxel_downsample", "voxel_mm", params.voxel_mm, 0.0);
  if (params.voxel_mm == 0.0) throw InputError("voxel_downsample: voxel_mm = 0 (must be > 0)");
  detail::check_param("voxel_downsample", "min_points", params.min_points, 1);
  const Grid grid = make_grid(cloud, params.voxel_mm);
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
  keyed.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (detail::usable(cloud, i)) {
      keyed.emplace_back(key_of(grid, cloud.positions[i]), static_cast<std::uint32_t>(i));
    }
  }
  tbb::parallel_sort(keyed.begin(), keyed.end());  // (key, index): a total order
  VoxelResult out;
  out.cloud.origin = cloud.origin;
  for (const auto& s : cloud.scalars) out.cloud.scalars.push_back({s.name, {}});
  VoxelSum acc{cloud, std::vector<double>(cloud.scalars.size()),
               std::vector<std::uint32_t>(cloud.scalars.size())};
  for (size_t b = 0; b < keyed.size();) {
    size_t e = b + 1;
    while (e < keyed.size() && keyed[e].first == keyed[b].first) ++e;
    if (e - b >= static_cast<size_t>(params.min_points)) {
      acc.write(std::span(keyed).subspan(b, e - b), params.mode, out);
    }
    b = e;
  }
  out.cloud.width = static_cast<int>(out.cloud.positions.size());
  return out;
}

}  // namespace inspect3d::cloud
