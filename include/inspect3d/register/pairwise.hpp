#pragma once
// Registration of one view onto another from an unknown starting pose: coarse (texture features
// or geometry) then fine (ICP), with one status that says whether the result can be trusted.
// This is the step Qian2021 (Sec. 2.2) repeats for every pair of views of a hand-turned part.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "inspect3d/cloud/normals.hpp"
#include "inspect3d/register/coarse_axis.hpp"
#include "inspect3d/register/coarse_geometry.hpp"
#include "inspect3d/register/coarse_texture.hpp"
#include "inspect3d/register/features.hpp"
#include "inspect3d/register/icp.hpp"
#include "inspect3d/register/photometric.hpp"
#include "inspect3d/register/revolution_axis.hpp"
#include "inspect3d/register/view.hpp"

namespace inspect3d::reg {

enum class CoarseMethod {
  Auto,      ///< texture when both views have one and it finds a pose, else geometry
  Texture,   ///< SIFT pairs lifted to 3D, consistency filter, Kabsch or EPnP RANSAC
  Geometry,  ///< FPFH + RANSAC with the symmetry check
  None,      ///< ICP from the initial pose only
};

[[nodiscard]] const char* to_string(CoarseMethod m);
/// "auto" | "texture" | "geometry" | "none"; throws InputError naming `where` otherwise.
[[nodiscard]] CoarseMethod coarse_method_from_string(const std::string& s,
                                                     const std::string& where);

[[nodiscard]] inline IcpParams default_pairwise_icp() {
  IcpParams p;
  p.max_source_points = 20000;
  return p;
}

struct PairwiseParams {
  CoarseMethod coarse = CoarseMethod::Auto;
  FeatureParams features;         ///< SIFT by default
  TextureCoarseParams texture;    ///< Kabsch3d by default (EPnP needs the target's camera)
  GeometryCoarseParams geometry;  ///< voxel_mm 0 = automatic (see geometry_points)
  /// Automatic FPFH voxel: the source's bounding-box diagonal / 70, which leaves ~2-4 k samples
  /// on a view of a compact part (FPFH + RANSAC cost grows with the sample count).
  double geometry_voxel_fraction = 1.0 / 70.0;
  /// Point-to-plane, schedule 2 / 0.5 / 0.15 mm, at most 20 k source points: on a 300 k-point
  /// view that is ~7x faster than all points and still within ~1 um / 0.004 deg
  /// (bench/icp_bench.cpp, docs/benchmarks.md).
  IcpParams icp = default_pairwise_icp();
  /// After ICP, the fine pose is checked against the texture pairs' pose and its covariance:
  /// a chi-square (6 dof) above this makes the result Ambiguous. 22.5 = the 99.9 % quantile.
  double texture_agreement_chi2 = 22.5;
  /// ... and only when the two poses also differ by more than 0.15 deg or 0.05 mm at the source
  /// centroid (texture poses are good to ~0.05 deg / 20 um, systematic errors included).
  double texture_agreement_min_rad = 0.15 * 3.14159265358979323846 / 180.0;
  double texture_agreement_min_mm = 0.05;
  /// Geometry: a runner-up hypothesis (far from the best, >= half its score) is refined too;
  /// when it reaches this fraction of the best's fitness the result is Ambiguous.
  double twin_fitness_ratio = 0.95;
  /// Geometry on a target with a near-revolution axis (geometry.target_symmetry): ICP is also
  /// started from the fine pose turned about that axis in this many equal steps (and from the
  /// coarse runner-up). The fit is scored by the fraction of the view's points on the target
  /// surface (plane distance within the last ICP distance): the best wins, and a pose that is
  /// not its twin but scores within near_axis_min_score_gap of it, or within 3x the best's own
  /// misfit fraction (points near the target but off it: a scan with defects or outliers; the
  /// part of a view that the other never saw does not count), makes the result Ambiguous. When
  /// the axis was estimated from a target view, a lower score may only mean that the pose turns
  /// the source out of what the target saw, so a rival is ruled out only if near_axis_min_score_gap
  /// more of its points are also near the target but clearly off its tangent plane (> 4x the
  /// last ICP distance). Each start is first run on 3000 points; the best 4 distinct poses are
  /// refined with the full ICP. 24 = 15 deg
  /// steps: each start is within 7.5 deg of any pose, inside ICP's reach on a part whose
  /// features are ~1/10 of its radius.
  int near_axis_starts = 24;
  /// The same starts also flipped upside down (half a turn about a line across the axis, through
  /// the target's centroid along it). A flat turned part seen from one side may fit flipped onto
  /// its own other side: the quick plain end cover of experiment inspection trusted a view
  /// 179.95 deg wrong (fitness 0.61) that no turn about the axis could reach. Doubles the starts.
  bool near_axis_flips = true;
  /// 0.01: the features that break the symmetry must cover >= 1 % of the view. (The end cover's
  /// bolt holes: 2.6-4.3 % of a top view off the surface when turned away, 0.02 % when right.)
  double near_axis_min_score_gap = 0.01;
  /// Geometry on a target whose symmetry is not given (between two views, or onto a cloud): the
  /// target's own near-revolution axis is estimated from its normals (revolution_axis.hpp) and,
  /// when it has one, the starts about it are tried as for a given axis. Without this, a turned
  /// part's twins and slides between two views were trusted (docs/accuracy.md, registration).
  bool estimate_target_axis = true;
  RevolutionAxisParams target_axis;
  /// Geometry: when FPFH finds no pose and both the source view and the target have a
  /// near-revolution axis (the target's given in geometry.target_symmetry, or estimated when
  /// estimate_target_axis), the coarse pose lays the source's axis on the target's at the offset
  /// and direction where their profiles agree (coarse_axis.hpp); the near-axis starts then find
  /// the turn or call the pose Ambiguous. The rim and underside of a turned part give FPFH
  /// nothing to match.
  bool axis_coarse = true;
  AxisCoarseParams axis;
  /// Texture coarse stage: its inlier pairs stay in the ICP fit as anchors (IcpAnchors), so a
  /// nearly symmetric part cannot slide about its axis.
  bool texture_anchors = true;
  /// Texture coarse stage: after ICP, the pose is refined on the texture's own pixels
  /// (photometric.hpp): keypoints hold a nearly symmetric part to ~0.05 deg about its axis, the
  /// printed surface to ~0.01 deg. `photometric.enabled = false` keeps the ICP pose.
  PhotometricParams photometric;
  /// A pose found by a coarse stage (not from `init`) whose surface leaves a direction nearly
  /// free — ICP's condition ratio (result.hpp) below this — is trusted only when the texture's
  /// own pixels held it (the photometric step applied); otherwise IllConditioned. A turned
  /// part's spin about its axis is held by a few small features there, and from any start ICP
  /// settles wherever they fit best. experiment registration, plain end cover: every trusted
  /// pose spun wrong had 0.003-0.008 (26-45 deg off), every trusted right one >= 0.026; the bunny
  /// never goes below 0.026, the speckled end cover goes to 0.004 with its texture applied.
  double min_condition_ratio_untextured = 0.01;
  bool fine = true;             ///< false: stop after the coarse stage (result = coarse)
  cloud::NormalParams normals;  ///< for views without normals (viewpoint from the view)
};

struct PairwiseResult {
  RegistrationResult result;  ///< the fine result; status also reflects the coarse stage
  RegistrationResult coarse;  ///< the coarse result (or the initial pose)
  std::string coarse_method;  ///< "texture", "geometry", "axes" (axis_coarse), "init"
  double coarse_ms = 0.0, fine_ms = 0.0;
  /// Geometry: the target's near-revolution axis estimated from its own shape, when it had one
  /// (PairwiseParams::estimate_target_axis).
  std::optional<SymmetryAxis> estimated_target_axis;
  /// The photometric step after ICP (texture coarse stage only): whether it moved the pose, and
  /// by how much; `result` then carries its pose and information.
  PhotometricResult photometric;
};

/// Whether the 3D texture pairs (source[i] -> target[i]) contradict the fine pose: the
/// chi-square (6 dof) of `fine` against the pose `coarse` that the pairs support (Gauss-Newton
/// about their centroid, sigma from their residuals under `coarse`; 0 with fewer than 8 pairs)
/// exceeds params.texture_agreement_chi2 AND the two poses differ by more than
/// params.texture_agreement_min_rad or texture_agreement_min_mm at `centre` (target frame). Returns
/// the chi-square when they contradict, nothing otherwise. InputError for counts that differ.
[[nodiscard]] std::optional<double> texture_contradiction(
    const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
    const Eigen::Isometry3d& coarse, const Eigen::Isometry3d& fine, const Eigen::Vector3d& centre,
    const PairwiseParams& params);

/// Registers `source` onto `target`: with `init`, ICP from it; otherwise the coarse stage, then
/// ICP. An ambiguous coarse pose (symmetric part) stays Ambiguous whatever ICP reports, since ICP
/// cannot tell twins apart. Views without normals get them (cloud::estimate_normals, oriented
/// towards their viewpoint); pass copies if the originals must stay untouched.
/// `prepared_target`: the ICP structure of target.cloud built once (IcpTarget with
/// params.icp.normal_neighbours), when many sources are registered onto one target (a 1 M-point
/// reference costs ~0.7 s to prepare); null = built here.
[[nodiscard]] PairwiseResult register_views(View& source, View& target,
                                            const PairwiseParams& params = {},
                                            const std::optional<Eigen::Isometry3d>& init = {},
                                            const IcpTarget* prepared_target = nullptr);

}  // namespace inspect3d::reg
