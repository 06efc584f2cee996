#include "inspect3d/inspect/symmetry.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>
#include <vector>

#include "inspect3d/core/error.hpp"
#include "inspect3d/inspect/reference.hpp"

namespace inspect3d::inspect {
namespace {

struct Moments {
  double area = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< about the centroid, per unit area
};

// Exact area moments of the surface: a triangle's integral of x is A (a + b + c) / 3, of x x^T
// it is A / 12 (a a^T + b b^T + c c^T + s s^T) with s = a + b + c. Exact moments matter: the
// axis must pass through the true centroid to within ~1 um, which random samples cannot give.
Moments surface_moments(const TriangleMesh& mesh) {
  Moments m;
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[static_cast<size_t>(t[0])].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[static_cast<size_t>(t[1])].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[static_cast<size_t>(t[2])].cast<double>();
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const Eigen::Vector3d s = a + b + c;
    m.area += area;
    first += area / 3.0 * s;
    second += area / 12.0 *
              (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  if (!(m.area > 0)) throw InputError("find_reference_symmetry: the mesh has no area");
  m.centroid = first / m.area;
  m.covariance = second / m.area - m.centroid * m.centroid.transpose();
  return m;
}

// The samples in a fixed pseudo-random order (a stride prime to the count), so that the first
// ones are spread over the whole part and a rotation that is not a symmetry fails on them.
std::vector<Eigen::Vector3d> spread_samples(const TriangleMesh& mesh, double area,
                                            const SymmetrySearchParams& p) {
  const double spacing = std::sqrt(area / static_cast<double>(std::max<size_t>(p.samples, 1)));
  const PointCloud cloud = sample_mesh_surface(mesh, spacing, p.seed);
  const size_t n = cloud.positions.size();
  size_t stride = 7919;  // prime
  while (n > 1 && std::gcd(stride, n) != 1) ++stride;
  std::vector<Eigen::Vector3d> out(n);
  for (size_t i = 0; i < n; ++i) out[i] = cloud.positions[(i * stride) % n].cast<double>();
  return out;
}

class Tester {
 public:
  Tester(const sim::MeshDistance& d, std::vector<Eigen::Vector3d> samples, double area,
         const SymmetrySearchParams& p)
      : distance_(d), samples_(std::move(samples)), params_(p) {
    const double per_sample = area / static_cast<double>(samples_.size());
    allowed_ = static_cast<size_t>(p.max_mismatch_area_mm2 / per_sample);
  }

  // Whether rotating by `angle` about the axis maps the surface onto itself. 256 samples
  // first: a rotation that is not a symmetry almost always fails there.
  bool symmetric(const Eigen::Isometry3d& motion) const {
    const size_t first = std::min<size_t>(256, samples_.size());
    const double tol = params_.tolerance_mm;
    return mismatches(motion, first, tol) <= allowed_ &&
           mismatches(motion, samples_.size(), tol) <= allowed_;
  }

  // Whether at most near_max_mismatch_fraction of the area moves off the surface.
  bool nearly_symmetric(const Eigen::Isometry3d& motion) const {
    const double limit = params_.near_max_mismatch_fraction;
    const double tol = params_.near_tolerance_mm;
    const size_t first = std::min<size_t>(256, samples_.size());
    // 256 samples first, with a margin of 3 binomial sigma at the limit.
    const double sigma = std::sqrt(limit * (1 - limit) / static_cast<double>(first));
    if (static_cast<double>(mismatches(motion, first, tol)) / first > limit + 3 * sigma)
      return false;
    return static_cast<double>(mismatches(motion, samples_.size(), tol)) / samples_.size() <= limit;
  }

 private:
  // Mismatches among the first `count` samples.
  size_t mismatches(const Eigen::Isometry3d& motion, size_t count, double tolerance) const {
    std::vector<Eigen::Vector3d> moved(count);
    for (size_t i = 0; i < count; ++i) moved[i] = motion * samples_[i];
    size_t bad = 0;
    for (const sim::ClosestPoint& c : distance_.closest_all(moved, tolerance))
      bad += c.found() ? 0 : 1;
    return bad;
  }

  const sim::MeshDistance& distance_;
  std::vector<Eigen::Vector3d> samples_;
  SymmetrySearchParams params_;
  size_t allowed_ = 0;
};

Eigen::Isometry3d rotation_about(const reg::SymmetryAxis& axis, double angle) {
  return Eigen::Translation3d(axis.point) * Eigen::AngleAxisd(angle, axis.direction) *
         Eigen::Translation3d(-axis.point);
}

struct AxisSymmetry {
  int order = 1;                 ///< largest n with a 2 pi / n symmetry; 0 = continuous
  bool near_revolution = false;  ///< generic turns nearly map the surface onto itself
};

// Two generic angles: no n-fold part (n <= max_order) is symmetric under either.
constexpr double kGenericRad[2] = {1.0, std::numbers::sqrt2};

AxisSymmetry axis_symmetry(const Tester& tester, const reg::SymmetryAxis& axis, int max_order) {
  const auto symmetric = [&](double angle) {
    return tester.symmetric(rotation_about(axis, angle));
  };
  if (symmetric(kGenericRad[0]) && symmetric(kGenericRad[1])) return {0, true};
  AxisSymmetry out;
  for (int n = max_order; n >= 2 && out.order == 1; --n)
    if (symmetric(2.0 * std::numbers::pi / n)) out.order = n;
  out.near_revolution = tester.nearly_symmetric(rotation_about(axis, kGenericRad[0])) &&
                        tester.nearly_symmetric(rotation_about(axis, kGenericRad[1]));
  return out;
}

std::string describe(const reg::SymmetryAxis& axis, const std::string& kind) {
  char buf[200];
  const Eigen::Vector3d& d = axis.direction;
  const Eigen::Vector3d& c = axis.point;
  std::snprintf(buf, sizeof buf, "%s about (%.4f, %.4f, %.4f) through (%.3f, %.3f, %.3f) mm",
                kind.c_str(), d.x(), d.y(), d.z(), c.x(), c.y(), c.z());
  return buf;
}

}  // namespace

reg::SymmetryGroup find_reference_symmetry(const TriangleMesh& mesh,
                                           const sim::MeshDistance& distance,
                                           const SymmetrySearchParams& params) {
  reg::SymmetryGroup group;
  if (!params.enabled) return group;
  if (params.max_order < 2 || !(params.tolerance_mm > 0) || params.samples < 16)
    throw InputError("find_reference_symmetry: max_order >= 2, tolerance_mm > 0, samples >= 16");
  const Moments m = surface_moments(mesh);
  const Tester tester(distance, spread_samples(mesh, m.area, params), m.area, params);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m.covariance);
  std::vector<std::string> found;
  for (int k = 0; k < 3; ++k) {
    const reg::SymmetryAxis axis{m.centroid, eig.eigenvectors().col(k).normalized()};
    const AxisSymmetry s = axis_symmetry(tester, axis, params.max_order);
    if (s.near_revolution && s.order != 0 && !group.near_revolution_axis) {
      group.near_revolution_axis = axis;
      found.push_back(describe(axis, "nearly revolution"));
    }
    if (s.order == 1) continue;
    found.push_back(
        describe(axis, s.order == 0 ? "revolution" : std::to_string(s.order) + "-fold"));
    if (s.order == 0) {
      group.continuous_axis = axis;
      continue;
    }
    for (int j = 1; j < s.order; ++j)
      group.motions.push_back(rotation_about(axis, 2.0 * std::numbers::pi * j / s.order));
  }
  if (!found.empty()) {
    group.description.clear();
    for (const std::string& f : found)
      group.description += (group.description.empty() ? "" : "; ") + f;
  }
  return group;
}

}  // namespace inspect3d::inspect
