#pragma once
// Synthetic organized views for the coarse-registration tests, without the renderer: a box with a
// 3D blob texture, seen by a pinhole camera; positions by ray-box intersection, the "texture"
// scalar by evaluating the blob field at the hit, so two views share the texture exactly and
// their relative pose is known.
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "inspect3d/core/camera.hpp"
#include "inspect3d/core/point_cloud.hpp"

namespace inspect3d::test {

struct BlobTexture {
  std::vector<Eigen::Vector3d> centres;
  std::vector<double> radii, amplitudes;
  // Blobs bucketed in cubes of kCell mm: a blob (radius <= 5 mm, cut at 4 radii) reaches only the
  // 27 cubes around its own, so a lookup visits a few dozen blobs instead of thousands.
  static constexpr double kCell = 20.0;
  Eigen::Vector3d grid_min = Eigen::Vector3d::Zero();
  Eigen::Vector3i grid_size = Eigen::Vector3i::Zero();
  std::vector<std::vector<int>> cells;

  // Blobs of 1.5-5 mm radius: several pixels wide at 0.5 mm/px, so SIFT finds stable extrema.
  static BlobTexture random(const Eigen::AlignedBox3d& box, int count, unsigned seed) {
    BlobTexture t;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int k = 0; k < count; ++k) {
      const Eigen::Vector3d f(u(rng), u(rng), u(rng));
      t.centres.push_back(box.min() + f.cwiseProduct(box.sizes()));
      t.radii.push_back(1.5 + 3.5 * u(rng));
      t.amplitudes.push_back(u(rng) < 0.5 ? -1.0 : 1.0);
    }
    t.grid_min = box.min() - Eigen::Vector3d::Constant(kCell);
    t.grid_size = ((box.sizes() / kCell).array().ceil().cast<int>() + 3).matrix();
    t.cells.resize(static_cast<size_t>(t.grid_size.prod()));
    for (int k = 0; k < count; ++k) t.cells[t.cell_of(t.centres[k])].push_back(k);
    return t;
  }
  [[nodiscard]] Eigen::Vector3i cell_xyz(const Eigen::Vector3d& p) const {
    return ((p - grid_min) / kCell).array().floor().cast<int>().matrix();
  }
  [[nodiscard]] size_t cell_of(const Eigen::Vector3d& p) const {
    const Eigen::Vector3i c = cell_xyz(p);
    return (static_cast<size_t>(c.z()) * grid_size.y() + c.y()) * grid_size.x() + c.x();
  }
  [[nodiscard]] double operator()(const Eigen::Vector3d& p) const {
    const Eigen::Vector3i c = cell_xyz(p);
    double v = 0.0;
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const Eigen::Vector3i n = c + Eigen::Vector3i(dx, dy, dz);
          if ((n.array() < 0).any() || (n.array() >= grid_size.array()).any()) continue;
          const size_t i =
              (static_cast<size_t>(n.z()) * grid_size.y() + n.y()) * grid_size.x() + n.x();
          for (int k : cells[i]) v += blob(k, p);
        }
      }
    }
    return v;
  }
  [[nodiscard]] double blob(int k, const Eigen::Vector3d& p) const {
    const double d2 = (p - centres[k]).squaredNorm();
    const double r2 = radii[k] * radii[k];
    return d2 < 16 * r2 ? amplitudes[k] * std::exp(-0.5 * d2 / r2) : 0.0;
  }
};

// Entry distance of a ray into an axis-aligned box (slab method); negative = miss.
inline double ray_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                      const Eigen::AlignedBox3d& box) {
  double t0 = 0.0, t1 = 1e30;
  for (int a = 0; a < 3; ++a) {
    const double inv = 1.0 / d[a];
    double ta = (box.min()[a] - o[a]) * inv, tb = (box.max()[a] - o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 && t0 > 0.0 ? t0 : -1.0;
}

inline PinholeModel vga_camera() {
  PinholeModel m;
  m.width = 640;
  m.height = 480;
  m.K << 800, 0, 319.5, 0, 800, 239.5, 0, 0, 1;
  return m;
}

/// Organized view of `box` through `camera`; positions in `cloud_from_world` coordinates,
/// Gaussian depth noise `sigma_mm` along the ray, "uncertainty" = sigma, "texture" in DN.
inline PointCloud render_view(const PosedDevice& camera, const Eigen::AlignedBox3d& box,
                              const BlobTexture& tex, const Eigen::Isometry3d& cloud_from_world,
                              double sigma_mm, unsigned seed) {
  PointCloud c;
  c.resize_organized(camera.model.width, camera.model.height);
  c.add_scalar("texture", 0.0f);
  c.add_scalar("uncertainty", static_cast<float>(sigma_mm));
  // Looked up after both are added: add_scalar may move the fields (ASan found the reference
  // taken before the second add_scalar dangling).
  ScalarField& texture = *c.scalar("texture");
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int y = 0; y < c.height; ++y) {
    for (int x = 0; x < c.width; ++x) {
      const size_t i = static_cast<size_t>(y) * c.width + x;
      Eigen::Vector3d o, d;
      camera.ray_world(Eigen::Vector2d(x, y), o, d);
      const double t = ray_box(o, d, box);
      if (t < 0) continue;
      const Eigen::Vector3d hit = o + t * d;
      texture.values[i] = static_cast<float>(1500.0 + 1200.0 * tex(hit) + 5.0 * noise(rng));
      c.positions[i] = (cloud_from_world * (hit + sigma_mm * noise(rng) * d)).cast<float>();
      c.valid[i] = 1;
    }
  }
  return c;
}

}  // namespace inspect3d::test
