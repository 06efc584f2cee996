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

/// A hashed voxel grid over the target points for short nearest-neighbour searches: every point
/// lies in one cube of side `cell`; the points of a cube are contiguous (x, y, z, index). The
/// nearest target point within r <= cell / 2 of a query is always in the 2 x 2 x 2 block of cubes
/// nearest to it, so the search is exact within that radius and reads a few cache lines instead
/// of descending the kd-tree (~0.5-1.5 us per query, mostly cache misses).
struct CellGrid {
  struct Entry {
    std::uint64_t key = kEmpty;
    std::uint32_t begin = 0, count = 0;
  };
  struct Point {
    float x, y, z;
    std::uint32_t index;  ///< into IcpTarget::Data::points
  };
  static constexpr std::uint64_t kEmpty = ~0ull;
  static constexpr std::int64_t kOffset = 1 << 20;  ///< cells are 21-bit signed per axis
  float cell = 0.0f, inv_cell = 0.0f;
  std::vector<Entry> table;  ///< open addressing, linear probing, size a power of 2
  std::vector<Point> points;
  int shift = 64;  ///< hash = (key * golden) >> shift

  [[nodiscard]] bool empty() const { return points.empty(); }
  /// The cell's entry, nullptr when no point lies in it.
  [[nodiscard]] const Entry* find(std::uint64_t key) const {
    size_t h = static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> shift);
    const size_t mask = table.size() - 1;
    for (;; h = (h + 1) & mask) {
      const Entry& e = table[h];
      if (e.key == key) return &e;
      if (e.key == kEmpty) return nullptr;
    }
  }
  [[nodiscard]] static std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
    return static_cast<std::uint64_t>(x) | static_cast<std::uint64_t>(y) << 21 |
           static_cast<std::uint64_t>(z) << 42;
  }
};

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
  /// Cell side ~6 sample spacings (see build_cell_grid); empty for degenerate targets.
  CellGrid grid;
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

/// Adds the anchor pairs (centred frame: source and target minus the target centre) at the
/// centred pose T as point-to-point rows with weight w to H, b and H_plane (not to the counts).
void add_anchors(IcpSums& sums, const std::vector<Eigen::Vector3d>& source_centred,
                 const std::vector<Eigen::Vector3d>& target_centred, const Eigen::Isometry3d& T,
                 double w);

/// The target's neighbour graph (Data::graph) from its kd-tree.
void build_neighbour_graph(IcpTarget::Data& target);

/// The target's cell grid (Data::grid), cell side from the median sample spacing.
void build_cell_grid(IcpTarget::Data& target);

/// Exact nearest target point within `radius` of `q` when radius <= grid.cell / 2 (false when
/// there is none within it). Ties go to the first point met.
bool grid_nearest(const CellGrid& grid, const Eigen::Vector3f& q, float radius,
                  cloud::Neighbor& out);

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

/// The small motion x -> R(w) x + t of the parameters (w, t) (rad, mm): the left-multiplied
/// increment of ICP's and the photometric step's Gauss-Newton updates.
[[nodiscard]] inline Eigen::Isometry3d increment(const Vector6d& d) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w = d.head<3>();
  const double angle = w.norm();
  if (angle > 0) T.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  T.translation() = d.tail<3>();
  return T;
}

}  // namespace inspect3d::reg
