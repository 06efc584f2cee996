// Correspondence search and Gauss-Newton normal equations of one ICP pass.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "register/icp_internal.hpp"

namespace inspect3d::reg {
namespace {

// Fixed block size: the partition, and so the order of floating-point sums, never depends on
// the number of threads (each block is summed serially, blocks are then added in index order).
constexpr size_t kBlock = 2048;

// Adds the rows J (k x 6) with weight matrix W (k x k) and residual r: H += J^T W J, b += J^T W r.
template <int K>
void add_rows(const Eigen::Matrix<double, K, 6>& J, const Eigen::Matrix<double, K, K>& W,
              const Eigen::Matrix<double, K, 1>& r, Matrix6d& H, Vector6d& b) {
  const Eigen::Matrix<double, 6, K> JtW = J.transpose() * W;
  H.noalias() += JtW * J;
  b.noalias() += JtW * r;
}

// Point-to-plane row (Low 2004, eq. 6): d(n.(R(w) y + t - q))/d(w, t) = [(y x n)^T, n^T].
Eigen::Matrix<double, 1, 6> plane_row(const Eigen::Vector3d& y, const Eigen::Vector3d& n) {
  Eigen::Matrix<double, 1, 6> J;
  J << y.cross(n).transpose(), n.transpose();
  return J;
}

// Point rows: d(R(w) y + t)/d(w, t) = [-[y]x, I].
Eigen::Matrix<double, 3, 6> point_rows(const Eigen::Vector3d& y) {
  Eigen::Matrix<double, 3, 6> J;
  J << -skew(y), Eigen::Matrix3d::Identity();
  return J;
}

// Segal et al. 2009, Sec. III-B: a point's covariance is eps along its normal, 1 across.
Eigen::Matrix3d plane_covariance(const Eigen::Vector3d& n, double eps) {
  return Eigen::Matrix3d::Identity() - (1.0 - eps) * n * n.transpose();
}

struct Pair {
  Eigen::Vector3d y;  ///< transformed source point (centred frame)
  Eigen::Vector3d q;  ///< matched target point
  Eigen::Vector3d n;  ///< target normal (may be NaN for point-to-point)
  size_t source_index = 0;
};

// Adds one matched pair to the block sums according to the method.
void add_pair(const Pair& p, const IcpSource& src, const Eigen::Matrix3d& R, const PassSettings& s,
              IcpSums& sums) {
  const Eigen::Vector3d r = p.y - p.q;
  const bool has_normal = p.n.allFinite();
  if (s.method != IcpMethod::PointToPoint && !has_normal) return;
  // Kernel argument: the Euclidean distance for point-to-point, the distance along the target
  // normal otherwise (GICP's dominant term, and a length in mm the kernel scale can refer to).
  const double e = s.method == IcpMethod::PointToPoint ? r.norm() : p.n.dot(r);
  const double w = robust_weight(s.kernel, e, s.kernel_scale_mm);
  if (s.method == IcpMethod::PointToPoint) {
    add_rows<3>(point_rows(p.y), w * Eigen::Matrix3d::Identity(), r, sums.H, sums.b);
  } else if (s.method == IcpMethod::PointToPlane) {
    add_rows<1>(plane_row(p.y, p.n), Eigen::Matrix<double, 1, 1>(w), Eigen::Matrix<double, 1, 1>(e),
                sums.H, sums.b);
  } else {
    const Eigen::Vector3d& ns = src.normals[p.source_index];
    if (!ns.allFinite()) return;
    const Eigen::Vector3d n_rot = R * ns;
    const Eigen::Matrix3d C =
        plane_covariance(p.n, s.gicp_epsilon) + plane_covariance(n_rot, s.gicp_epsilon);
    add_rows<3>(point_rows(p.y), w * C.inverse(), r, sums.H, sums.b);
  }
  if (s.with_plane_information && has_normal) {
    const Eigen::Matrix<double, 1, 6> J = plane_row(p.y, p.n);
    sums.H_plane.noalias() += w * J.transpose() * J;
  }
  sums.sum_y += p.y;
  sums.sum_y_sq += p.y.squaredNorm();
  sums.sum_e_sq += e * e;
  ++sums.matched;
}

// Greedy descent on the target's neighbour graph from `start`: moves to the nearest neighbour
// of the current point while that is closer to the query. Near the surface and from last
// iteration's match (a few sample spacings away at most) this ends at the nearest point or one
// a fraction of a spacing farther, which point-to-plane and GICP do not feel (their residual
// is measured to the tangent plane).
cloud::Neighbor walk_graph(const IcpTarget::Data& tgt, const Eigen::Vector3f& q,
                           std::uint32_t start) {
  constexpr int D = IcpTarget::Data::kGraphDegree;
  std::uint32_t cur = start;
  float best = (tgt.points[cur] - q).squaredNorm();
  for (int hop = 0; hop < 256; ++hop) {
    const std::uint32_t* nbs = &tgt.graph[static_cast<size_t>(cur) * D];
    std::uint32_t next = cur;
    for (int k = 0; k < D; ++k) {
      const float d = (tgt.points[nbs[k]] - q).squaredNorm();
      if (d < best) best = d, next = nbs[k];
    }
    if (next == cur) break;
    cur = next;
  }
  return {cur, best};
}

// The nearest target point of `q` for one pass, gated at max_sq: from the cell grid when the
// point's previous match bounds the search to half a cell (exact: the nearest lies within
// min(previous distance, gate)), else from the kd-tree. False when the pair is to be skipped.
bool nearest_target(const IcpTarget::Data& tgt, const Eigen::Vector3f& q, float max_sq,
                    std::uint32_t previous, cloud::Neighbor& nb) {
  const CellGrid& g = tgt.grid;
  if (previous != kNoMatch && !g.empty()) {
    const float prev_sq = (tgt.points[previous] - q).squaredNorm();
    const float r_sq = std::min(prev_sq, max_sq);
    const float half = 0.5f * g.cell;
    if (r_sq <= half * half) {
      if (grid_nearest(g, q, std::sqrt(r_sq), nb)) return true;
      // Nothing within the gate (or rounding hid the previous match itself at the gate).
      if (prev_sq > max_sq) return false;
      nb = {previous, prev_sq};
      return true;
    }
  }
  return tgt.tree->nearest(q, nb);
}

IcpSums linearize_block(const IcpTarget::Data& tgt, const IcpSource& src,
                        const Eigen::Isometry3d& T, const PassSettings& s, size_t begin, size_t end,
                        std::vector<std::uint32_t>& matches) {
  IcpSums sums;
  const float max_sq = static_cast<float>(s.max_distance_mm * s.max_distance_mm);
  const Eigen::Matrix3d R = T.linear();
  const bool walk = s.walk && !tgt.graph.empty();
  cloud::Neighbor nb;
  for (size_t i = begin; i < end; ++i) {
    Pair p;
    p.y = T * src.points[i];
    const Eigen::Vector3f yf = p.y.cast<float>();
    if (walk && matches[i] != kNoMatch) {
      nb = walk_graph(tgt, yf, matches[i]);
    } else if (!nearest_target(tgt, yf, max_sq, matches[i], nb)) {
      continue;
    }
    matches[i] = nb.index;
    if (nb.dist_sq > max_sq) continue;
    p.q = tgt.points[nb.index].cast<double>();
    p.n = tgt.normals[nb.index].cast<double>();
    p.source_index = i;
    add_pair(p, src, R, s, sums);
  }
  return sums;
}

}  // namespace

void IcpSums::add(const IcpSums& o) {
  H += o.H;
  b += o.b;
  H_plane += o.H_plane;
  sum_y += o.sum_y;
  sum_y_sq += o.sum_y_sq;
  sum_e_sq += o.sum_e_sq;
  matched += o.matched;
}

void add_anchors(IcpSums& sums, const std::vector<Eigen::Vector3d>& source_centred,
                 const std::vector<Eigen::Vector3d>& target_centred, const Eigen::Isometry3d& T,
                 double w) {
  for (size_t i = 0; i < source_centred.size(); ++i) {
    const Eigen::Vector3d y = T * source_centred[i];
    const Eigen::Matrix<double, 3, 6> J = point_rows(y);
    add_rows<3>(J, w * Eigen::Matrix3d::Identity(), y - target_centred[i], sums.H, sums.b);
    sums.H_plane.noalias() += w * J.transpose() * J;
  }
}

IcpSums linearize(const IcpTarget::Data& target, const IcpSource& source,
                  const Eigen::Isometry3d& centred_target_from_source, const PassSettings& s,
                  std::vector<std::uint32_t>& matches) {
  const size_t n = source.points.size();
  const size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<IcpSums> partial(blocks);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks), [&](const auto& range) {
    for (size_t b = range.begin(); b != range.end(); ++b) {
      partial[b] = linearize_block(target, source, centred_target_from_source, s, b * kBlock,
                                   std::min(n, (b + 1) * kBlock), matches);
    }
  });
  IcpSums total;
  for (const IcpSums& p : partial) total.add(p);  // block order: deterministic
  return total;
}

