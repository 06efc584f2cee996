#include "inspect3d/cloud/mls.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "cloud/cloud_checks.hpp"
#include "inspect3d/cloud/kdtree.hpp"
#include "inspect3d/core/format.hpp"

namespace inspect3d::cloud {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;

// The local surface around one point, in offsets from that point (double).
struct LocalFit {
  bool ok = false;
  Eigen::Vector3d o, u, v, n;  ///< frame origin (the point projected on the plane), axes
  Vec6 c = Vec6::Zero();       ///< height field coefficients (all zero for kPlane)
  double scale = 1.0;          ///< x, y are divided by this in the polynomial (conditioning)

  [[nodiscard]] Eigen::Vector3d point(double x, double y) const {
    const double a = x / scale, b = y / scale;
    const double h = c[0] + c[1] * a + c[2] * b + c[3] * a * a + c[4] * a * b + c[5] * b * b;
    return o + x * u + y * v + h * n;
  }
  [[nodiscard]] Eigen::Vector3d normal(double x, double y) const {
    const double a = x / scale, b = y / scale;
    const double hx = (c[1] + 2 * c[3] * a + c[4] * b) / scale;
    const double hy = (c[2] + c[4] * a + 2 * c[5] * b) / scale;
    return (n - hx * u - hy * v).normalized();
  }
};

struct Neighbourhood {
  std::vector<Eigen::Vector3d> d;  ///< offsets from the query point
  std::vector<double> w;           ///< Gaussian weights
};

// Steps 2 and 3 of the file comment.
LocalFit fit(const Neighbourhood& nb, const MlsParams& p, int min_neighbors) {
  LocalFit f;
  if (static_cast<int>(nb.d.size()) < min_neighbors) return f;
  double wsum = 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t j = 0; j < nb.d.size(); ++j) wsum += nb.w[j], mean += nb.w[j] * nb.d[j];
  mean /= wsum;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (size_t j = 0; j < nb.d.size(); ++j) {
    const Eigen::Vector3d e = nb.d[j] - mean;
    cov.noalias() += nb.w[j] * e * e.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues()[1] > 1e-12 * eig.eigenvalues().sum())) {
    return f;  // collinear or coincident neighbours: no plane
  }
  f.n = eig.eigenvectors().col(0);
  f.u = eig.eigenvectors().col(2);
  f.v = f.n.cross(f.u);
  f.o = f.n * mean.dot(f.n);  // the query point (offset 0) projected on the plane
  f.scale = p.radius_mm;
  f.ok = true;
  if (p.fit == MlsFit::kPlane) return f;
  Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
  Vec6 atb = Vec6::Zero();
  for (size_t j = 0; j < nb.d.size(); ++j) {
    const Eigen::Vector3d e = nb.d[j] - f.o;
    const double a = e.dot(f.u) / f.scale, b = e.dot(f.v) / f.scale;
    Vec6 row;
    row << 1, a, b, a * a, a * b, b * b;
    ata.noalias() += nb.w[j] * row * row.transpose();
    atb.noalias() += nb.w[j] * e.dot(f.n) * row;
  }
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(ata);
  const double tiny = 1e-10 * ata.diagonal().maxCoeff();
  if (ldlt.info() == Eigen::Success && ldlt.vectorD().minCoeff() > tiny) f.c = ldlt.solve(atb);
  return f;  // an ill-posed quadratic (e.g. neighbours on one line across) stays a plane fit
}

struct Output {
  std::vector<Eigen::Vector3f> positions, normals;
  std::vector<std::uint32_t> source;
  size_t unfitted = 0;
};

// The (x, y) samples of the up-sampling disk, (0, 0) first; just (0, 0) without up-sampling.
std::vector<Eigen::Vector2d> disk_samples(const MlsParams& p) {
  std::vector<Eigen::Vector2d> s{{0.0, 0.0}};
  if (!(p.upsampling_radius_mm > 0.0)) return s;
  const int n = static_cast<int>(std::floor(p.upsampling_radius_mm / p.upsampling_step_mm + 1e-9));
  for (int iy = -n; iy <= n; ++iy) {
    for (int ix = -n; ix <= n; ++ix) {
      const Eigen::Vector2d q(ix * p.upsampling_step_mm, iy * p.upsampling_step_mm);
      if ((ix || iy) && q.norm() <= p.upsampling_radius_mm * (1.0 + 1e-9)) s.push_back(q);
    }
  }
  return s;
}

Eigen::Vector3d orientation_hint(const PointCloud& cloud, size_t i, const MlsParams& p) {
  if (cloud.has_normals() && cloud.normals[i].allFinite()) return cloud.normals[i].cast<double>();
  return p.viewpoint - cloud.origin - cloud.positions[i].cast<double>();
}

