#pragma once
// Triangulation with propagated uncertainty.
//
// Camera-projector: every camera pixel defines a ray (undistorted through PinholeModel::ray); the
// decoded projector coordinates (up and/or vp) say where on that ray the surface is. The camera
// pixel position is known exactly (pixel centre), only the decoded coordinates are noisy, so the
// maximum-likelihood point is the point X(t) = c + t * d on the camera ray whose projection into
// the projector (with its distortion) best matches the decoded coordinates:
//     t* = argmin_t  sum_i ((p_i(X(t)) - obs_i) / sigma_i)^2 ,   i in {up, vp} (the coded axes)
// With one axis this is the root of p_up(X(t)) = up (the ray meets the curved "plane" of column
// up exactly); with two it is weighted least squares (Hartley & Zisserman, 2nd ed., sec. 12.3,
// reduced to one unknown because the camera observation is exact). It is solved by 1-D
// Gauss-Newton along the ray (Newton when one axis), started from the closed-form weighted
// intersection with the distortion-free planes  n_i . X = 0,  n_up = (fx, s, cx - up),
// n_vp = (0, fy, cy - vp)  in the projector frame (exact when the projector has no distortion).
// The map-level triangulate() solves up-only maps without the general solver: the plane
// intersection in closed form, and with distortion a 1-D Newton on the projector's undistorted
// x/z along the ray's epipolar line (one division per step; src/sl/triangulation_up_newton.cpp),
// converging to the same root.
//
// Uncertainty (first-order propagation, H&Z sec. 5.2): with J_i = d p_i / d t at the solution,
//     sigma_t = 1 / sqrt(sum_i J_i^2 / sigma_i^2)     (= sigma_up / |J_up| for one axis),
// i.e. |d X / d up| * sigma_up because d is a unit vector. Reported as `uncertainty` (mm, 1 sigma
// along the camera ray).
//
// Camera-camera (stereo): midpoint of the common perpendicular of the two rays (H&Z sec. 12.5's
// simplest method), exact for exactly matched pixels.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "inspect3d/core/camera.hpp"
#include "inspect3d/core/point_cloud.hpp"
#include "inspect3d/sl/projector_map.hpp"

namespace inspect3d::sl {

/// Frame of the output points.
enum class CloudFrame {
  World,   ///< the rig's world frame (what the rig JSON poses are relative to)
  Camera,  ///< the frame of the camera that saw the points
};

struct TriangulationParams {
  CloudFrame frame = CloudFrame::World;
  /// Use vp as a second observation when the map codes both axes. false = up only.
  bool use_vp = true;
  /// Rays meeting every coded plane at less than this angle are rejected as degenerate: the depth
  /// error grows like 1 / sin(angle), 57x at 1 deg (the default rig meets the up planes at ~27
  /// deg).
  double min_ray_plane_angle_rad = 0.0174533;  // 1 deg
  /// Accepted distance from the camera centre along the ray, mm.
  double min_range_mm = 1.0;
  double max_range_mm = 1e5;
  /// Points whose 1-sigma uncertainty exceeds this are rejected; <= 0 disables the check.
  double max_uncertainty_mm = 0.0;
  /// Gauss-Newton stops when a step along the ray is below this (mm); 1e-9 mm is far below float
  /// storage precision (~1e-5 mm at 150 mm).
  double step_tolerance_mm = 1e-9;
  int max_iterations = 20;
  /// Worker threads for the pixel loop; 0 = oneTBB's default (the current arena).
  int threads = 0;
};

/// Why a ray got no point.
enum class RayReject { None, Parallel, OutOfRange, NotConverged, TooUncertain };

/// Decoded projector coordinates seen along one camera ray. NaN = axis not used.
struct ProjectorObservation {
  double up = std::numeric_limits<double>::quiet_NaN();
  double vp = std::numeric_limits<double>::quiet_NaN();
  double sigma_up = 1.0;  ///< projector px, 1 sigma
  double sigma_vp = 1.0;
};

/// The point on one ray: X = origin + t * dir (dir a unit vector).
struct RaySolution {
  RayReject reject = RayReject::Parallel;
  double t = 0.0;        ///< mm along the ray
  double sigma_t = 0.0;  ///< 1-sigma of t, mm (NaN when an observation's sigma is not finite)
  int iterations = 0;
  [[nodiscard]] bool valid() const { return reject == RayReject::None; }
};

/// Solves one camera ray against the projector. origin and unit dir are in the projector frame.
[[nodiscard]] RaySolution solve_ray(const Eigen::Vector3d& origin_in_proj,
                                    const Eigen::Vector3d& dir_in_proj,
                                    const PinholeModel& projector, const ProjectorObservation& obs,
                                    const TriangulationParams& params);

/// Per-pixel unit ray directions of one camera in its own frame (structure of arrays, row-major).
/// They depend only on the camera intrinsics, not on the capture: build once per camera and reuse
/// (undistorting 1.2 M pixels costs far more than triangulating them).
struct CameraRays {
  PinholeModel model;  ///< the intrinsics they were built from
  std::vector<double> dx, dy, dz;

