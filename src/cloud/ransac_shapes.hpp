#pragma once
// Plane, sphere and cylinder for the RANSAC loop of ransac_core.hpp (private header). Models
// are in the centred frame of CentredPoints.
#include <functional>
#include <optional>

#include "cloud/ransac_core.hpp"

namespace inspect3d::cloud::detail {

/// cos of the normal threshold, or 0 when normals are not checked.
double normal_cos(const RansacParams& p, const CentredPoints& pts);

struct PlaneShape {
  using Model = PlaneModel;
  static constexpr int kSample = 3;
  double cos_normal = 0.0;
  std::function<bool(const PlaneModel&)> admissible;  ///< empty: every plane (HC-RANSAC uses it)

  [[nodiscard]] std::optional<Model> hypothesis(const CentredPoints& pts, const size_t* s) const;
  [[nodiscard]] double residual(const Model& m, const CentredPoints& pts, size_t i) const {
    if (cos_normal > 0.0 && !(std::abs(m.normal.dot(pts.n[i])) >= cos_normal)) return INFINITY;
    return std::abs(m.normal.dot(pts.p[i]) + m.d);
  }
  [[nodiscard]] std::optional<Model> refit(const Model& m, const CentredPoints& pts,
                                           const std::vector<size_t>& in) const;
};

struct SphereShape {
  using Model = SphereModel;
  static constexpr int kSample = 4;
  double cos_normal = 0.0, min_radius = 0.0, max_radius = INFINITY;

  [[nodiscard]] std::optional<Model> hypothesis(const CentredPoints& pts, const size_t* s) const;
  [[nodiscard]] double residual(const Model& m, const CentredPoints& pts, size_t i) const {
    const Eigen::Vector3d e = pts.p[i] - m.centre;
    const double len = e.norm();
    if (cos_normal > 0.0 && !(std::abs(pts.n[i].dot(e)) >= cos_normal * len)) return INFINITY;
    return std::abs(len - m.radius);
  }
  [[nodiscard]] std::optional<Model> refit(const Model& m, const CentredPoints& pts,
                                           const std::vector<size_t>& in) const;
};

struct CylinderShape {
  using Model = CylinderModel;
  static constexpr int kSample = 2;
  double cos_normal = 0.0, min_radius = 0.0, max_radius = INFINITY;

  [[nodiscard]] std::optional<Model> hypothesis(const CentredPoints& pts, const size_t* s) const;
  [[nodiscard]] double residual(const Model& m, const CentredPoints& pts, size_t i) const {
    const Eigen::Vector3d e = pts.p[i] - m.point;
    const Eigen::Vector3d radial = e - e.dot(m.axis) * m.axis;
    const double len = radial.norm();
    if (cos_normal > 0.0 && !(std::abs(pts.n[i].dot(radial)) >= cos_normal * len)) return INFINITY;
    return std::abs(len - m.radius);
  }
  [[nodiscard]] std::optional<Model> refit(const Model& m, const CentredPoints& pts,
                                           const std::vector<size_t>& in) const;
};

}  // namespace inspect3d::cloud::detail
