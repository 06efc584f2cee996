// Solid (3D procedural) textures: smooth value noise on an integer lattice, so a part has
// features on every side and they move with it (scene.hpp, SolidTexture).
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "radiometry.hpp"
#include "seeding.hpp"

namespace inspect3d::sim::detail {
namespace {

double lattice_value(std::int64_t x, std::int64_t y, std::int64_t z, std::uint64_t seed) {
  return unit_from_bits(
      mix_seed(seed, {static_cast<std::uint64_t>(x), static_cast<std::uint64_t>(y),
                      static_cast<std::uint64_t>(z)}));
}

// Quintic fade: C2-continuous, so the pattern has no lattice-aligned creases that would make
// features cluster on the grid.
double fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

double value_noise(const Eigen::Vector3d& q, std::uint64_t seed) {
  const double fx = std::floor(q.x()), fy = std::floor(q.y()), fz = std::floor(q.z());
  const auto x0 = static_cast<std::int64_t>(fx), y0 = static_cast<std::int64_t>(fy),
             z0 = static_cast<std::int64_t>(fz);
  const double u = fade(q.x() - fx), v = fade(q.y() - fy), w = fade(q.z() - fz);
  double acc = 0.0;
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const double weight = (dx ? u : 1 - u) * (dy ? v : 1 - v) * (dz ? w : 1 - w);
    acc += weight * lattice_value(x0 + dx, y0 + dy, z0 + dz, seed);
  }
  return acc;
}

}  // namespace

double solid_texture_factor(const SolidTexture& t, const Eigen::Vector3d& p) {
  if (t.kind == SolidTexture::Kind::None || !(t.feature_mm > 0.0) || !p.allFinite()) return 1.0;
  double sum = 0.0, norm = 0.0, amplitude = 1.0, scale = 1.0 / t.feature_mm;
  for (int o = 0; o < std::max(1, t.octaves); ++o) {
    sum += amplitude * value_noise(p * scale, t.seed + static_cast<std::uint64_t>(o));
    norm += amplitude;
    amplitude *= 0.5;
    scale *= 2.0;
  }
  // Sums of value noise cluster around 0.5; a steep logistic curve turns them into blotches
  // with sharp-ish edges, which is what printed and painted patterns look like.
  const double n = sum / norm;
  const double blotch = 1.0 / (1.0 + std::exp(-12.0 * (n - 0.5)));
  const double contrast = std::clamp(t.contrast, 0.0, 1.0);
  return 1.0 - contrast * blotch;
}

}  // namespace inspect3d::sim::detail