void gather(const PointCloud& cloud, const KdTree& tree, size_t i, const MlsParams& p,
            std::vector<Neighbor>& found, Neighbourhood& nb) {
  const double gauss = p.gauss_mm > 0.0 ? p.gauss_mm : p.radius_mm;
  const double g2 = gauss * gauss;
  tree.radius(cloud.positions[i], static_cast<float>(p.radius_mm), found);
  nb.d.clear();
  nb.w.clear();
  for (const Neighbor& q : found) {
    const Eigen::Vector3d e =
        cloud.positions[q.index].cast<double>() - cloud.positions[i].cast<double>();
    nb.d.push_back(e);
    nb.w.push_back(std::exp(-e.squaredNorm() / g2));
  }
}

void smooth_point(const PointCloud& cloud, size_t i, const LocalFit& f,
                  const std::vector<Eigen::Vector2d>& samples, const Eigen::Vector3d& hint,
                  Output& out) {
  const Eigen::Vector3d base = cloud.positions[i].cast<double>();
  if (!f.ok) {
    out.positions.push_back(cloud.positions[i]);
    out.normals.push_back(Eigen::Vector3f::Constant(std::nanf("")));
    out.source.push_back(static_cast<std::uint32_t>(i));
    ++out.unfitted;
    return;
  }
  for (const auto& s : samples) {
    Eigen::Vector3d n = f.normal(s.x(), s.y());
    if (n.dot(hint) < 0.0) n = -n;
    out.positions.push_back((base + f.point(s.x(), s.y())).cast<float>());
    out.normals.push_back(n.cast<float>());
    out.source.push_back(static_cast<std::uint32_t>(i));
  }
}

void check_params(const MlsParams& p) {
  const std::string where = "mls_smooth";
  detail::check_param(where, "radius_mm", p.radius_mm, 1e-12);
  detail::check_param(where, "gauss_mm", p.gauss_mm, 0.0);
  detail::check_param(where, "min_neighbors", p.min_neighbors, 0.0);
  detail::check_param(where, "upsampling_radius_mm", p.upsampling_radius_mm, 0.0);
  detail::check_param(where, "upsampling_step_mm", p.upsampling_step_mm, 0.0);
  if (!p.viewpoint.allFinite()) throw InputError(where + ": viewpoint is not finite");
  if (p.upsampling_radius_mm > 0.0) {
    const double per_axis = 2.0 * p.upsampling_radius_mm / p.upsampling_step_mm + 1.0;
    if (!(p.upsampling_step_mm > 0.0) || !(per_axis * per_axis <= 1e4 * 4.0 / M_PI + 1.0)) {
      throw InputError(where + ": upsampling_step_mm = " + format_number(p.upsampling_step_mm) +
                       " gives more than 10000 samples per point (or is 0)");
    }
  }
}

}  // namespace

MlsResult mls_smooth(const PointCloud& cloud, const MlsParams& params) {
  detail::check_cloud(cloud, "mls_smooth");
  check_params(params);
  const int min_nb =
      params.min_neighbors > 0 ? params.min_neighbors : (params.fit == MlsFit::kPlane ? 3 : 6);
  const KdTree tree(cloud.positions, cloud.valid);
  const std::vector<Eigen::Vector2d> samples = disk_samples(params);
  // Fixed blocks, concatenated in block order: the output does not depend on the threads.
  constexpr size_t kBlock = 512;
  std::vector<Output> blocks((cloud.size() + kBlock - 1) / kBlock);
  tbb::parallel_for(size_t{0}, blocks.size(), [&](size_t b) {
    std::vector<Neighbor> found;
    Neighbourhood nb;
    for (size_t i = b * kBlock; i < std::min(cloud.size(), (b + 1) * kBlock); ++i) {
      if (!detail::usable(cloud, i)) continue;
      gather(cloud, tree, i, params, found, nb);
      const LocalFit f = fit(nb, params, min_nb);
      smooth_point(cloud, i, f, samples, orientation_hint(cloud, i, params), blocks[b]);
    }
  });
  MlsResult r;
  PointCloud& o = r.cloud;
  o.origin = cloud.origin;
  for (auto& b : blocks) {
    o.positions.insert(o.positions.end(), b.positions.begin(), b.positions.end());
    o.normals.insert(o.normals.end(), b.normals.begin(), b.normals.end());
    r.source.insert(r.source.end(), b.source.begin(), b.source.end());
    r.unfitted += b.unfitted;
  }
  o.width = static_cast<int>(o.positions.size());
  for (const auto& s : cloud.scalars) o.scalars.push_back({s.name, {}});
  for (const std::uint32_t i : r.source) {
    if (cloud.has_colors()) o.colors.push_back(cloud.colors[i]);
    for (size_t k = 0; k < cloud.scalars.size(); ++k)
      o.scalars[k].values.push_back(cloud.scalars[k].values[i]);
  }
  return r;
}

}  // namespace inspect3d::cloud
