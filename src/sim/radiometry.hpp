#pragma once
// Radiometry of the virtual scanner (internal): reflectance, projector falloff, texture lookup and
// thin-lens circles of confusion. The model is documented in include/inspect3d/sim/renderer.hpp.
#include <Eigen/Core>

#include "inspect3d/core/rig.hpp"
#include "inspect3d/sim/scene.hpp"

namespace inspect3d::sim::detail {

inline constexpr double kPi = 3.14159265358979323846;

/// pi * (f_d + f_s) for unit albedo scale: the factor that turns irradiance-like projector
/// illumination E (radiance units, see renderer.hpp) into outgoing radiance L = E * factor:
///   albedo_eff                       (Lambertian, f_d = albedo / pi)
/// + specular * (n_e + 8) / 8 * (n.h)^n_e   (pi times normalized Blinn-Phong,
///                                       f_s = specular (n_e + 8) / (8 pi) (n.h)^n_e,
///                                       n_e = 2 / roughness^2 - 2; scene.hpp, Material)
/// n, l, v: unit normal, direction to the light, direction to the viewer; n faces the viewer.
[[nodiscard]] double reflectance_factor(const Material& m, double albedo_eff,
                                        const Eigen::Vector3d& n, const Eigen::Vector3d& l,
                                        const Eigen::Vector3d& v);

/// Albedo factor in [1 - contrast, 1] of a solid texture at point p of its own frame.
[[nodiscard]] double solid_texture_factor(const SolidTexture& t, const Eigen::Vector3d& p);

/// Albedo times the material's planar and solid textures at world point p (mapped through
/// texture_from_world first; planar: (bilinear, clamped to the edge
/// texels; texel (x, y) has its centre at texture_origin + x * texture_u + y * texture_v).
[[nodiscard]] double effective_albedo(const Material& m, const Eigen::Vector3d& p);

/// Thin-lens circle-of-confusion diameter on the sensor, in pixels, for a point at distance
/// `depth_mm` along the optical axis: c = A f |d - s| / (d (s - f)), A = f / N. 0 when
/// f_number <= 0 (pinhole) or depth <= 0.
[[nodiscard]] double coc_diameter_px(const LensModel& lens, double depth_mm);

/// Gaussian sigma (px) standing in for a uniform blur disk of diameter c: the disk's per-axis
/// standard deviation is c / 4 (second moment of a disk of radius R is R^2 / 4).
[[nodiscard]] inline double coc_sigma_px(const LensModel& lens, double depth_mm) {
  return coc_diameter_px(lens, depth_mm) / 4.0;
}

}  // namespace inspect3d::sim::detail
