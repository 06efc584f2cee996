#include "radiometry.hpp"

#include <algorithm>
#include <cmath>

namespace inspect3d::sim::detail {

double reflectance_factor(const Material& m, double albedo_eff, const Eigen::Vector3d& n,
                          const Eigen::Vector3d& l, const Eigen::Vector3d& v) {
  double factor = albedo_eff;
  if (m.specular > 0.0) {
    const double roughness = std::clamp(m.roughness, 1e-3, 1.0);
    const double exponent = 2.0 / (roughness * roughness) - 2.0;
    const Eigen::Vector3d h = (l + v).normalized();
    const double nh = n.dot(h);
    // Single precision is plenty for a lobe value and twice as fast as double pow.
    if (nh > 0.0)
      factor += m.specular * (exponent + 8.0) / 8.0 *
                std::pow(static_cast<float>(nh), static_cast<float>(exponent));
  }
  return factor;
}

namespace {

double planar_texture(const Material& m, const Eigen::Vector3d& p) {
  // Texture coordinates (x, y): least-squares solution of p - origin = x u + y v, so the axis
  // vectors need not be orthogonal.
  const Eigen::Vector3d d = p - m.texture_origin;
  const double uu = m.texture_u.squaredNorm(), uv = m.texture_u.dot(m.texture_v);
  const double vv = m.texture_v.squaredNorm();
  const double det = uu * vv - uv * uv;
  if (!(std::abs(det) > 1e-300)) return 1.0;
  const double du = m.texture_u.dot(d), dv = m.texture_v.dot(d);
  const double x = std::clamp((vv * du - uv * dv) / det, 0.0, m.texture.width - 1.0);
  const double y = std::clamp((uu * dv - uv * du) / det, 0.0, m.texture.height - 1.0);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, m.texture.width - 1), y1 = std::min(y0 + 1, m.texture.height - 1);
  const double fx = x - x0, fy = y - y0;
  const double top = (1 - fx) * m.texture(x0, y0) + fx * m.texture(x1, y0);
  const double bottom = (1 - fx) * m.texture(x0, y1) + fx * m.texture(x1, y1);
  return (1 - fy) * top + fy * bottom;
}

}  // namespace

double effective_albedo(const Material& m, const Eigen::Vector3d& p_world) {
  if (m.texture.empty() && m.solid.kind == SolidTexture::Kind::None) return m.albedo;
  const Eigen::Vector3d p = m.texture_from_world * p_world;
  double factor = 1.0;
  if (!m.texture.empty()) factor *= planar_texture(m, p);
  if (m.solid.kind != SolidTexture::Kind::None) factor *= solid_texture_factor(m.solid, p);
  return m.albedo * factor;
}

double coc_diameter_px(const LensModel& lens, double depth_mm) {
  if (!(lens.f_number > 0.0) || !(depth_mm > 0.0)) return 0.0;
  const double f = lens.focal_length_mm, s = lens.focus_distance_mm;
  const double aperture = f / lens.f_number;
  const double c_mm = aperture * f * std::abs(depth_mm - s) / (depth_mm * (s - f));
  return c_mm / lens.pixel_pitch_mm;
}

}  // namespace inspect3d::sim::detail
