// Pose-graph optimization of the keyframe poses: dense Gauss-Newton with numeric Jacobians. A
// model has tens of keyframes, so the 6N x 6N normal equations are small; a sparse solver would
// only pay off at hundreds.
#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "model_internal.hpp"

namespace inspect3d::reg::detail {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

Eigen::Isometry3d exp_right(const Eigen::Isometry3d& T, const Vec6& xi) {
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  const double a = xi.head<3>().norm();
  if (a > 0) D.linear() = Eigen::AngleAxisd(a, xi.head<3>() / a).toRotationMatrix();
  D.translation() = xi.tail<3>();
  return T * D;
}

}  // namespace

Vec6 edge_error(const Eigen::Isometry3d& predicted, const Eigen::Isometry3d& measured,
                const Eigen::Vector3d& centre) {
  // predicted = exp(e) * measured, with exp(e) a rotation about `centre` plus a shift.
  const Eigen::Isometry3d E = predicted * measured.inverse();
  const Eigen::AngleAxisd aa(E.linear());
  Vec6 e;
  e.head<3>() = aa.angle() * aa.axis();
  e.tail<3>() = E * centre - centre;
  return e;
}

double optimize_pose_graph(std::vector<Eigen::Isometry3d>& T, const std::vector<ModelEdge>& edges,
                           const std::vector<Eigen::Vector3d>& centres, int iterations) {
  const int n = static_cast<int>(T.size());
  auto cost = [&](const std::vector<Eigen::Isometry3d>& P) {
    double c = 0.0;
    for (size_t k = 0; k < edges.size(); ++k) {
      const auto& e = edges[k];
      const Vec6 r = edge_error(P[e.to].inverse() * P[e.from], e.to_from_from, centres[k]);
      c += r.dot(e.information * r);
    }
    return c;
  };
  double current = cost(T);
  if (n < 2) return current;
  for (int it = 0; it < iterations; ++it) {
    const int dim = 6 * (n - 1);  // keyframe 0 is the gauge
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(dim, dim);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(dim);
    for (size_t k = 0; k < edges.size(); ++k) {
      const auto& e = edges[k];
      auto residual = [&](const Eigen::Isometry3d& Tto, const Eigen::Isometry3d& Tfrom) {
        return edge_error(Tto.inverse() * Tfrom, e.to_from_from, centres[k]);
      };
      const Vec6 r0 = residual(T[e.to], T[e.from]);
      Eigen::Matrix<double, 6, 12> J;
      constexpr double h = 1e-7;
      for (int j = 0; j < 6; ++j) {
        Vec6 d = Vec6::Zero();
        d[j] = h;
        J.col(j) = (residual(exp_right(T[e.to], d), T[e.from]) - r0) / h;
        J.col(6 + j) = (residual(T[e.to], exp_right(T[e.from], d)) - r0) / h;
      }
      const int blocks[2] = {e.to - 1, e.from - 1};
      for (int a = 0; a < 2; ++a) {
        if (blocks[a] < 0) continue;
        const auto Ja = J.middleCols<6>(6 * a);
        g.segment<6>(6 * blocks[a]) += Ja.transpose() * e.information * r0;
        for (int b = 0; b < 2; ++b) {
          if (blocks[b] < 0) continue;
          H.block<6, 6>(6 * blocks[a], 6 * blocks[b]) +=
              Ja.transpose() * e.information * J.middleCols<6>(6 * b);
        }
      }
    }
    // A small Levenberg damping keeps the step finite when a keyframe has one weak edge.
    H.diagonal().array() += 1e-9 * (H.diagonal().array().abs().maxCoeff() + 1.0);
    const Eigen::VectorXd step = H.ldlt().solve(-g);
    if (!step.allFinite()) break;
    std::vector<Eigen::Isometry3d> next = T;
    for (int i = 1; i < n; ++i) next[i] = exp_right(T[i], step.segment<6>(6 * (i - 1)));
    const double c = cost(next);
    if (!(c < current)) break;
    const bool small = current - c < 1e-12 * (1.0 + current);
    T = std::move(next);
    current = c;
    if (small) break;
  }
  return current;
}

}  // namespace inspect3d::reg::detail
