#pragma once
// Internals of ICP shared by its translation units (not installed).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "inspect3d/cloud/kdtree.hpp"
#include "inspect3d/register/icp.hpp"

namespace inspect3d::reg {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// The prepared target, in coordinates centred on `centre` (world mm).
struct IcpTarget::Data {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3f> points;   ///< centred; only usable points are kept
  std::vector<Eigen::Vector3f> normals;  ///< one per point; NaN where PCA had no neighbourhood
  std::unique_ptr<cloud::KdTree> tree;   ///< over `points` (which never move after building)
  double extent_mm = 0.0;
  /// Optional: the kGraphDegree nearest other points of each point (row-major), for the
  /// correspondence walk of the later stages; empty when not built.
  std::vector<std::uint32_t> graph;
  static constexpr int kGraphDegree = 8;
};

/// The source as ICP uses it: usable (and possibly subsampled) points, centred on the target
/// centre, in double.
struct IcpSource {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;  ///< GICP only; NaN = unusable
  size_t usable = 0;                     ///< usable points before subsampling
  double extent_mm = 0.0;
};

/// Sums over matched pairs of one pass (one block or all blocks). Matrices are in the centred
/// frame, increment x -> R(w) x + t about the centre (parameters w, t).
struct IcpSums {
  Matrix6d H = Matrix6d::Zero();                    ///< J^T W J of the method
  Vector6d b = Vector6d::Zero();                    ///< J^T W r
  Matrix6d H_plane = Matrix6d::Zero();              ///< point-to-plane J^T W J (assessment only)
  Eigen::Vector3d sum_y = Eigen::Vector3d::Zero();  ///< matched transformed source points
  double sum_y_sq = 0.0;                            ///< sum |y|^2 of the same
  double sum_e_sq = 0.0;  ///< unweighted squared residuals of the method's scalar residual
  size_t matched = 0;

  void add(const IcpSums& o);
};

struct PassSettings {
  IcpMethod method = IcpMethod::PointToPlane;
  RobustKernel kernel = RobustKernel::None;
  double kernel_scale_mm = 1.0;
  double max_distance_mm = 1.0;
  double gicp_epsilon = 1e-3;
  bool with_plane_information = false;  ///< also accumulate H_plane (final assessment)
  /// Start each search at the point's previous match and walk the target's neighbour graph
  /// (when it has one and the previous match exists) instead of descending the kd-tree.
  bool walk = false;
};

/// Per source point, its last target match (kNoMatch when none yet). Updated by each pass.
inline constexpr std::uint32_t kNoMatch = 0xFFFFFFFFu;

/// One correspondence + linearization pass at `target_from_source` (centred frame), in parallel
/// over fixed blocks, combined in block order (deterministic).
[[nodiscard]] IcpSums linearize(const IcpTarget::Data& target, const IcpSource& source,
                                const Eigen::Isometry3d& centred_target_from_source,
                                const PassSettings& settings, std::vector<std::uint32_t>& matches);

/// The target's neighbour graph (Data::graph) from its kd-tree.
void build_neighbour_graph(IcpTarget::Data& target);

/// The source's usable points centred on `centre`, subsampled per `p`, with GICP normals.
[[nodiscard]] IcpSource prepare_source(const PointCloud& source, const Eigen::Vector3d& centre,
                                       const IcpParams& p);

/// Bad-input checks (InputError with the field and value named).
void check_params(const IcpParams& p);
void check_init(const Eigen::Isometry3d& init);
/// Usable points of `cloud` (valid and finite); throws InputError naming `which` when fewer than 2
/// or when they all coincide.
[[nodiscard]] std::vector<size_t> usable_indices(const PointCloud& cloud, const char* which);
/// Units hint: InputError when the extents differ by more than 100x.
void check_units(double source_extent_mm, double target_extent_mm);
/// Bounding-box diagonal of the listed points (mm).
[[nodiscard]] double extent_of(const PointCloud& cloud, const std::vector<size_t>& indices);

/// Fills status, reason, fitness, RMSE, information, eigenvalues and condition ratio of `result`
/// from the final pass (converged and iterations must already be set).
void assess(const IcpSums& final_pass, size_t source_points, const IcpParams& params,
            RegistrationResult& result);

/// Skew-symmetric matrix [v]x, so that [v]x u = v x u.
[[nodiscard]] inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

}  // namespace inspect3d::reg