  [[nodiscard]] size_t size() const { return dx.size(); }
  [[nodiscard]] Eigen::Vector3d dir(size_t i) const { return {dx[i], dy[i], dz[i]}; }
};
[[nodiscard]] CameraRays make_camera_rays(const PinholeModel& camera, int threads = 0);

/// Counts of the pixel loop (decoded = valid pixels of the map).
struct TriangulationStats {
  size_t decoded = 0;
  size_t triangulated = 0;
  size_t parallel = 0;
  size_t out_of_range = 0;
  size_t not_converged = 0;
  size_t too_uncertain = 0;
};

struct TriangulationResult {
  /// Organized on the camera grid; valid flags; scalar fields "uncertainty" (mm), "texture" (DN),
  /// "sigma_up_px" and, when vp was used, "sigma_vp_px". Invalid points are (0,0,0).
  PointCloud cloud;
  TriangulationStats stats;
  std::string status;  ///< empty when at least one point was triangulated, else the reason
  [[nodiscard]] bool ok() const { return status.empty(); }
};

/// Triangulates every valid pixel of `map` (camera size == rays.model size, else
/// std::invalid_argument). `rays` must come from make_camera_rays(camera.model).
[[nodiscard]] TriangulationResult triangulate(const ProjectorMap& map, const PosedDevice& camera,
                                              const PosedDevice& projector, const CameraRays& rays,
                                              const TriangulationParams& params);

/// Same, writing into `result` and reusing its buffers when the grid size is unchanged (no
/// allocation or page faults per capture: for repeated triangulation of one camera).
void triangulate(const ProjectorMap& map, const PosedDevice& camera, const PosedDevice& projector,
                 const CameraRays& rays, const TriangulationParams& params,
                 TriangulationResult& result);

/// Convenience overload that builds the rays (use the one above when triangulating repeatedly).
[[nodiscard]] TriangulationResult triangulate(const ProjectorMap& map, const PosedDevice& camera,
                                              const PosedDevice& projector,
                                              const TriangulationParams& params);

// ---- camera-camera ---------------------------------------------------------------------------

struct StereoParams {
  /// Rays closer to parallel than this are rejected (no depth information).
  double min_ray_angle_rad = 0.0174533;  // 1 deg
  double min_range_mm = 1.0;             ///< both points must lie this far in front of their camera
};

struct StereoPoint {
  Eigen::Vector3d point;  ///< world frame, midpoint of the common perpendicular
  double t_a = 0.0;       ///< distance along ray a (mm)
  double t_b = 0.0;
  double gap_mm = 0.0;  ///< length of the common perpendicular (0 for exact matches)
};

/// Midpoint of two world rays (unit directions). nullopt when (nearly) parallel or behind.
[[nodiscard]] std::optional<StereoPoint> triangulate_midpoint(const Eigen::Vector3d& origin_a,
                                                              const Eigen::Vector3d& dir_a,
                                                              const Eigen::Vector3d& origin_b,
                                                              const Eigen::Vector3d& dir_b,
                                                              const StereoParams& params = {});

/// Pixel uv_a of camera a matched to (sub)pixel uv_b of camera b (distorted pixels).
[[nodiscard]] std::optional<StereoPoint> triangulate_stereo(const PosedDevice& a,
                                                            const Eigen::Vector2d& uv_a,
                                                            const PosedDevice& b,
                                                            const Eigen::Vector2d& uv_b,
                                                            const StereoParams& params = {});

}  // namespace inspect3d::sl
