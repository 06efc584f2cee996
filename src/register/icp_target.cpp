// Preparing the ICP target (centred copy, normals, kd-tree) and the source (centred, subsampled).
#include <algorithm>
#include <cmath>
#include <span>

#include "inspect3d/cloud/normals.hpp"
#include "inspect3d/core/error.hpp"
#include "register/icp_internal.hpp"

namespace inspect3d::reg {
namespace {

// Mean of the listed positions, in double (relative to the cloud's origin).
Eigen::Vector3d local_mean(const PointCloud& cloud, const std::vector<size_t>& idx) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (size_t i : idx) sum += cloud.positions[i].cast<double>();
  return sum / static_cast<double>(idx.size());
}

// The cloud's own normals when it has them, else PCA normals (cloud module). Orientation does not
// matter to ICP (every normal term is squared or enters a covariance).
std::vector<Eigen::Vector3f> normals_of(const PointCloud& cloud, int neighbours) {
  if (cloud.has_normals()) return cloud.normals;
  PointCloud copy = cloud;
  cloud::NormalParams np;
  np.k = neighbours;
  cloud::estimate_normals(copy, np);
  return std::move(copy.normals);
}

// Deterministic pseudo-random subset of `count` of the indices (partial Fisher-Yates with
// splitmix64, so it is the same on every platform and standard library).
std::vector<size_t> subsample(std::vector<size_t> idx, size_t count, std::uint64_t seed) {
  if (count == 0 || count >= idx.size()) return idx;
  std::uint64_t state = seed;
  auto next = [&state]() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  };
  for (size_t i = 0; i < count; ++i) {
    const size_t j = i + static_cast<size_t>(next() % (idx.size() - i));
    std::swap(idx[i], idx[j]);
  }
  idx.resize(count);
  std::sort(idx.begin(), idx.end());  // memory order: better cache use in the passes
  return idx;
}

}  // namespace

IcpTarget::IcpTarget(const PointCloud& target, int normal_neighbours) {
  if (normal_neighbours < 3) {
    throw InputError("IcpTarget: normal_neighbours = " + std::to_string(normal_neighbours) +
                     " must be >= 3");
  }
  if (target.has_normals() && target.normals.size() != target.size()) {
    throw InputError("icp: target cloud has " + std::to_string(target.normals.size()) +
                     " normals for " + std::to_string(target.size()) + " points");
  }
  const std::vector<size_t> idx = usable_indices(target, "target");
  auto d = std::make_shared<Data>();
  const Eigen::Vector3d mean = local_mean(target, idx);
  d->centre = target.origin + mean;
  d->extent_mm = extent_of(target, idx);
  const std::vector<Eigen::Vector3f> normals = normals_of(target, normal_neighbours);
  d->points.reserve(idx.size());
  d->normals.reserve(idx.size());
  for (size_t i : idx) {
    d->points.push_back((target.positions[i].cast<double>() - mean).cast<float>());
    const Eigen::Vector3f& n = normals[i];
    d->normals.push_back(n.allFinite() && n.norm() > 0.5f ? n.normalized()
                                                          : Eigen::Vector3f::Constant(NAN));
  }
  d->tree = std::make_unique<cloud::KdTree>(std::span<const Eigen::Vector3f>(d->points));
  data_ = std::move(d);
}

const Eigen::Vector3d& IcpTarget::centre() const { return data_->centre; }
size_t IcpTarget::size() const { return data_->points.size(); }
double IcpTarget::extent_mm() const { return data_->extent_mm; }

IcpSource prepare_source(const PointCloud& source, const Eigen::Vector3d& centre,
                         const IcpParams& p) {
  if (source.has_normals() && source.normals.size() != source.size()) {
    throw InputError("icp: source cloud has " + std::to_string(source.normals.size()) +
                     " normals for " + std::to_string(source.size()) + " points");
  }
  std::vector<size_t> idx = usable_indices(source, "source");
  IcpSource s;
  s.usable = idx.size();
  s.extent_mm = extent_of(source, idx);
  idx = subsample(std::move(idx), p.max_source_points, p.seed);
  // origin - centre first: both may be ~1e7 mm, their difference is small and exact enough.
  const Eigen::Vector3d offset = source.origin - centre;
  s.points.reserve(idx.size());
  for (size_t i : idx) s.points.push_back(offset + source.positions[i].cast<double>());
  if (p.method == IcpMethod::Gicp) {
    const std::vector<Eigen::Vector3f> normals = normals_of(source, p.normal_neighbours);
    s.normals.reserve(idx.size());
    for (size_t i : idx) {
      const Eigen::Vector3d n = normals[i].cast<double>();
      s.normals.push_back(n.allFinite() && n.norm() > 0.5 ? n.normalized()
                                                          : Eigen::Vector3d::Constant(NAN));
    }
  }
  return s;
}

}  // namespace inspect3d::reg
