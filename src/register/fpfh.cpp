#include "inspect3d/register/fpfh.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "inspect3d/core/error.hpp"

namespace inspect3d::reg {
namespace {

constexpr float kPi = 3.14159265358979323846f;
constexpr int kBins = 11;

int bin(float value, float lo, float hi) {
  const int b = static_cast<int>(std::floor(kBins * (value - lo) / (hi - lo)));
  return std::clamp(b, 0, kBins - 1);
}

// Simplified Point Feature Histogram (Rusu 2009 Sec. IV, step 1): the pair features of the query
// point with each neighbour, binned, each histogram normalized to sum 100 (as PCL/Open3D do).
FpfhDescriptor spfh(std::span<const Eigen::Vector3f> points,
                    std::span<const Eigen::Vector3f> normals, std::uint32_t i,
                    const std::vector<cloud::Neighbor>& nbrs) {
  FpfhDescriptor h{};
  int used = 0;
  for (const cloud::Neighbor& nb : nbrs) {
    if (nb.index == i) continue;
    const Eigen::Vector4f f =
        pair_features(points[i], normals[i], points[nb.index], normals[nb.index]);
    if (f[3] == 0.0f) continue;
    h[bin(f[0], -kPi, kPi)] += 1.0f;
    h[kBins + bin(f[1], -1.0f, 1.0f)] += 1.0f;
    h[2 * kBins + bin(f[2], -1.0f, 1.0f)] += 1.0f;
    ++used;
  }
  if (used > 0) {
    for (float& v : h) v *= 100.0f / static_cast<float>(used);
  }
  return h;
}

// Rusu 2009 eq. (4): FPFH(p) = SPFH(p) + 1/k sum_k SPFH(p_k) / w_k, w_k = distance to p_k. Each of
// the three sub-histograms of the weighted sum is rescaled to 100 so that both terms weigh alike.
FpfhDescriptor combine(const std::vector<FpfhDescriptor>& s, std::uint32_t i,
                       const std::vector<cloud::Neighbor>& nbrs) {
  using Hist = Eigen::Array<float, 33, 1>;
  Hist sum = Hist::Zero();
  for (const cloud::Neighbor& nb : nbrs) {
    if (nb.index == i || nb.dist_sq <= 0.0f) continue;
    sum += Eigen::Map<const Hist>(s[nb.index].data()) / std::sqrt(nb.dist_sq);
  }
  FpfhDescriptor out = s[i];
  for (int sub = 0; sub < 3; ++sub) {
    const float total = sum.segment<kBins>(sub * kBins).sum();
    if (total <= 0.0f) continue;
    for (int b = sub * kBins; b < (sub + 1) * kBins; ++b) out[b] += sum[b] * (100.0f / total);
  }
  return out;
}

}  // namespace

Eigen::Vector4f pair_features(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1,
                              const Eigen::Vector3f& p2, const Eigen::Vector3f& n2) {
  Eigen::Vector3f d = p2 - p1;
  const float dist = d.norm();
  if (dist == 0.0f) return Eigen::Vector4f::Zero();
  // Source = the point whose normal is closer to the connecting line (Rusu 2009 eq. (1)), so the
  // features do not depend on the order of the pair.
  Eigen::Vector3f ns = n1, nt = n2;
  float alpha_line = n1.dot(d) / dist;
  const float other = n2.dot(d) / dist;
  if (std::fabs(alpha_line) < std::fabs(other)) {  // acos is decreasing: larger angle
    std::swap(ns, nt);
    d = -d;
    alpha_line = -other;
  }
  // Darboux frame u = ns, v = d x u, w = u x v (eq. (1)); features of eq. (2).
  Eigen::Vector3f v = d.cross(ns);
  const float vn = v.norm();
  if (vn == 0.0f) return Eigen::Vector4f::Zero();
  v /= vn;
  const Eigen::Vector3f w = ns.cross(v);
  const float theta = std::atan2(w.dot(nt), ns.dot(nt));
  return {theta, v.dot(nt), alpha_line, dist};
}

std::vector<FpfhDescriptor> compute_fpfh(std::span<const Eigen::Vector3f> points,
                                         std::span<const Eigen::Vector3f> normals,
                                         const cloud::KdTree& tree, const FpfhParams& params) {
  if (!(params.radius_mm > 0.0f) || normals.size() != points.size()) {
    throw InputError("compute_fpfh: radius_mm must be > 0 (got " +
                     std::to_string(params.radius_mm) + ") and one normal per point");
  }
  const size_t n = points.size();
  std::vector<std::vector<cloud::Neighbor>> nbrs(n);
  std::vector<FpfhDescriptor> s(n), out(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 64), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      tree.radius(points[i], params.radius_mm, nbrs[i]);
      if (static_cast<int>(nbrs[i].size()) > params.max_neighbors + 1) {
        nbrs[i].resize(static_cast<size_t>(params.max_neighbors + 1));  // nearest first
      }
      s[i] = spfh(points, normals, static_cast<std::uint32_t>(i), nbrs[i]);
    }
  });
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 64), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      out[i] = combine(s, static_cast<std::uint32_t>(i), nbrs[i]);
    }
  });
  return out;
}

std::vector<FpfhDescriptor> compute_fpfh(const PointCloud& cloud, const FpfhParams& params) {
  if (cloud.empty()) throw InputError("compute_fpfh: empty cloud");
  if (cloud.normals.size() != cloud.size()) {
    throw InputError("compute_fpfh: cloud has no normals (run cloud::estimate_normals first)");
  }
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.is_valid(i) || !cloud.positions[i].allFinite() || !cloud.normals[i].allFinite()) {
      throw InputError("compute_fpfh: point " + std::to_string(i) +
                       " is invalid or has a non-finite position/normal");
    }
  }
  const cloud::KdTree tree(cloud.positions);
  return compute_fpfh(cloud.positions, cloud.normals, tree, params);
}

}  // namespace inspect3d::reg
