#pragma once
// What the virtual scanner renders: triangle meshes and analytic spheres, each with a material,
// in world coordinates (mm). Scenes are plain data; builders live in scenes.hpp.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "inspect3d/core/image.hpp"
#include "inspect3d/core/mesh.hpp"

namespace inspect3d::sim {

/// A procedural albedo pattern defined in 3D (solid texture), so every side of a part carries
/// features, as printed, painted or cast surfaces do; it moves with the part (texture_from_world).
/// Speckle: the sum of `octaves` octaves of smooth value noise with lattice spacing `feature_mm`
/// (halved per octave), pushed through a contrast curve: albedo factor in [1 - contrast, 1].
struct SolidTexture {
  enum class Kind { None, Speckle };
  Kind kind = Kind::None;
  double feature_mm = 0.8;  ///< size of the largest blotches
  double contrast = 0.7;    ///< 0 = uniform, 1 = black to white
  int octaves = 3;
  std::uint64_t seed = 7;  ///< the pattern's lattice values
};

/// Reflectance: Lambertian albedo plus a specular lobe. The lobe is normalized Blinn-Phong
/// (docs/capture-format.md, "Simulator"): f_s = specular * (n+8)/(8*pi) * (n.h)^n with
/// n = 2/roughness^2 - 2, so a polished metal (roughness ~0.05, specular ~0.9) saturates the
/// sensor where the mirror direction of the projector hits the camera.
struct Material {
  std::string name = "matte_plaster";
  double albedo = 0.8;     ///< diffuse reflectance in [0, 1]
  double specular = 0.0;   ///< specular reflectance in [0, 1]
  double roughness = 0.5;  ///< lobe width in (0, 1]; small = mirror-like
  /// Optional albedo texture, mapped by planar projection: texture pixel (x, y) covers world
  /// point texture_origin + x*texture_u + y*texture_v (mm per texel along each axis vector).
  ImageF texture;  ///< values in [0, 1], multiplies albedo; empty = uniform
  Eigen::Vector3d texture_origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d texture_u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d texture_v = Eigen::Vector3d::UnitY();
  SolidTexture solid;  ///< multiplies albedo too; Kind::None = off
  /// Maps world points into the frame both textures are defined in; a part moved by T gets
  /// texture_from_world * T^-1, so its texture moves with it.
  Eigen::Isometry3d texture_from_world = Eigen::Isometry3d::Identity();
};

/// Named materials: "matte_plaster", "painted_metal", "polished_metal" (and "dark_plastic",
/// "pcb_green" for boards). Throws InputError for an unknown name.
[[nodiscard]] Material material_by_name(const std::string& name);

struct MeshObject {
  std::string name;
  TriangleMesh mesh;  ///< world coordinates
  Material material;
};

struct SphereObject {
  std::string name;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 1.0;
  Material material;
};

struct Scene {
  std::string name;
  std::vector<MeshObject> meshes;
  std::vector<SphereObject> spheres;
  /// Facts about the scene that experiments compare against (e.g. "bump_heights_mm"), as JSON text.
  std::string truth_json = "{}";

  /// All meshes merged (spheres tessellated with `sphere_subdivisions`) for writing the
  /// ground-truth scene mesh.
  [[nodiscard]] TriangleMesh merged_mesh(int sphere_subdivisions = 3) const;
};

}  // namespace inspect3d::sim
