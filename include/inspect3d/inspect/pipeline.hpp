#pragma once
// Inspection of a sequence of views against one reference (Qian2021, Sec. 2.4): each view is
// aligned to the reference on its own (no stitching error accumulates), then every point gets a
// signed deviation and out-of-tolerance blocks become defects. Alignment of view k+1 runs while
// the deviation of view k is computed (two stages of a oneTBB pipeline with a bounded number of
// views in flight; results come out in view order whatever the timing, none is dropped).
//
// Alignment:
//   library   Qian2021 steps 1-4: ORB retrieval of the keyframe with most matches, SIFT pairs
//             against it, EPnP (Kabsch when the keyframe has no camera) into its frame, ICP onto
//             the library model; the next-best keyframes are tried when a coarse pose fails;
//   plain     a mesh or cloud reference: global coarse pose from geometry (FPFH + RANSAC, with
//             the symmetry check), then ICP onto a dense sample of the reference.
// Either way the status (overlap, residual, conditioning, ambiguity) is carried into the verdict.
#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "inspect3d/cloud/edges.hpp"
#include "inspect3d/core/mesh.hpp"
#include "inspect3d/core/point_cloud.hpp"
#include "inspect3d/inspect/defects.hpp"
#include "inspect3d/inspect/deviation.hpp"
#include "inspect3d/inspect/symmetry.hpp"
#include "inspect3d/inspect/verdict.hpp"
#include "inspect3d/register/icp.hpp"
#include "inspect3d/register/library.hpp"
#include "inspect3d/register/pairwise.hpp"
#include "inspect3d/register/result.hpp"
#include "inspect3d/register/view.hpp"

namespace inspect3d::inspect {

/// Everything a scan is compared with, in the reference ("model") frame, mm.
struct InspectionReference {
  std::string kind;    ///< "mesh", "step", "cloud" or "library"
  std::string source;  ///< the path as given
  /// The nominal surface: the mesh (mesh, step, library built from CAD) or None for a cloud.
  std::optional<TriangleMesh> mesh;
  /// The cloud alignment fits to (with normals): the library model, the reference cloud, or a
  /// dense area-uniform sample of the mesh.
  PointCloud fit_cloud;
  std::optional<reg::StandardLibrary> library;  ///< seed-000 alignment when present
  double reference_sigma_mm = 0.0;              ///< 1-sigma of the reference itself (CAD: 0)
  double chordal_tolerance_mm = 0.0;            ///< STEP tessellation (0 otherwise)
  /// Axis-aligned boxes (reference frame) left out of the fit and of the deviation: fixtures.
  std::vector<Eigen::AlignedBox3d> exclusions;
  /// The reference frame is the part's own (CAD) frame, so a simulated view's true pose
  /// (View::true_world_from_part) gives the true alignment error.
  bool part_frame = false;
};

/// A tolerance band that applies inside a box of the reference frame (first match wins).
struct ToleranceRegion {
  std::string name;
  Eigen::AlignedBox3d box;
  ToleranceBand tolerance;
};

struct InspectParams {
  ToleranceBand tolerance = ToleranceBand::symmetric(0.05);  ///< default band, mm
  std::vector<ToleranceRegion> regions;                      ///< per-region bands (optional)
  /// Organized views: points at depth jumps and next to missing pixels are left out (mixed
  /// pixels; cloud/edges.hpp). margin_px 0 keeps them.
  cloud::EdgeParams edges;
  DeviationParams deviation;
  DefectParams defects;  ///< its tolerance is replaced by `tolerance` / the region's band
  VerdictParams verdict;
  /// Plain references: the pairwise registration (coarse geometry + ICP) of view onto fit_cloud.
  reg::PairwiseParams plain;
  /// A mesh reference's own rotational symmetries, searched once per run: twins under them are
  /// not an ambiguity of the geometric alignment. Its mismatch area is capped at
  /// defects.min_area_mm2 (an asymmetry smaller than a reportable defect changes no verdict).
  SymmetrySearchParams symmetry;
  /// Library: keyframes tried in retrieval order until one gives a coarse pose.
  int retrieval_candidates = 3;
  reg::MatchParams retrieval;
  reg::TextureCoarseParams library_coarse = library_coarse_defaults();
  /// Library: the view's SIFT features for the coarse pose. Detected at half scale: OpenCV
  /// doubles the image first, so this is the camera's own resolution, for half the view's
  /// alignment time at the same accuracy (docs/benchmarks.md, inspect_view_bench).
  reg::FeatureParams view_sift = view_sift_defaults();
  reg::IcpParams icp = reg::default_pairwise_icp();
  /// Library: the coarse stage's texture pairs stay in the ICP fit (reg::IcpAnchors), so a part
  /// that can slide in itself (turned, nearly symmetric) is held by its texture.
  bool texture_anchors = true;
  /// Views in flight between the two stages (>= 1); 2 = align k+1 while k is measured.
  int max_views_in_flight = 2;
  /// The 360-degree deviation cloud is thinned to this voxel (mm, 0 = keep every point).
  double combined_voxel_mm = 0.2;
  /// Per-view defects of the same sign whose boxes, grown by this, overlap are one part defect.
  double merge_distance_mm = 0.5;
  /// A part defect contradicted by more trusted views than saw it is a view artefact (kept in
  /// InspectionResult::view_artefacts, not judged). A view contradicts when it has at least
  /// this many points within the defect's radius and their mean deviation is inside the band.
  int contradiction_min_points = 20;
  /// Coverage: a reference sample point counts as inspected when a measured point lies within
  /// this distance, mm.
  double coverage_radius_mm = 0.5;
  /// "Conforms" needs the trusted views to have inspected at least this fraction of the
  /// reference (InspectionResult::coverage, fixtures excluded): a part seen only in part, or whose
  /// views mostly failed to align, cannot be said to conform. Below it the verdict is undecided;
  /// a defect found still fails the part. 0 judges whatever was seen. In [0, 1].
  double min_coverage = 0.8;

