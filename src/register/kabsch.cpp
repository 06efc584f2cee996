#include "inspect3d/register/kabsch.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <random>

namespace inspect3d::reg {
namespace {

// Smallest-to-largest singular value ratio below which the cross-covariance does not fix a
// rotation (collinear points): the fit would be noise.
constexpr double kDegenerateRatio = 1e-9;

bool edges_agree(const Eigen::Vector3d* s, const Eigen::Vector3d* t, double ratio,
                 double min_edge) {
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3;
    const double ds = (s[a] - s[b]).norm();
    const double dt = (t[a] - t[b]).norm();
    if (ds < min_edge || dt < min_edge) return false;
    if (ds < ratio * dt || dt < ratio * ds) return false;
  }
  return true;
}

// Number of samples so that one is all-inlier with probability `confidence` (Fischler & Bolles).
int needed_iterations(double inlier_fraction, double confidence, int max_iterations) {
  const double w3 = inlier_fraction * inlier_fraction * inlier_fraction;
  if (w3 <= 0.0) return max_iterations;
  if (w3 >= 1.0) return 1;
  const double n = std::log(1.0 - confidence) / std::log(1.0 - w3);
  return static_cast<int>(std::min<double>(max_iterations, std::ceil(n)));
}

}  // namespace

std::optional<Eigen::Isometry3d> kabsch(std::span<const Eigen::Vector3d> source,
                                        std::span<const Eigen::Vector3d> target,
                                        std::span<const double> weights) {
  const size_t n = std::min(source.size(), target.size());
  if (n < 3) return std::nullopt;
  Eigen::Vector3d cs = Eigen::Vector3d::Zero(), ct = Eigen::Vector3d::Zero();
  double wsum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    cs += w * source[i];
    ct += w * target[i];
    wsum += w;
  }
  if (!(wsum > 0.0)) return std::nullopt;
  cs /= wsum;
  ct /= wsum;
  // Cross-covariance of the centred pairs (Umeyama 1991, eq. 38), all in double.
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    H += w * (target[i] - ct) * (source[i] - cs).transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d sv = svd.singularValues();
  if (!(sv(0) > 0.0) || sv(1) < kDegenerateRatio * sv(0)) return std::nullopt;
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  // Reflection guard: force det(R) = +1 (Umeyama eq. 39).
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) D(2, 2) = -1.0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = svd.matrixU() * D * svd.matrixV().transpose();
  T.translation() = ct - T.linear() * cs;
  return T;
}

std::vector<int> pair_inliers(std::span<const Eigen::Vector3d> source,
                              std::span<const Eigen::Vector3d> target,
                              const Eigen::Isometry3d& target_from_source, double threshold_mm,
                              double* rmse_mm) {
  std::vector<int> inliers;
  double sum_sq = 0.0;
  const double thr_sq = threshold_mm * threshold_mm;
  for (size_t i = 0; i < source.size(); ++i) {
    const double d2 = (target_from_source * source[i] - target[i]).squaredNorm();
    if (d2 <= thr_sq) {
      inliers.push_back(static_cast<int>(i));
      sum_sq += d2;
    }
  }
  if (rmse_mm) *rmse_mm = inliers.empty() ? 0.0 : std::sqrt(sum_sq / inliers.size());
  return inliers;
}

KabschRansacResult kabsch_ransac(std::span<const Eigen::Vector3d> source,
                                 std::span<const Eigen::Vector3d> target,
                                 const KabschRansacParams& params) {
  KabschRansacResult best;
  const int n = static_cast<int>(std::min(source.size(), target.size()));
  if (n < 3) return best;
  std::mt19937_64 rng(params.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  int limit = params.max_iterations;
  size_t best_count = 0;
  Eigen::Isometry3d best_pose = Eigen::Isometry3d::Identity();
  for (int it = 0; it < limit; ++it) {
    const int i = pick(rng), j = pick(rng), k = pick(rng);
    best.iterations = it + 1;
    if (i == j || j == k || i == k) continue;
    const Eigen::Vector3d s[3] = {source[i], source[j], source[k]};
    const Eigen::Vector3d t[3] = {target[i], target[j], target[k]};
    if (!edges_agree(s, t, params.edge_length_ratio, params.min_edge_mm)) continue;
    const auto pose = kabsch(s, t);
    if (!pose) continue;
    const size_t count = pair_inliers(source, target, *pose, params.inlier_threshold_mm).size();
    if (count > best_count) {
      best_count = count;
      best_pose = *pose;
      limit = std::min(limit, needed_iterations(static_cast<double>(count) / n, params.confidence,
                                                params.max_iterations));
    }
  }
  if (best_count < 3) return best;
  // Least-squares refit on the consensus; re-select once, since the 3-point pose is noisier.
  for (int pass = 0; pass < 2; ++pass) {
    const std::vector<int> in = pair_inliers(source, target, best_pose, params.inlier_threshold_mm);
    std::vector<Eigen::Vector3d> s, t;
    for (int idx : in) {
      s.push_back(source[idx]);
      t.push_back(target[idx]);
    }
    if (const auto refit = kabsch(s, t)) best_pose = *refit;
  }
  best.target_from_source = best_pose;
  best.inliers =
      pair_inliers(source, target, best_pose, params.inlier_threshold_mm, &best.inlier_rmse_mm);
  best.found = best.inliers.size() >= 3;
  return best;
}

double rotation_difference_rad(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  // Through the quaternion, 2 atan2(|v|, |w|): accurate for tiny angles, where the usual
  // acos((trace - 1) / 2) bottoms out at ~2e-8 rad.
  const Eigen::Quaterniond q(a.linear().transpose() * b.linear());
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

}  // namespace inspect3d::reg
