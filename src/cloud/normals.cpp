#include "inspect3d/cloud/normals.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "cloud/cloud_checks.hpp"

namespace inspect3d::cloud {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr size_t kGrain = 1024;

// Sums of offsets d = p_j - p_i from the query point (double): the covariance is
// sum(d d^T)/n - mean mean^T, which keeps its digits because |d| is a neighbourhood size.
struct Moments {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  int n = 0;

  void add(const Eigen::Vector3f& p, const Eigen::Vector3f& centre) {
    const Eigen::Vector3d d = p.cast<double>() - centre.cast<double>();
    sum += d;
    outer.noalias() += d * d.transpose();
    ++n;
  }
  [[nodiscard]] Eigen::Matrix3d covariance() const {
    const Eigen::Vector3d mean = sum / n;
    return outer / n - mean * mean.transpose();
  }
};

struct Pca {
  Eigen::Vector3d normal = Eigen::Vector3d::Constant(std::nan(""));
  double curvature = std::nan("");
};

// Normal = eigenvector of the smallest eigenvalue; curvature = lambda0 / (l0 + l1 + l2)
// (surface variation, Pauly et al. 2002). Fewer than 3 points or a degenerate (collinear or
// coincident) neighbourhood has no plane: NaN.
Pca pca(const Moments& m) {
  Pca out;
  if (m.n < 3) return out;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m.covariance());
  if (eig.info() != Eigen::Success) return out;
  const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(0.0);
  const double total = lambda.sum();
  if (!(total > 0.0) || !(lambda[1] > 1e-12 * total)) return out;  // a line or a single point
  out.normal = eig.eigenvectors().col(0);
  out.curvature = lambda[0] / total;
  return out;
}

// Flips n so that it points from the world point origin + p towards the viewpoint (double).
Eigen::Vector3f oriented(const Eigen::Vector3d& n, const Eigen::Vector3f& p,
                         const Eigen::Vector3d& origin, const Eigen::Vector3d& viewpoint) {
  const Eigen::Vector3d to_view = viewpoint - origin - p.cast<double>();
  return (n.dot(to_view) < 0.0 ? -n : n).cast<float>();
}

void store(PointCloud& cloud, std::vector<float>& curvature, size_t i, const Pca& r,
           const NormalParams& params) {
  if (!std::isfinite(r.curvature)) {
    cloud.normals[i] = Eigen::Vector3f::Constant(kNaN);
    curvature[i] = kNaN;
    return;
  }
  cloud.normals[i] = oriented(r.normal, cloud.positions[i], cloud.origin, params.viewpoint);
  curvature[i] = static_cast<float>(r.curvature);
}

// Median distance between horizontally adjacent usable pixels: the grid's typical spacing.
double median_spacing(const PointCloud& cloud) {
  std::vector<float> d;
  d.reserve(cloud.size());
  for (int y = 0; y < cloud.height; ++y) {
    for (int x = 0; x + 1 < cloud.width; ++x) {
      const size_t i = static_cast<size_t>(y) * cloud.width + x;
      if (detail::usable(cloud, i) && detail::usable(cloud, i + 1)) {
        d.push_back((cloud.positions[i + 1] - cloud.positions[i]).norm());
      }
    }
  }
  if (d.empty()) return 0.0;
  auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return *mid;
}

// Organized fast path: the neighbours are the usable pixels of the (2r+1)^2 window whose
// distance from the centre stays below jump * ring (ring = Chebyshev pixel distance), so a
// window across a depth discontinuity does not mix foreground and background.
void grid_normals(PointCloud& cloud, std::vector<float>& curvature, const NormalParams& params) {
  double jump = params.max_depth_jump_mm;
  if (jump == 0.0) jump = 3.0 * median_spacing(cloud);
  const int r = params.grid_radius, w = cloud.width, h = cloud.height;
  tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      for (int x = 0; x < w; ++x) {
        const size_t i = static_cast<size_t>(y) * w + x;
        if (!detail::usable(cloud, i)) {
          store(cloud, curvature, i, {}, params);
          continue;
        }
        const Eigen::Vector3f& c = cloud.positions[i];
        Moments m;
        Eigen::Vector3d du = Eigen::Vector3d::Zero(), dv = Eigen::Vector3d::Zero();
        for (int v = std::max(0, y - r); v <= std::min(h - 1, y + r); ++v) {
          for (int u = std::max(0, x - r); u <= std::min(w - 1, x + r); ++u) {
            const size_t j = static_cast<size_t>(v) * w + u;
            if (!detail::usable(cloud, j)) continue;
            const double limit = jump * std::max(std::abs(u - x), std::abs(v - y));
            const Eigen::Vector3f& p = cloud.positions[j];
            if (j != i && (p - c).cast<double>().squaredNorm() > limit * limit) continue;
            m.add(p, c);
            // ~ dP/du and dP/dv, up to positive scales (least-squares gradients of the window)
            du += static_cast<double>(u - x) * (p - c).cast<double>();
            dv += static_cast<double>(v - y) * (p - c).cast<double>();
          }
        }
        Pca result = pca(m);
        // The grid says which side the camera is on: dP/du x dP/dv points away from it.
        const double side = result.normal.dot(du.cross(dv));
        if (params.orient_by_grid && std::isfinite(result.curvature) && side != 0.0) {
          curvature[i] = static_cast<float>(result.curvature);
          cloud.normals[i] = (side > 0 ? -result.normal : result.normal).cast<float>();
          continue;
        }
        store(cloud, curvature, i, result, params);
      }
    }
  });
}