  [[nodiscard]] static reg::FeatureParams view_sift_defaults() {
    reg::FeatureParams p;
    p.detect_scale = 0.5;
    return p;
  }
  [[nodiscard]] static reg::TextureCoarseParams library_coarse_defaults() {
    reg::TextureCoarseParams p;
    p.method = reg::TexturePoseMethod::Epnp;
    return p;
  }
};

struct ViewAlignment {
  reg::RegistrationResult result;  ///< target = reference frame, source = the view's frame
  std::string method;              ///< "library", "geometry", "axes", "init"
  int keyframe_id = -1;            ///< library: the keyframe used
  int retrieval_matches = 0;       ///< library: its ORB match count
  double coarse_ms = 0.0, fine_ms = 0.0;
  /// Geometry on a symmetric reference: the pose is one of the twins that the reference's
  /// symmetry cannot tell apart (all give the same deviations); the view's defects lie on the
  /// part up to that symmetry, so the view does not contradict other views' defects.
  bool modulo_symmetry = false;
};

/// Where a defect lies on the part: its points (reference frame, mm) and the area each stands
/// for (mm^2). Part defects take the union of their sightings' footprints, since one view may see
/// only part of a flaw (a chip over an edge).
struct DefectFootprint {
  std::vector<Eigen::Vector3d> points;
  std::vector<float> areas;
};

struct ViewInspection {
  int index = 0;
  std::string name;
  ViewAlignment alignment;
  /// The view's valid points in the reference frame with "deviation" and "deviation_sigma"
  /// (organized grid dropped after segmentation to save memory).
  PointCloud deviation_cloud;
  size_t points = 0, matched = 0;           ///< valid points; points with a deviation
  std::vector<Defect> defects;              ///< this view's defects (point indices dropped)
  std::vector<DefectFootprint> footprints;  ///< one per defect
  double inspected_area_mm2 = 0.0;
  double deviation_ms = 0.0, defects_ms = 0.0;
  /// The true pose error when the view carries the simulator's truth (NaN otherwise).
  double true_rotation_error_deg = std::numeric_limits<double>::quiet_NaN();
  double true_translation_error_mm = std::numeric_limits<double>::quiet_NaN();
};

struct PartDefect {
  /// Peak, mean and volume from the best-measured sighting (smallest peak sigma); centroid,
  /// area, bounds and point count from the union of all sightings' footprints; id renumbered.
  Defect defect;
  std::vector<int> views;   ///< view indices that saw it
  ToleranceBand tolerance;  ///< the band it was judged against
  std::string region;       ///< tolerance region name ("" = default)
  Verdict verdict = Verdict::Undecided;
  /// Trusted views that measured the defect's area well (>= min points) and found it inside the
  /// band: a flaw of the part is seen by every view that sees its place, an artefact of one
  /// view's measurement (interreflection in a hole, a mixed pixel) is not.
  std::vector<int> contradicting_views;
};

struct InspectionResult {
  std::vector<ViewInspection> views;       ///< in view order
  std::vector<PartDefect> defects;         ///< merged over views, decreasing area
  std::vector<PartDefect> view_artefacts;  ///< defects contradicted by other views (not judged)
  int views_used = 0;  ///< views whose alignment is Ok: only they are measured and judged
  /// Fraction of the reference's fit points within coverage_radius_mm of a measured point.
  double coverage = 0.0;
  PartVerdict verdict;
  /// The worst alignment status over the views (Ok only when every view is Ok). Views that are
  /// not Ok are reported but not measured: their deviations could be alignment errors.
  reg::RegistrationStatus alignment = reg::RegistrationStatus::Ok;
  PointCloud combined;  ///< all views' deviation clouds, voxel-thinned, reference frame
  /// The rotations that map the reference mesh onto itself (InspectParams::symmetry).
  reg::SymmetryGroup reference_symmetry;
  double wall_ms = 0.0;
  double views_per_second = 0.0;
};

/// The tolerance region that applies at a reference-frame point: the first whose box holds it,
/// nullptr for the default band.
[[nodiscard]] const ToleranceRegion* tolerance_region_at(const InspectParams& params,
                                                         const Eigen::Vector3d& p);

/// Progress of a long run: called from the measuring stage after each view, in view order.
using ProgressFn = std::function<void(const ViewInspection& done, int total)>;

/// Inspects views[0..count) obtained from `load(k)` (called in order, from the pipeline's first
/// stage, so loading overlaps measuring too). Throws InputError for invalid params or a view
/// that cannot be loaded (the loader's message).
[[nodiscard]] InspectionResult inspect_views(const std::function<reg::View(int)>& load, int count,
                                             const InspectionReference& reference,
                                             const InspectParams& params = {},
                                             const ProgressFn& progress = {});

}  // namespace inspect3d::inspect
