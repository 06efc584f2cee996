#pragma once
// Synthetic shapes with analytic normals and known transforms for the ICP tests and benchmark.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <random>

#include "inspect3d/core/mesh.hpp"
#include "inspect3d/core/point_cloud.hpp"

namespace inspect3d::test {

/// Smooth bumps in x and y, no symmetry, so all 6 DoF are constrained on a 40 x 40 mm patch.
inline double bump_height(double x, double y) {
  return 2.0 * std::sin(0.31 * x + 0.4) * std::cos(0.23 * y - 0.2) +
         1.5 * std::exp(-((x - 6) * (x - 6) + (y + 4) * (y + 4)) / 30.0) +
         0.8 * std::sin(0.11 * x * y / 10.0);
}

inline Eigen::Vector3d bump_normal(double x, double y) {
  const double h = 1e-5;  // central differences: error ~h^2, far below the tests' tolerances
  const double fx = (bump_height(x + h, y) - bump_height(x - h, y)) / (2 * h);
  const double fy = (bump_height(x, y + h) - bump_height(x, y - h)) / (2 * h);
  return Eigen::Vector3d(-fx, -fy, 1.0).normalized();
}

/// `n` points uniformly at random on the bump surface over [x0, x1] x [y0, y1], analytic normals.
inline PointCloud bumpy_patch(size_t n, double x0, double x1, double y0, double y1,
                              std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(x0, x1), uy(y0, y1);
  PointCloud c;
  c.resize(n);
  c.normals.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const double x = ux(rng), y = uy(rng);
    c.positions[i] = Eigen::Vector3f(x, y, bump_height(x, y));
    c.normals[i] = bump_normal(x, y).cast<float>();
  }
  return c;
}

/// A surface given by a point generator p(u, v) and normal generator, sampled on random (u, v).
inline PointCloud sample_surface(size_t n, std::uint32_t seed,
                                 const std::function<Eigen::Vector3d(double, double)>& point,
                                 const std::function<Eigen::Vector3d(double, double)>& normal) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  PointCloud c;
  c.resize(n);
  c.normals.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const double u = u01(rng), v = u01(rng);
    c.positions[i] = point(u, v).cast<float>();
    c.normals[i] = normal(u, v).cast<float>();
  }
  return c;
}

/// Area-weighted random samples of a mesh with face normals.
inline PointCloud sample_mesh(const TriangleMesh& mesh, size_t n, std::uint32_t seed) {
  std::vector<double> cumulative;
  cumulative.reserve(mesh.triangles.size());
  double total = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    total += 0.5 * (mesh.vertices[t[1]].cast<double>() - a)
                       .cross(mesh.vertices[t[2]].cast<double>() - a)
                       .norm();
    cumulative.push_back(total);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  PointCloud c;
  c.resize(n);
  c.normals.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const size_t f = std::lower_bound(cumulative.begin(), cumulative.end(), u01(rng) * total) -
                     cumulative.begin();
    const auto& t = mesh.triangles[std::min(f, mesh.triangles.size() - 1)];
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d d = mesh.vertices[t[2]].cast<double>();
    double r1 = std::sqrt(u01(rng)), r2 = u01(rng);
    c.positions[i] = ((1 - r1) * a + r1 * (1 - r2) * b + r1 * r2 * d).cast<float>();
    c.normals[i] = (b - a).cross(d - a).normalized().cast<float>();
  }
  return c;
}

/// Applies T to positions and normals (origin unchanged: T acts on the positions' frame).
inline PointCloud transformed(const PointCloud& in, const Eigen::Isometry3d& T) {
  PointCloud out = in;
  for (size_t i = 0; i < out.size(); ++i) {
    out.positions[i] = (T * in.positions[i].cast<double>()).cast<float>();
    if (out.has_normals())
      out.normals[i] = (T.linear() * in.normals[i].cast<double>()).cast<float>();
  }
  return out;
}

/// Adds Gaussian noise of `sigma_mm` to every position.
inline void add_noise(PointCloud& c, double sigma_mm, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, sigma_mm);
  for (auto& p : c.positions) p += Eigen::Vector3f(g(rng), g(rng), g(rng));
}

/// Every k-th point (normals kept).
inline PointCloud every_kth(const PointCloud& in, size_t k) {
  PointCloud out;
  for (size_t i = 0; i < in.size(); i += k) {
    out.positions.push_back(in.positions[i]);
    if (in.has_normals()) out.normals.push_back(in.normals[i]);
  }
  out.width = static_cast<int>(out.positions.size());
  return out;
}

inline Eigen::Isometry3d make_pose(const Eigen::Vector3d& axis, double angle_deg,
                                   const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle_deg * M_PI / 180.0, axis.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

/// Rotation angle (rad) and translation norm (mm) of a^-1 b.
struct PoseError {
  double rotation_rad = 0;
  double translation_mm = 0;
};
inline PoseError pose_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::Isometry3d d = a.inverse() * b;
  return {Eigen::AngleAxisd(d.linear()).angle(), d.translation().norm()};
}

}  // namespace inspect3d::test
