// Placement of the inspection experiment's defects and their truth figures (exp_inspection.hpp).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "exp_inspection.hpp"
#include "inspect3d/sim/mesh_distance.hpp"
#include "inspect3d/sim/raycaster.hpp"

namespace inspect3d::cli::exp {
namespace {

constexpr double kPi = std::numbers::pi;

struct Spot {
  Eigen::Vector3d centre, normal;
};

// Area-uniform surface sampling with the face normal, plus the tests a spot must pass.
class SpotSampler {
 public:
  explicit SpotSampler(const sim::Scene& scene)
      : mesh_(scene.merged_mesh()), distance_(mesh_), rays_(scene) {
    double sum = 0.0;
    for (const auto& t : mesh_.triangles) {
      sum += triangle_cross(t).norm() * 0.5;
      cumulative_.push_back(sum);
    }
  }

  Spot sample(std::mt19937_64& rng) const {
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    const double pick = u01(rng) * cumulative_.back();
    const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), pick);
    const auto& t = mesh_.triangles[static_cast<size_t>(std::min<std::ptrdiff_t>(
        it - cumulative_.begin(), static_cast<std::ptrdiff_t>(cumulative_.size()) - 1))];
    double r1 = u01(rng), r2 = u01(rng);
    if (r1 + r2 > 1) r1 = 1 - r1, r2 = 1 - r2;
    const Eigen::Vector3d a = vertex(t[0]), b = vertex(t[1]), c = vertex(t[2]);
    Spot s{a + r1 * (b - a) + r2 * (c - a), triangle_cross(t).normalized()};
    // A scanned mesh (the bunny) is bumpy at the triangle scale: the normal that a defect of a
    // few mm sees is the mean over the surface within ~1 mm.
    Eigen::Vector3d sum = s.normal;
    for (const Eigen::Vector3d& q : ring(s, 1.0, 12)) {
      const sim::ClosestPoint cp = distance_.closest(q, 1.0);
      if (cp.found()) sum += triangle_cross(mesh_.triangles[cp.triangle]).normalized();
    }
    if (sum.norm() > 1e-9) s.normal = sum.normalized();
    return s;
  }

  // An outside surface: the normal ray leaves the part (no bore, hole wall or hidden pocket).
  [[nodiscard]] bool outside(const Spot& s) const {
    return !rays_.occluded(s.centre + 0.02 * s.normal, s.normal, 1e4);
  }

  // Out to `radius` the surface lies under the tangent plane (within the defects' 1 mm slab,
  // a curvature radius of >= ~10 mm), straight below it (not beside it: no hole or step edge
  // there) and faces the same way (within 35 deg), so a defect there does not straddle an edge.
  [[nodiscard]] bool flat(const Spot& s, double radius) const {
    for (double r : {0.5 * radius, radius}) {
      for (const Eigen::Vector3d& q : ring(s, r, 12)) {
        const sim::ClosestPoint cp = distance_.closest(q, 1.0);
        if (!cp.found()) return false;
        const Eigen::Vector3d d = cp.point - q;
        if (d.norm() > 0.6 || (d - d.dot(s.normal) * s.normal).norm() > 0.2) return false;
        const Eigen::Vector3d n = triangle_cross(mesh_.triangles[cp.triangle]).normalized();
        if (n.dot(s.normal) < std::cos(35.0 * kPi / 180.0)) return false;
      }
    }
    return true;
  }

  [[nodiscard]] Eigen::Vector3d on_surface(const Eigen::Vector3d& p) const {
    return distance_.closest(p).point;
  }

 private:
  // `count` points at distance r from the centre in the tangent plane.
  [[nodiscard]] static std::vector<Eigen::Vector3d> ring(const Spot& s, double r, int count) {
    const Eigen::Vector3d u = s.normal.unitOrthogonal(), v = s.normal.cross(u);
    std::vector<Eigen::Vector3d> out;
    for (int k = 0; k < count; ++k) {
      const double a = 2 * kPi * k / count;
      out.push_back(s.centre + r * (std::cos(a) * u + std::sin(a) * v));
    }
    return out;
  }
  [[nodiscard]] Eigen::Vector3d vertex(int i) const {
    return mesh_.vertices[static_cast<size_t>(i)].cast<double>();
  }
  [[nodiscard]] Eigen::Vector3d triangle_cross(const Eigen::Vector3i& t) const {
    return (vertex(t[1]) - vertex(t[0])).cross(vertex(t[2]) - vertex(t[0]));
  }

  TriangleMesh mesh_;
  std::vector<double> cumulative_;
  sim::MeshDistance distance_;
  sim::Raycaster rays_;
};

bool apart(const Spot& s, double extent, const std::vector<PlacedDefect>& placed) {
  for (const PlacedDefect& p : placed)
    if ((p.centre - s.centre).norm() < std::max(6.0, extent + p.extent_mm + 2.0)) return false;
  return true;
}

