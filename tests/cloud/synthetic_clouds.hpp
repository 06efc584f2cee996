#pragma once
// Synthetic clouds with analytic answers for the cloud module's tests.
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "inspect3d/core/point_cloud.hpp"

namespace inspect3d::cloud::test {

/// n points uniformly on a sphere (centre, radius), unorganized, deterministic given the seed.
inline PointCloud sphere_points(size_t n, const Eigen::Vector3f& centre, float radius,
                                unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 1.0f);
  PointCloud c;
  c.resize(n);
  for (auto& p : c.positions) {
    Eigen::Vector3f d(g(rng), g(rng), g(rng));
    p = centre + radius * d.normalized();
  }
  return c;
}

/// n points uniformly on the square [-half, half]^2 of the plane through `point` with unit
/// normal `normal`, plus Gaussian noise `sigma` along the normal.
inline PointCloud plane_points(size_t n, const Eigen::Vector3f& point,
                               const Eigen::Vector3f& normal, float half, float sigma = 0.0f,
                               unsigned seed = 2) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-half, half);
  std::normal_distribution<float> g(0.0f, 1.0f);
  const Eigen::Vector3f a = normal.unitOrthogonal(), b = normal.cross(a);
  PointCloud c;
  c.resize(n);
  for (auto& p : c.positions) p = point + u(rng) * a + u(rng) * b + sigma * g(rng) * normal;
  return c;
}

/// Organized w x h range image of a pinhole camera at the origin looking along +z (focal f px)
/// seeing the surface `hit(ray) -> depth along the ray or NaN`; misses are invalid.
template <class Hit>
PointCloud range_image(int w, int h, float f, Hit hit) {
  PointCloud c;
  c.resize_organized(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const Eigen::Vector3d ray =
          Eigen::Vector3d((x - 0.5 * (w - 1)) / f, (y - 0.5 * (h - 1)) / f, 1.0).normalized();
      const double t = hit(ray);
      const size_t i = static_cast<size_t>(y) * w + x;
      if (!std::isfinite(t)) continue;
      c.positions[i] = (t * ray).cast<float>();
      c.valid[i] = 1;
    }
  }
  return c;
}

/// Ray parameter of the first hit of a ray from the origin with a sphere, NaN on a miss.
inline double ray_sphere(const Eigen::Vector3d& ray, const Eigen::Vector3d& centre, double r) {
  const double b = ray.dot(centre), disc = b * b - centre.squaredNorm() + r * r;
  return disc < 0.0 ? std::nan("") : b - std::sqrt(disc);
}

/// Ray parameter of the hit with the plane n.x = d, NaN when parallel or behind.
inline double ray_plane(const Eigen::Vector3d& ray, const Eigen::Vector3d& n, double d) {
  const double t = d / ray.dot(n);
  return t > 0.0 ? t : std::nan("");
}

/// Angle in degrees between two directions (sign ignored when `unsigned_angle`).
inline double angle_deg(const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                        bool unsigned_angle = false) {
  double c = a.cast<double>().normalized().dot(b.cast<double>().normalized());
  if (unsigned_angle) c = std::abs(c);
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace inspect3d::cloud::test
