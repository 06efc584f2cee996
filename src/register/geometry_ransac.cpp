// Feature matching and 3-point RANSAC of the geometry coarse registration.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <nanoflann.hpp>

#include "inspect3d/register/kabsch.hpp"
#include "register/coarse_geometry_detail.hpp"

namespace inspect3d::reg::detail {
namespace {

// nanoflann adaptor over the descriptors (the index does not own them).
struct DescriptorSet {
  const std::vector<FpfhDescriptor>& d;
  [[nodiscard]] size_t kdtree_get_point_count() const { return d.size(); }
  [[nodiscard]] float kdtree_get_pt(size_t i, size_t dim) const { return d[i][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box& /*unused*/) const {
    return false;
  }
};
using DescriptorTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, DescriptorSet>,
                                        DescriptorSet, 33, std::uint32_t>;

std::vector<std::uint32_t> nearest_all(const std::vector<FpfhDescriptor>& query,
                                       const std::vector<FpfhDescriptor>& data) {
  const DescriptorSet set{data};
  DescriptorTree tree(33, set, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  std::vector<std::uint32_t> out(query.size(), 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, query.size(), 64),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t i = r.begin(); i != r.end(); ++i) {
                        std::uint32_t idx = 0;
                        float dist = 0.0f;
                        nanoflann::KNNResultSet<float, std::uint32_t> rs(1);
                        rs.init(&idx, &dist);
                        tree.findNeighbors(rs, query[i].data(), nanoflann::SearchParams(32));
                        out[i] = idx;
                      }
                    });
  return out;
}

// SplitMix64: a per-draw generator seeded by (seed, draw index), so the draws do not depend on
// how oneTBB splits the work.
std::uint64_t splitmix(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

int count_support(const Samples& s, const Samples& t, const std::vector<Correspondence>& corr,
                  const Eigen::Isometry3d& pose, float thr_sq) {
  const Eigen::Matrix3f R = pose.linear().cast<float>();
  const Eigen::Vector3f tr = pose.translation().cast<float>();
  int n = 0;
  for (const Correspondence& c : corr) {
    n += ((R * s.points[c.source] + tr) - t.points[c.target]).squaredNorm() <= thr_sq;
  }
  return n;
}

// One draw: three correspondences, the edge-length prior, a Kabsch fit, the support count.
Hypothesis draw(const Samples& s, const Samples& t, const std::vector<Correspondence>& corr,
                const GeometryCoarseParams& p, int iteration) {
  Hypothesis h;
  h.iteration = iteration;
  std::uint64_t state = p.seed * 0x100000001B3ull + static_cast<std::uint64_t>(iteration);
  Eigen::Vector3d a[3], b[3];
  std::uint32_t pick[3];
  for (int k = 0; k < 3; ++k) {
    pick[k] = static_cast<std::uint32_t>(splitmix(state) % corr.size());
    a[k] = s.points[corr[pick[k]].source].cast<double>();
    b[k] = t.points[corr[pick[k]].target].cast<double>();
  }
  if (pick[0] == pick[1] || pick[1] == pick[2] || pick[0] == pick[2]) return h;
  const double min_edge = 2.0 * p.voxel_mm;  // shorter edges fix the rotation poorly
  for (int k = 0; k < 3; ++k) {
    const double da = (a[k] - a[(k + 1) % 3]).norm(), db = (b[k] - b[(k + 1) % 3]).norm();
    if (da < min_edge || da < p.edge_length_ratio * db || db < p.edge_length_ratio * da) return h;
  }
  const auto pose = kabsch(a, b);
  if (!pose) return h;
  const float thr = p.inlier_voxels * p.voxel_mm;
  h.pose = *pose;
  h.support = count_support(s, t, corr, *pose, thr * thr);
  return h;
}

// Keeps the list sorted by support (then draw index) and free of near-duplicate poses.
void keep_best(std::vector<Hypothesis>& kept, const Hypothesis& h, const GeometryCoarseParams& p) {
  for (Hypothesis& k : kept) {
    if (!poses_differ(k.pose, h.pose, p)) {
      if (h.support > k.support) k = h;
      std::stable_sort(kept.begin(), kept.end(),
                       [](const auto& x, const auto& y) { return x.support > y.support; });
      return;
    }
  }
  kept.push_back(h);
  std::stable_sort(kept.begin(), kept.end(),
                   [](const auto& x, const auto& y) { return x.support > y.support; });
  if (static_cast<int>(kept.size()) > p.hypotheses) kept.pop_back();
}

int needed_draws(int support, size_t n, const GeometryCoarseParams& p) {
  const double w = static_cast<double>(support) / static_cast<double>(n);
  const double w3 = w * w * w;
  if (w3 <= 0.0) return p.max_iterations;
  if (w3 >= 1.0) return p.min_iterations;
  const double k = std::log(1.0 - p.confidence) / std::log(1.0 - w3);
  return static_cast<int>(std::clamp<double>(std::ceil(k), p.min_iterations, p.max_iterations));
}

}  // namespace

std::vector<Correspondence> match_descriptors(const std::vector<FpfhDescriptor>& source,
                                              const std::vector<FpfhDescriptor>& target,
                                              bool mutual) {
  std::vector<Correspondence> out;
  if (source.empty() || target.empty()) return out;
  const std::vector<std::uint32_t> s2t = nearest_all(source, target);
  std::vector<std::uint32_t> t2s;
  if (mutual) t2s = nearest_all(target, source);
  for (size_t i = 0; i < source.size(); ++i) {
    if (mutual && t2s[s2t[i]] != i) continue;
    out.push_back({static_cast<std::uint32_t>(i), s2t[i]});
  }
  return out;
}

std::vector<Hypothesis> ransac_hypotheses(const Samples& source, const Samples& target,
                                          const std::vector<Correspondence>& corr,
                                          const GeometryCoarseParams& params, int& iterations) {
  std::vector<Hypothesis> kept;
  iterations = 0;
  if (corr.size() < 3) return kept;
  constexpr int kBlock = 256;  // draws evaluated in parallel before the stop rule is re-checked
  int limit = std::max(params.min_iterations, 1);
  std::vector<Hypothesis> block(kBlock);
  while (iterations < limit && iterations < params.max_iterations) {
    const int n = std::min(kBlock, params.max_iterations - iterations);
    tbb::parallel_for(
        0, n, [&](int k) { block[k] = draw(source, target, corr, params, iterations + k); });
    for (int k = 0; k < n; ++k) {
      if (block[k].support >= 3) keep_best(kept, block[k], params);
    }
    iterations += n;
    if (!kept.empty()) limit = needed_draws(kept.front().support, corr.size(), params);
  }
  return kept;
}

bool poses_differ(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b,
                  const GeometryCoarseParams& params) {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  if (rotation_difference_rad(a, b) > params.ambiguity_rotation_deg * kDeg) return true;
  // Samples are centred, so the translation is the motion of the source centroid.
  return (a.translation() - b.translation()).norm() >
         params.ambiguity_translation_voxels * params.voxel_mm;
}

}  // namespace inspect3d::reg::detail
