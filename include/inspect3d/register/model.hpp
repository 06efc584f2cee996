#pragma once
// 360-degree model of a hand-turned part (Qian2021 Sec. 2.2): like visual SLAM, a coarse thread
// registers every new view to the previous one and sums the motion since the last keyframe; once
// that passes a threshold the view becomes a keyframe and a fine thread registers it onto the
// previous keyframe (register_model_edge: the pair's texture, anchored ICP, the photometric step)
// while the coarse thread goes on. Afterwards loop closures (keyframes that see the same side
// again) and a pose-graph optimization spread the accumulated error, and the keyframes are fused
// into one model with a per-point confidence.
//
// Determinism: the keyframe choice depends only on the coarse results, which depend only on the
// data; the fine thread consumes a bounded queue in keyframe order and writes each result into
// its own slot, so the output does not depend on thread timing.
#include <Eigen/Geometry>
#include <functional>
#include <string>
#include <vector>

#include "inspect3d/core/point_cloud.hpp"
#include "inspect3d/register/pairwise.hpp"
#include "inspect3d/register/view.hpp"

namespace inspect3d::reg {

struct ModelParams {
  /// Coarse: each view onto the previous one (fine = false). Keyframe edges (chain and loop
  /// closures): register_views on the keyframe pair with its texture (coarse = Texture; texture
  /// pairs as ICP anchors, the photometric step and register_views' checks), since bare ICP from
  /// the chained pose lets a nearly symmetric part spin about its axis (docs/accuracy.md,
  /// model360). Without a texture pose: ICP from the chained pose, trusted only when the surface
  /// is well conditioned (pairwise.min_condition_ratio_untextured).
  PairwiseParams pairwise;
  /// Qian2021's motion measure since the last keyframe: |rotation vector| (rad) +
  /// |translation| / motion_length_mm. A new keyframe when it exceeds keyframe_motion.
  double keyframe_motion = 0.35;
  double motion_length_mm = 40.0;  ///< translation that counts as much as 1 rad (~ part size)
  size_t queue_capacity = 4;       ///< bounded coarse -> fine queue (back-pressure, not drops)
  /// Loop closure: keyframe pairs not adjacent in the chain whose viewing directions (in the
  /// model frame) are within this angle are registered (register_model_edge, checked against
  /// the chained poses) and added as edges when trustworthy.
  double loop_max_angle_deg = 40.0;
  /// A keyframe edge registered from the pair's texture is trusted only this close to the pose
  /// the coarse chain predicts (rotation, and displacement at the source centroid); farther it is
  /// Ambiguous: the pair and the chain cannot both be right. The chain of view-to-view texture
  /// poses drifts by a fraction of a degree between keyframes; a symmetric twin is tens of degrees
  /// off. Loop closures are checked against the poses chained through the fine edges.
  double edge_max_chain_difference_deg = 3.0;
  double edge_max_chain_difference_mm = 1.5;
  /// A texture edge whose pair ICP alone (no anchors, from the texture pose) holds in every
  /// direction — condition ratio at least this — takes ICP's pose and information instead: with
  /// the photometric edges the bunny's model360 keyframes were up to 0.121 deg off, with these
  /// 0.029 deg (photometric.hpp: its information counts every pixel as independent and outvotes
  /// the surface where the surface is strong; pose and weight effects were not separated).
  /// 0 = never. Bare ICP's condition ratio: the bunny >= 0.026 (pairwise.hpp,
  /// experiment registration); on experiment model360's end cover, 0.008-0.022 on the top views
  /// (bare ICP 0.003-0.08 deg off there; the texture path 0.001-0.006 deg on the first ten
  /// pairs), 0.0045-0.008 on the sides.
  double edge_surface_condition_ratio = 0.025;
  int pose_graph_iterations = 20;
  double fuse_voxel_mm = 0.1;  ///< fusion grid; points of several keyframes in a cell averaged
  /// Moving-least-squares smoothing of the fused cloud (quadratic, this radius; 0 = off). Cells
  /// smaller than the scan noise do not average along the normal (the noise spreads one spot's
  /// points over several cells), so the fused noise is only lowered by a surface fit over
  /// neighbouring cells. 0.3 mm: ~30 cells, sagitta error < 2 um for radii of curvature > 6 mm.
  double smooth_radius_mm = 0.3;
};

struct ModelEdge {
  int from = 0, to = 0;  ///< keyframe indices: to_from_from maps keyframe `from` into `to`
  Eigen::Isometry3d to_from_from = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
  bool loop = false;  ///< a loop closure (not a chain edge)
  /// "texture" (register_views on the pair), "texture + surface icp" (then ICP alone from that
  /// pose, edge_surface_condition_ratio), "chain icp" (ICP from the chained pose), "chain"
  /// (the coarse chain's pose with a weak information: nothing could be trusted)
  std::string method;
  RegistrationResult registration;  ///< status and reason say why an edge is weak or rejected
};

struct ModelResult {
  std::vector<int> keyframes;                          ///< view indices, in order
  std::vector<Eigen::Isometry3d> model_from_keyframe;  ///< after the pose graph
  std::vector<Eigen::Isometry3d> model_from_view;      ///< every view (non-keyframes: coarse chain)
  std::vector<ModelEdge> edges;                        ///< chain and loop edges
  std::vector<ModelEdge> rejected_loops;  ///< loop candidates registered but not trusted (why)
  PointCloud model;  ///< fused, model frame (= first view's frame); fields "confidence" (number of
                     ///< keyframes that saw the cell) and "uncertainty" (fused 1-sigma, mm)
  RegistrationStatus status = RegistrationStatus::Failed;
  std::string reason;  ///< why a view or keyframe could not be registered
  double seconds = 0.0;
};

/// Fuses registered clouds (moved into the model frame by model_from_cloud) on a voxel grid: per
/// cell the inverse-variance weighted mean (weights from the "uncertainty" field, 1 without it),
/// the number of clouds that hit the cell ("confidence") and the fused 1-sigma ("uncertainty").
[[nodiscard]] PointCloud fuse_clouds(const std::vector<const PointCloud*>& clouds,
                                     const std::vector<Eigen::Isometry3d>& model_from_cloud,
                                     double voxel_mm);

/// One edge of the pose graph (chain edge or loop closure): keyframe `from` (view `source`)
/// registered onto keyframe `to` (view `target`). Both textured: register_views on the pair from
/// its texture (ModelParams::pairwise), its pose checked against `predicted` (the chain's
/// to_from_from; ModelParams::edge_max_chain_difference_*); an Ambiguous result stays so. Else,
/// or when the texture gave no pose: ICP from `predicted`, trusted only when the surface holds
/// every direction (pairwise.min_condition_ratio_untextured). The edge's registration carries the
/// status and reason; build_model weakens an untrusted chain edge and drops an untrusted loop.
/// Only reads the views when they have normals (build_model computes them first).
[[nodiscard]] ModelEdge register_model_edge(View& source, View& target, int from, int to,
                                            const Eigen::Isometry3d& predicted,
                                            const ModelParams& p = {});

/// progress(done, total, what): called from the calling thread only.
using ModelProgress = std::function<void(int, int, const std::string&)>;

/// Builds the model from views in capture order (each view must overlap the previous one).
/// Views get normals if they lack them. Throws InputError for fewer than 2 views.
[[nodiscard]] ModelResult build_model(std::vector<View>& views, const ModelParams& params = {},
                                      const ModelProgress& progress = {});

}  // namespace inspect3d::reg