// A spot for a defect of `extent`: outside, apart from the others, flat unless `edge` asks for
// the opposite (the chip across an edge: the neighbourhood is NOT flat).
Spot find_spot(const SpotSampler& sampler, std::mt19937_64& rng, double extent, bool edge,
               const std::vector<PlacedDefect>& placed) {
  for (int attempt = 0; attempt < 20000; ++attempt) {
    const Spot s = sampler.sample(rng);
    if (!apart(s, extent, placed) || !sampler.outside(s)) continue;
    if (sampler.flat(s, extent + 0.5) != edge) return s;
  }
  throw std::runtime_error("experiment inspection: no surface spot found for a defect");
}

PlacedDefect placed(sim::Defect d, const Spot& s, double extent, double area, double shift) {
  PlacedDefect p;
  p.type = sim::defect_type_name(d);
  p.spec = {"", std::move(d)};
  p.centre = s.centre;
  p.normal = s.normal;
  p.extent_mm = extent;
  p.footprint_area_mm2 = area;
  p.centre_shift_mm = shift;
  return p;
}

}  // namespace

std::vector<PlacedDefect> place_defects(const sim::Scene& clean, std::uint64_t seed) {
  const SpotSampler sampler(clean);
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 17);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  std::vector<PlacedDefect> out;
  for (int k = 0; k < 2; ++k) {  // pasted paper
    sim::RaisedPatch p;
    p.ellipse_semi_axes = {uniform(1.5, 3.0), uniform(1.0, 2.0)};
    p.thickness = 0.1;
    p.at.angle = uniform(0.0, kPi);
    const double extent = p.ellipse_semi_axes.maxCoeff();
    const Spot s = find_spot(sampler, rng, extent, false, out);
    p.at.centre = s.centre, p.at.normal = s.normal;
    out.push_back(placed(p, s, extent, kPi * p.ellipse_semi_axes.prod(), p.thickness));
  }
  for (int k = 0; k < 2; ++k) {
    sim::Dent d;
    d.depth = uniform(0.05, 0.15);
    d.radius = uniform(1.5, 2.5);
    const Spot s = find_spot(sampler, rng, d.radius, false, out);
    d.at.centre = s.centre, d.at.normal = s.normal;
    out.push_back(placed(d, s, d.radius, kPi * d.radius * d.radius, -d.depth));
  }
  {
    sim::Scratch sc;
    sc.width = 0.3;
    sc.depth = 0.05;
    sc.max_edge = sc.width / 4;  // the header's rule: the parabolic profile stays resolved
    const Spot s = find_spot(sampler, rng, 3.0 + sc.width, false, out);
    const Eigen::Vector3d u0 = s.normal.unitOrthogonal(), v0 = s.normal.cross(u0);
    const double a = uniform(0.0, kPi);
    const Eigen::Vector3d dir = std::cos(a) * u0 + std::sin(a) * v0;
    sc.from = sampler.on_surface(s.centre - 3.0 * dir);
    sc.to = sampler.on_surface(s.centre + 3.0 * dir);
    sc.normal = s.normal;
    out.push_back(placed(sc, s, 3.0 + sc.width, 6.0 * sc.width, -sc.depth));
  }
  {
    sim::MissingMaterial c;
    c.radius = uniform(1.0, 1.5);
    const bool edge = seed % 2 == 1;
    const Spot s = find_spot(sampler, rng, c.radius, edge, out);
    c.centre = s.centre;
    c.direction = -s.normal;
    out.push_back(placed(c, s, c.radius, kPi * c.radius * c.radius, -c.radius));
    out.back().at_edge = edge;
  }
  return out;
}

std::vector<DefectTruthFigures> measure_truth(const std::vector<PlacedDefect>& defects,
                                              const TriangleMesh& clean,
                                              const TriangleMesh& defective, double tolerance_mm,
                                              double threshold_mm) {
  const sim::MeshDistance md(clean);
  std::vector<DefectTruthFigures> out;
  for (const PlacedDefect& d : defects) {
    const double sign = d.type == "raised_patch" ? 1.0 : -1.0;
    const double reach = d.extent_mm + 1.0;
    DefectTruthFigures f;
    Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
    for (const auto& t : defective.triangles) {
      const Eigen::Vector3d a = defective.vertices[static_cast<size_t>(t[0])].cast<double>();
      const Eigen::Vector3d b = defective.vertices[static_cast<size_t>(t[1])].cast<double>();
      const Eigen::Vector3d c = defective.vertices[static_cast<size_t>(t[2])].cast<double>();
      const Eigen::Vector3d m = (a + b + c) / 3.0;
      if ((m - d.centre).norm() > reach) continue;
      for (const Eigen::Vector3d& p : {a, b, c})
        f.peak_mm = sign * std::max(sign * f.peak_mm, sign * md.closest(p).signed_distance);
      const double s = sign * md.closest(m).signed_distance;  // > 0 = the defect's way
      const double area = 0.5 * (b - a).cross(c - a).norm();
      if (s > tolerance_mm) f.area_over_tolerance_mm2 += area, weighted += area * m;
      if (s > threshold_mm) f.area_over_threshold_mm2 += area;
    }
    f.region_centroid = f.area_over_tolerance_mm2 > 0
                            ? Eigen::Vector3d(weighted / f.area_over_tolerance_mm2)
                            : d.centre;
    out.push_back(f);
  }
  return out;
}

}  // namespace inspect3d::cli::exp
