#pragma once
// Internal pieces of build_model (model.cpp): the pose graph and the fusion.
#include <chrono>
#include <string>
#include <vector>

#include "inspect3d/register/model.hpp"

namespace inspect3d::reg::detail {

/// Error of an edge in the ICP information's parametrization: a left increment in the `to` frame,
/// rotation vector and the displacement of `centre` (the source centroid in the `to` frame), so
/// e^T information e is the ICP cost change (icp.hpp, RegistrationResult::information).
[[nodiscard]] Eigen::Matrix<double, 6, 1> edge_error(
    const Eigen::Isometry3d& predicted_to_from_from, const Eigen::Isometry3d& measured,
    const Eigen::Vector3d& centre);

/// Gauss-Newton over the keyframe poses (model_from_keyframe; keyframe 0 fixed), minimizing the
/// sum of edge_error^T information edge_error. Returns the final cost.
double optimize_pose_graph(std::vector<Eigen::Isometry3d>& model_from_keyframe,
                           const std::vector<ModelEdge>& edges,
                           const std::vector<Eigen::Vector3d>& edge_centres, int iterations);

/// The part of build_model after the coarse and fine threads: chain poses, loop closures, pose
/// graph, every view's pose, fusion and the status.
[[nodiscard]] ModelResult finish_model(
    std::vector<View>& views, const ModelParams& p, const std::vector<int>& keyframes,
    const std::vector<Eigen::Isometry3d>& coarse_init, const std::vector<int>& keyframe_of_view,
    const std::vector<Eigen::Isometry3d>& keyframe_from_view, std::vector<ModelEdge> chain_edges,
    std::string reason, std::chrono::steady_clock::time_point start, const ModelProgress& progress);

}  // namespace inspect3d::reg::detail
