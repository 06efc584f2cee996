#pragma once
// Coarse pose from geometry alone, for untextured machined parts: FPFH (Rusu 2009) on voxel
// down-sampled clouds, mutual nearest matches in feature space, RANSAC on 3-point samples with
// an edge-length prior (as Open3D's CorrespondenceCheckerBasedOnEdgeLength), hypotheses scored
// by overlap on the down-sampled clouds, and a symmetry check: a second hypothesis nearly as good
// as the best but far from it (a symmetric part) makes the result Ambiguous, never silently Ok.
#include <cstdint>

#include "inspect3d/core/point_cloud.hpp"
#include "inspect3d/register/fpfh.hpp"
#include "inspect3d/register/result.hpp"
#include "inspect3d/register/symmetry.hpp"

namespace inspect3d::reg {

struct GeometryCoarseParams {
  float voxel_mm = 0.0f;               ///< down-sampling voxel; required > 0 (2-5 k points/view)
  float feature_radius_voxels = 5.0f;  ///< FPFH radius (Open3D's tutorial value)
  int max_neighbors = 100;             ///< FPFH neighbours kept within the radius
  float inlier_voxels = 1.5f;          ///< pair/overlap inlier distance, in voxels
  bool mutual = true;                  ///< keep only mutual nearest feature matches
  /// Samples per cloud that take part in matching: those whose FPFH is farthest from the cloud's
  /// mean histogram (the "persistent"/unique features of Rusu et al. 2008); flat regions, whose
  /// histograms all look alike, only add random matches. 0 = all. RANSAC scoring uses all.
  int max_match_points = 1500;
  int min_iterations = 2000;  ///< always drawn: symmetric twins must get a chance to show up
  int max_iterations = 20000;
  double confidence = 0.999;       ///< adaptive stop (Fischler & Bolles) after min_iterations
  double edge_length_ratio = 0.9;  ///< edge-length prior on the 3-point samples
  std::uint64_t seed = 1;          ///< deterministic, independent of the thread count
  int hypotheses = 8;              ///< distinct best hypotheses refined and scored
  int refine_iterations = 20;      ///< at most, point-to-point ICP per hypothesis (down-sampled)
  double min_fitness = 0.15;       ///< overlap below this -> Failed (e.g. no common surface)
  double ambiguity_ratio = 0.9;    ///< second / best score at or above this -> Ambiguous ...
  double ambiguity_rotation_deg = 5.0;      ///< ... when it turns more than this from the best
  double ambiguity_translation_voxels = 3;  ///< ... or moves the source centroid more than this
  /// The target's own symmetries (empty = none known): a runner-up that is a twin of the best
  /// under one of them (within the two tolerances above) is the same answer, not an ambiguity.
  SymmetryGroup target_symmetry;
};

/// Wall time of each stage, ms (features: for both clouds when computed inside the call).
struct GeometryStageMs {
  double downsample = 0, fpfh = 0, matching = 0, ransac = 0, refine = 0;
};

/// Down-sampled cloud with its FPFH: compute a model's once and reuse it for every view.
struct GeometryFeatures {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< world point i = centre + points[i]
  std::vector<Eigen::Vector3f> points, normals;      ///< voxel centroids, centred; unit normals
  std::vector<FpfhDescriptor> descriptors;           ///< one per point
  double downsample_ms = 0, fpfh_ms = 0;
};

struct GeometryCoarseResult {
  RegistrationResult registration;  ///< fitness = overlap of the best; Ok, Ambiguous or Failed
  double best_score = 0.0;          ///< overlap fraction of the best hypothesis
  double second_score = 0.0;        ///< of the best one far from it (0 when none)
  Eigen::Isometry3d second_target_from_source = Eigen::Isometry3d::Identity();
  size_t source_samples = 0, target_samples = 0;  ///< after voxel down-sampling
  size_t feature_matches = 0;                     ///< correspondences given to RANSAC
  GeometryStageMs stage_ms;
};

/// Voxel centroids (mean normals, renormalized; points with non-finite normals skipped) and their
/// FPFH. Throws InputError for an empty cloud, missing normals, a valid point with a non-finite
/// position, voxel_mm <= 0, or no point with a finite normal.
[[nodiscard]] GeometryFeatures geometry_features(const PointCloud& cloud,
                                                 const GeometryCoarseParams& params);

/// RANSAC, refinement, scoring and the symmetry check on prepared features (same params as
/// those that made them).
[[nodiscard]] GeometryCoarseResult coarse_from_geometry(const GeometryFeatures& source,
                                                        const GeometryFeatures& target,
                                                        const GeometryCoarseParams& params);

/// geometry_features of both clouds, then the above. Both need normals (cloud::estimate_normals).
[[nodiscard]] GeometryCoarseResult coarse_from_geometry(const PointCloud& source,
                                                        const PointCloud& target,
                                                        const GeometryCoarseParams& params);

}  // namespace inspect3d::reg
