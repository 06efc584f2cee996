#pragma once
// Point samples of test parts with exact normals (the normals module is not needed): the Stanford
// bunny (mesh, metres -> mm), a box and a cylinder, plus random rigid motions.
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "inspect3d/core/mesh.hpp"
#include "inspect3d/core/point_cloud.hpp"

namespace inspect3d::test {

constexpr double kPi = 3.14159265358979323846;

/// Uniformly random rotation (normalized 4-D Gaussian quaternion) and a uniform offset.
inline Eigen::Isometry3d random_pose(std::mt19937& rng, double max_offset_mm) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-max_offset_mm, max_offset_mm);
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  q.normalize();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return T;
}

/// Area-weighted samples of the mesh (scaled by `scale`), exact face normals, Gaussian noise
/// `noise_mm` along the normal.
inline PointCloud sample_mesh(const TriangleMesh& mesh, double scale, int n, double noise_mm,
                              unsigned seed) {
  std::vector<double> cdf;
  double total = 0.0;
  for (const auto& f : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>(),
                          b = mesh.vertices[f[1]].cast<double>(),
                          c = mesh.vertices[f[2]].cast<double>();
    total += 0.5 * (b - a).cross(c - a).norm();
    cdf.push_back(total);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, noise_mm);
  PointCloud pc;
  for (int i = 0; i < n; ++i) {
    const size_t f = std::lower_bound(cdf.begin(), cdf.end(), u(rng) * total) - cdf.begin();
    const auto& t = mesh.triangles[std::min(f, mesh.triangles.size() - 1)];
    const Eigen::Vector3d a = scale * mesh.vertices[t[0]].cast<double>(),
                          b = scale * mesh.vertices[t[1]].cast<double>(),
                          c = scale * mesh.vertices[t[2]].cast<double>();
    const Eigen::Vector3d nn = (b - a).cross(c - a);
    if (nn.norm() <= 0.0) continue;
    double r1 = std::sqrt(u(rng)), r2 = u(rng);
    const Eigen::Vector3d p = (1 - r1) * a + r1 * (1 - r2) * b + r1 * r2 * c;
    const Eigen::Vector3d n3 = nn.normalized();
    pc.positions.push_back((p + g(rng) * n3).cast<float>());
    pc.normals.push_back(n3.cast<float>());
  }
  pc.width = static_cast<int>(pc.positions.size());
  return pc;
}

/// Samples on the surface of an axis-aligned box (half sizes h), outward normals.
inline PointCloud sample_box(const Eigen::Vector3d& h, int n, double noise_mm, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, noise_mm);
  const double areas[3] = {h.y() * h.z(), h.x() * h.z(), h.x() * h.y()};
  const double total = areas[0] + areas[1] + areas[2];
  PointCloud pc;
  for (int i = 0; i < n; ++i) {
    const double pick = (u(rng) + 1.0) * 0.5 * total;
    const int axis = pick < areas[0] ? 0 : (pick < areas[0] + areas[1] ? 1 : 2);
    Eigen::Vector3d p(u(rng) * h.x(), u(rng) * h.y(), u(rng) * h.z());
    const double side = u(rng) < 0 ? -1.0 : 1.0;
    p[axis] = side * h[axis];
    Eigen::Vector3d nrm = Eigen::Vector3d::Zero();
    nrm[axis] = side;
    pc.positions.push_back((p + g(rng) * nrm).cast<float>());
    pc.normals.push_back(nrm.cast<float>());
  }
  pc.width = static_cast<int>(pc.positions.size());
  return pc;
}

/// Samples on a closed cylinder about z (radius r, half height h), outward normals.
inline PointCloud sample_cylinder(double r, double h, int n, double noise_mm, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, noise_mm);
  const double side_area = 2 * kPi * r * 2 * h, cap_area = 2 * kPi * r * r;
  PointCloud pc;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d p, nrm;
    const double phi = 2 * kPi * u(rng);
    if (u(rng) * (side_area + cap_area) < side_area) {
      nrm = Eigen::Vector3d(std::cos(phi), std::sin(phi), 0);
      p = r * nrm + Eigen::Vector3d(0, 0, (2 * u(rng) - 1) * h);
    } else {
      const double rr = r * std::sqrt(u(rng));
      const double s = u(rng) < 0.5 ? -1.0 : 1.0;
      p = Eigen::Vector3d(rr * std::cos(phi), rr * std::sin(phi), s * h);
      nrm = Eigen::Vector3d(0, 0, s);
    }
    pc.positions.push_back((p + g(rng) * nrm).cast<float>());
    pc.normals.push_back(nrm.cast<float>());
  }
  pc.width = static_cast<int>(pc.positions.size());
  return pc;
}

/// Keeps the points whose normal faces `dir` (cos > min_cos): a view without occlusion.
inline PointCloud facing(const PointCloud& in, const Eigen::Vector3f& dir, float min_cos) {
  PointCloud out;
  for (size_t i = 0; i < in.size(); ++i) {
    if (in.normals[i].dot(dir) > min_cos) {
      out.positions.push_back(in.positions[i]);
      out.normals.push_back(in.normals[i]);
    }
  }
  out.width = static_cast<int>(out.positions.size());
  return out;
}

/// Applies T to positions and normals (when the cloud has them).
inline PointCloud transformed(const PointCloud& in, const Eigen::Isometry3d& T) {
  PointCloud out = in;
  for (size_t i = 0; i < in.size(); ++i) {
    out.positions[i] = (T * in.positions[i].cast<double>()).cast<float>();
    if (in.has_normals())
      out.normals[i] = (T.linear() * in.normals[i].cast<double>()).cast<float>();
  }
  return out;
}

}  // namespace inspect3d::test