bool grid_nearest(const CellGrid& g, const Eigen::Vector3f& q, float radius, cloud::Neighbor& out) {
  // The 2 x 2 x 2 cells nearest to q cover the cube q +- cell / 2, hence the ball of `radius`.
  // Along each axis q lies in one of the two (its own, visited first) and is `gap` from the
  // other; a cell is skipped when its box is farther than the best distance so far.
  std::int64_t own[3], other[3];
  float gap_sq[3];
  for (int a = 0; a < 3; ++a) {
    const float f = q[a] * g.inv_cell;
    const float home = std::floor(f);
    const float frac = f - home;  // in [0, 1)
    own[a] = static_cast<std::int64_t>(home) + CellGrid::kOffset;
    other[a] = frac < 0.5f ? own[a] - 1 : own[a] + 1;
    const float gap = (frac < 0.5f ? frac : 1.0f - frac) * g.cell;
    gap_sq[a] = gap * gap;
    // Far outside the grid (cells are kept well inside the 21-bit range): no point is near.
    if (std::min(own[a], other[a]) < 0 || std::max(own[a], other[a]) >= 2 * CellGrid::kOffset)
      return false;
  }
  float best = radius * radius;
  bool found = false;
  for (int c = 0; c < 8; ++c) {
    const int sx = c & 1, sy = (c >> 1) & 1, sz = c >> 2;
    const float box_sq =
        (sx ? gap_sq[0] : 0.0f) + (sy ? gap_sq[1] : 0.0f) + (sz ? gap_sq[2] : 0.0f);
    if (box_sq > best) continue;
    const CellGrid::Entry* e = g.find(
        CellGrid::pack(sx ? other[0] : own[0], sy ? other[1] : own[1], sz ? other[2] : own[2]));
    if (e == nullptr) continue;
    const CellGrid::Point* p = g.points.data() + e->begin;
    for (std::uint32_t k = 0; k < e->count; ++k) {
      const float ex = p[k].x - q.x(), ey = p[k].y - q.y(), ez = p[k].z - q.z();
      const float d = ex * ex + ey * ey + ez * ez;
      if (d < best || (!found && d <= best)) best = d, out = {p[k].index, d}, found = true;
    }
  }
  return found;
}

void build_neighbour_graph(IcpTarget::Data& tgt) {
  constexpr int D = IcpTarget::Data::kGraphDegree;
  const size_t n = tgt.points.size();
  tgt.graph.assign(n * D, 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, kBlock), [&](const auto& range) {
    cloud::Neighbor nbs[D + 1];
    for (size_t i = range.begin(); i != range.end(); ++i) {
      const int found = tgt.tree->knn(tgt.points[i], D + 1, nbs);
      // nbs[0] is the point itself (or a duplicate); pad short rows with the point itself.
      for (int k = 0; k < D; ++k) {
        tgt.graph[i * D + k] = k + 1 < found ? nbs[k + 1].index : static_cast<std::uint32_t>(i);
      }
    }
  });
}

}  // namespace inspect3d::reg
