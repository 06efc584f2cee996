// Feature matching and 3-point RANSAC of the geometry coarse registration.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "inspect3d/register/kabsch.hpp"
#include "register/coarse_geometry_detail.hpp"

namespace inspect3d::reg::detail {
namespace {

// Exact nearest neighbours both ways from one distance matrix, |a|^2 + |b|^2 - 2 a.b, computed by
// blocks of source rows with a matrix product (Eigen's GEMM): cheaper than a 33-D kd-tree, whose
// pruning fails in that many dimensions. Ties go to the lower index (deterministic).
struct NearestBothWays {
  std::vector<std::uint32_t> s2t, t2s;
};

using DescMatrix = Eigen::Matrix<float, Eigen::Dynamic, 33, Eigen::RowMajor>;

DescMatrix to_matrix(const std::vector<FpfhDescriptor>& d) {
  DescMatrix m(static_cast<Eigen::Index>(d.size()), 33);
  for (size_t i = 0; i < d.size(); ++i) {
    m.row(static_cast<Eigen::Index>(i)) =
        Eigen::Map<const Eigen::Matrix<float, 1, 33>>(d[i].data());
  }
  return m;
}

NearestBothWays nearest_both_ways(const std::vector<FpfhDescriptor>& source,
                                  const std::vector<FpfhDescriptor>& target) {
  const DescMatrix S = to_matrix(source), T = to_matrix(target);
  const Eigen::VectorXf s2 = S.rowwise().squaredNorm(), t2 = T.rowwise().squaredNorm();
  const Eigen::Index ns = S.rows(), nt = T.rows();
  constexpr Eigen::Index kRows = 256;
  const Eigen::Index blocks = (ns + kRows - 1) / kRows;
  NearestBothWays out{std::vector<std::uint32_t>(ns), {}};
  // Per block: the best source row for every target column; merged in block order afterwards.
  std::vector<Eigen::VectorXf> col_best(blocks);
  std::vector<Eigen::VectorXi> col_arg(blocks);
  tbb::parallel_for(Eigen::Index{0}, blocks, [&](Eigen::Index b) {
    const Eigen::Index r0 = b * kRows, rows = std::min(kRows, ns - r0);
    Eigen::MatrixXf d = -2.0f * (S.middleRows(r0, rows) * T.transpose());
    d.colwise() += s2.segment(r0, rows);
    d.rowwise() += t2.transpose();
    col_best[b].setConstant(nt, std::numeric_limits<float>::max());
    col_arg[b].setZero(nt);
    std::vector<float> row_best(rows, std::numeric_limits<float>::max());
    for (Eigen::Index c = 0; c < nt; ++c) {  // one contiguous pass serves both directions
      const float* col = d.col(c).data();
      for (Eigen::Index r = 0; r < rows; ++r) {
        if (col[r] < row_best[r]) {
          row_best[r] = col[r];
          out.s2t[r0 + r] = static_cast<std::uint32_t>(c);
        }
        if (col[r] < col_best[b][c]) {
          col_best[b][c] = col[r];
          col_arg[b][c] = static_cast<int>(r0 + r);
        }
      }
    }
  });
  out.t2s.assign(nt, 0);
  for (Eigen::Index c = 0; c < nt; ++c) {
    float best = std::numeric_limits<float>::max();
    for (Eigen::Index b = 0; b < blocks; ++b) {
      if (col_best[b][c] < best) {
        best = col_best[b][c];
        out.t2s[c] = static_cast<std::uint32_t>(col_arg[b][c]);
      }
    }
  }
  return out;
}

// The `max_points` descriptors farthest (L2) from the mean histogram, in index order; ties go to
// the lower index, so the choice is deterministic.
std::vector<std::uint32_t> distinctive(const std::vector<FpfhDescriptor>& d, int max_points) {
  std::vector<std::uint32_t> idx(d.size());
  for (size_t i = 0; i < d.size(); ++i) idx[i] = static_cast<std::uint32_t>(i);
  if (max_points <= 0 || d.size() <= static_cast<size_t>(max_points)) return idx;
  using Hist = Eigen::Array<float, 33, 1>;
  Hist mean = Hist::Zero();
  for (const auto& h : d) mean += Eigen::Map<const Hist>(h.data());
  mean /= static_cast<float>(d.size());
  std::vector<float> dist(d.size());
  for (size_t i = 0; i < d.size(); ++i) {
    dist[i] = (Eigen::Map<const Hist>(d[i].data()) - mean).matrix().squaredNorm();
  }
  std::stable_sort(idx.begin(), idx.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return dist[a] > dist[b]; });
  idx.resize(static_cast<size_t>(max_points));
  std::sort(idx.begin(), idx.end());
  return idx;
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
                                              bool mutual, int max_points) {
  std::vector<Correspondence> out;
  if (source.empty() || target.empty()) return out;
  const std::vector<std::uint32_t> si = distinctive(source, max_points);
  const std::vector<std::uint32_t> ti = distinctive(target, max_points);
  std::vector<FpfhDescriptor> sd, td;
  for (std::uint32_t i : si) sd.push_back(source[i]);
  for (std::uint32_t i : ti) td.push_back(target[i]);
  const NearestBothWays nn = nearest_both_ways(sd, td);
  for (size_t i = 0; i < sd.size(); ++i) {
    if (mutual && nn.t2s[nn.s2t[i]] != i) continue;
    out.push_back({si[i], ti[nn.s2t[i]]});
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
