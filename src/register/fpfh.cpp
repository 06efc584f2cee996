#include "inspect3d/register/fpfh.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <nanoflann.hpp>

#include "inspect3d/core/error.hpp"

namespace inspect3d::reg {
namespace {

constexpr float kPi = 3.14159265358979323846f;
constexpr int kBins = 11;

// atan2 by a 7th-order odd polynomial on [0, 1] (max error 2.1e-4 rad) plus octant folding:
// libm's atan2f was 13 % of the FPFH time, and 11 bins over 2 pi need nowhere near its precision.
float fast_atan2(float y, float x) {
  const float ax = std::fabs(x), ay = std::fabs(y);
  const float hi = std::max(ax, ay);
  if (hi == 0.0f) return 0.0f;
  const float a = std::min(ax, ay) / hi, s = a * a;
  float r = ((-0.0464964749f * s + 0.15931422f) * s - 0.327622764f) * s * a + a;
  if (ay > ax) r = 0.5f * kPi - r;
  if (x < 0.0f) r = kPi - r;
  return y < 0.0f ? -r : r;
}

// nanoflann over the points (unsorted radius search: the neighbours' order does not matter
// unless more than max_neighbors must be cut, and then nth_element does).
struct PointSet {
  std::span<const Eigen::Vector3f> p;
  [[nodiscard]] size_t kdtree_get_point_count() const { return p.size(); }
  [[nodiscard]] float kdtree_get_pt(size_t i, size_t d) const {
    return p[i][static_cast<Eigen::Index>(d)];
  }
  template <class Box>
  bool kdtree_get_bbox(Box& /*unused*/) const {
    return false;
  }
};
using PointTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointSet>,
                                                      PointSet, 3, std::uint32_t>;

using Neighbor = std::pair<std::uint32_t, float>;  ///< index, squared distance

int bin(float value, float lo, float hi) {
  const int b = static_cast<int>(std::floor(kBins * (value - lo) / (hi - lo)));
  return std::clamp(b, 0, kBins - 1);
}

// Simplified Point Feature Histogram (Rusu 2009 Sec. IV, step 1): the pair features of the query
// point with each neighbour, binned, each histogram normalized to sum 100 (as PCL/Open3D do).
FpfhDescriptor spfh(std::span<const Eigen::Vector3f> points,
                    std::span<const Eigen::Vector3f> normals, std::uint32_t i,
                    const std::vector<Neighbor>& nbrs) {
  FpfhDescriptor h{};
  int used = 0;
  for (const Neighbor& nb : nbrs) {
    if (nb.first == i) continue;
    const Eigen::Vector4f f =
        pair_features(points[i], normals[i], points[nb.first], normals[nb.first]);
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
                       const std::vector<Neighbor>& nbrs) {
  using Hist = Eigen::Array<float, 33, 1>;
  Hist sum = Hist::Zero();
  for (const Neighbor& nb : nbrs) {
    if (nb.first == i || nb.second <= 0.0f) continue;
    sum += Eigen::Map<const Hist>(s[nb.first].data()) / std::sqrt(nb.second);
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
  const float theta = fast_atan2(w.dot(nt), ns.dot(nt));
  return {theta, v.dot(nt), alpha_line, dist};
}

std::vector<FpfhDescriptor> compute_fpfh(std::span<const Eigen::Vector3f> points,
                                         std::span<const Eigen::Vector3f> normals,
                                         const FpfhParams& params) {
  if (!(params.radius_mm > 0.0f) || normals.size() != points.size()) {
    throw InputError("compute_fpfh: radius_mm must be > 0 (got " +
                     std::to_string(params.radius_mm) + ") and one normal per point");
  }
  const size_t n = points.size();
  const PointSet set{points};
  PointTree tree(3, set, nanoflann::KDTreeSingleIndexAdaptorParams(12));
  tree.buildIndex();
  const float r2 = params.radius_mm * params.radius_mm;
  const size_t keep = static_cast<size_t>(std::max(params.max_neighbors, 0)) + 1;  // + itself
  std::vector<std::vector<Neighbor>> nbrs(n);
  std::vector<FpfhDescriptor> s(n), out(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 64), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      std::vector<Neighbor>& nb = nbrs[i];
      tree.radiusSearch(points[i].data(), r2, nb, nanoflann::SearchParams(32, 0.0f, false));
      if (nb.size() > keep) {
        const auto closer = [](const Neighbor& a, const Neighbor& b) {
          return a.second < b.second || (a.second == b.second && a.first < b.first);
        };
        std::nth_element(nb.begin(), nb.begin() + static_cast<std::ptrdiff_t>(keep), nb.end(),
                         closer);
        nb.resize(keep);
      }
      s[i] = spfh(points, normals, static_cast<std::uint32_t>(i), nb);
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
  return compute_fpfh(cloud.positions, cloud.normals, params);
}

}  // namespace inspect3d::reg