// k nearest (optionally within radius_mm) from a kd-tree over the cloud's own points.
void tree_normals(PointCloud& cloud, std::vector<float>& curvature, const NormalParams& params) {
  const KdTree tree(cloud.positions, cloud.valid);
  const float r2 = params.radius_mm * params.radius_mm;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, cloud.size(), kGrain),
                    [&](const tbb::blocked_range<size_t>& range) {
                      std::vector<Neighbor> nn(static_cast<size_t>(params.k));
                      for (size_t i = range.begin(); i < range.end(); ++i) {
                        if (!detail::usable(cloud, i)) {
                          store(cloud, curvature, i, {}, params);
                          continue;
                        }
                        const Eigen::Vector3f& c = cloud.positions[i];
                        const int found = tree.knn(c, params.k, nn.data());
                        Moments m;
                        for (int j = 0; j < found; ++j) {
                          if (r2 > 0.0f && nn[j].dist_sq > r2) break;  // nearest first
                          m.add(cloud.positions[nn[j].index], c);
                        }
                        store(cloud, curvature, i, pca(m), params);
                      }
                    });
}

void check_params(const NormalParams& p) {
  const std::string where = "estimate_normals";
  detail::check_param(where, "k", p.k, 3);
  detail::check_param(where, "radius_mm", p.radius_mm, 0);
  detail::check_param(where, "grid_radius", p.grid_radius, 1);
  detail::check_param(where, "max_depth_jump_mm", p.max_depth_jump_mm, 0);
  if (!p.viewpoint.allFinite()) throw InputError(where + ": viewpoint is not finite");
}

}  // namespace

void estimate_normals(PointCloud& cloud, const NormalParams& params) {
  detail::check_cloud(cloud, "estimate_normals");
  check_params(params);
  cloud.normals.assign(cloud.size(), Eigen::Vector3f::Zero());
  std::vector<float> curvature(cloud.size(), kNaN);
  if (cloud.organized() && params.use_grid) {
    grid_normals(cloud, curvature, params);
  } else {
    tree_normals(cloud, curvature, params);
  }
  cloud.add_scalar("curvature").values = std::move(curvature);
}

std::vector<Eigen::Matrix3d> neighbourhood_covariances(const PointCloud& cloud, const KdTree& tree,
                                                       int k) {
  detail::check_cloud(cloud, "neighbourhood_covariances");
  detail::check_param("neighbourhood_covariances", "k", k, 3);
  if (tree.size() > cloud.size()) {
    throw InputError("neighbourhood_covariances: the tree holds " + std::to_string(tree.size()) +
                     " points, more than the cloud's " + std::to_string(cloud.size()));
  }
  std::vector<Eigen::Matrix3d> cov(cloud.size(), Eigen::Matrix3d::Constant(std::nan("")));
  tbb::parallel_for(tbb::blocked_range<size_t>(0, cloud.size(), kGrain),
                    [&](const tbb::blocked_range<size_t>& range) {
                      std::vector<Neighbor> nn(static_cast<size_t>(k));
                      for (size_t i = range.begin(); i < range.end(); ++i) {
                        if (!detail::usable(cloud, i)) continue;
                        const Eigen::Vector3f& c = cloud.positions[i];
                        const int found = tree.knn(c, k, nn.data());
                        if (found < 3) continue;
                        Moments m;
                        for (int j = 0; j < found; ++j) m.add(cloud.positions[nn[j].index], c);
                        cov[i] = m.covariance();
                      }
                    });
  return cov;
}

}  // namespace inspect3d::cloud
