#pragma once
// Ray casting against a Scene with Embree 3: triangle meshes and analytic spheres
// (RTC_GEOMETRY_TYPE_SPHERE_POINT). Embree traverses in float; every hit is then refined in
// double (ray/plane of the hit triangle, ray/sphere analytically), so hit points agree with the
// analytic intersection to ~1e-9 mm instead of float's ~1e-5 mm at 150 mm working distance.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "inspect3d/sim/scene.hpp"

namespace inspect3d::sim {

/// Index of the object a ray hit: meshes first (0 .. meshes-1), then spheres.
inline constexpr std::uint32_t kNoObject = std::numeric_limits<std::uint32_t>::max();

struct SurfaceHit {
  double t = 0.0;                                   ///< distance along the unit ray direction, mm
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< world, refined in double
  Eigen::Vector3d normal =
      Eigen::Vector3d::UnitZ();      ///< unit outward normal: geometric (triangle) or analytic
  std::uint32_t object = kNoObject;  ///< see kNoObject; kNoObject = miss
  std::uint32_t primitive = 0;       ///< triangle index within the mesh (0 for spheres)

  [[nodiscard]] bool hit() const { return object != kNoObject; }
};

/// Largest ray packet the packet calls take (Embree's rtcIntersect16).
inline constexpr int kPacketSize = 16;

/// Embree instruction sets a ray caster can be limited to, narrowest first (Embree's
/// "max_isa" names). Every one traces the same rays; they differ in packet width and speed.
inline const std::vector<std::string>& embree_isa_names() {
  static const std::vector<std::string> names{"sse4.2", "avx", "avx2", "avx512"};
  return names;
}
/// The subset of embree_isa_names() that this CPU can run (and Embree selects kernels for).
[[nodiscard]] std::vector<std::string> embree_isas_supported();

/// Name of the environment variable that limits the ISA when RaycasterOptions::isa is empty.
/// It exists so a whole test suite or a user's run can be forced onto, e.g., the AVX2 kernels
/// on an AVX-512 machine (INSPECT3D_EMBREE_ISA=avx2 ctest).
inline constexpr const char* kEmbreeIsaEnv = "INSPECT3D_EMBREE_ISA";

struct RaycasterOptions {
  /// Widest instruction set Embree may use: one of embree_isa_names(), or empty = the value of
  /// INSPECT3D_EMBREE_ISA if set, else the widest the CPU supports. An unknown name or one the
  /// CPU lacks -> InputError (naming the field or the variable).
  std::string isa;
};

/// The Embree device configuration string (rtcNewDevice) that `options` asks for; "" = defaults.
/// Throws InputError as described at RaycasterOptions::isa.
[[nodiscard]] std::string embree_device_config(const RaycasterOptions& options);

/// Builds an Embree BVH over a scene. The scene must outlive the raycaster (hit refinement reads
/// its vertices and sphere parameters). Thread-safe for concurrent queries after construction.
class Raycaster {
 public:
  explicit Raycaster(const Scene& scene, const RaycasterOptions& options = {});
  ~Raycaster();
  Raycaster(const Raycaster&) = delete;
  Raycaster& operator=(const Raycaster&) = delete;

  /// Nearest hit of one ray (unit `dir`) with t in (0, tfar).
  [[nodiscard]] SurfaceHit intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                     double tfar = std::numeric_limits<double>::infinity()) const;
  /// Nearest hits of `count` <= kPacketSize rays (unit directions), traced as one packet.
  /// `coherent` tells Embree the rays are neighbours (camera rays). A ray whose origin or
  /// direction is not finite reports a miss (it is not traced).
  void intersect_packet(int count, const Eigen::Vector3d* origins, const Eigen::Vector3d* dirs,
                        SurfaceHit* hits, bool coherent = true) const;
  /// True when something blocks the segment origin + t*dir, t in (0, tfar).
  [[nodiscard]] bool occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                              double tfar) const;
  /// Packet version; rays with active[i] == false, a non-finite origin or direction, or a tfar
  /// that is not > 0 are skipped and report false.
  void occluded_packet(int count, const Eigen::Vector3d* origins, const Eigen::Vector3d* dirs,
                       const double* tfar, const bool* active, bool* occluded) const;

  /// Material of a hit object.
  [[nodiscard]] const Material& material(std::uint32_t object) const;
  [[nodiscard]] const Scene& scene() const { return scene_; }

 private:
  struct Impl;
  const Scene& scene_;
  std::unique_ptr<Impl> impl_;
  void refine(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, SurfaceHit& hit) const;
};

}  // namespace inspect3d::sim
