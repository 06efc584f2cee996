// One keyframe edge of build_model (chain or loop closure): the pair registered through
// register_views' own path and checked against the pose the chain predicts.
#include <cmath>
#include <optional>
#include <string>

#include "inspect3d/cloud/transform.hpp"
#include "inspect3d/core/format.hpp"
#include "inspect3d/register/model.hpp"

namespace inspect3d::reg {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// register_views on the pair itself, from its texture: the coarse stage's inlier pairs stay in
// the ICP fit as anchors, the photometric step refines the turn, and the texture pairs' own check
// judges ICP's pose (pairwise.hpp). Geometry coarse is not tried: the chain already gives a pose
// (ICP from it is the fallback), and FPFH from scratch on a turned part can only add twins.
PairwiseResult register_by_texture(View& source, View& target, const IcpTarget& prepared,
                                   const ModelParams& p) {
  PairwiseParams pp = p.pairwise;
  pp.coarse = CoarseMethod::Texture;
  pp.fine = true;
  return register_views(source, target, pp, std::nullopt, &prepared);
}

// Marks `r` Ambiguous when it is farther from the chain's prediction than ModelParams allows:
// the pair and the chain of view-to-view poses cannot both be right.
void check_against_chain(RegistrationResult& r, const Eigen::Isometry3d& predicted,
                         const Eigen::Vector3d& centre, const ModelParams& p) {
  const Eigen::Isometry3d D = r.target_from_source * predicted.inverse();
  const double deg = Eigen::AngleAxisd(D.linear()).angle() * kRadToDeg;
  const double mm = (D * centre - centre).norm();
  if (deg <= p.edge_max_chain_difference_deg && mm <= p.edge_max_chain_difference_mm) return;
  r.status = RegistrationStatus::Ambiguous;
  r.reason = "the pair's pose and the coarse chain's differ by " + format_number(deg, 3) +
             " deg and " + format_number(mm, 3) + " mm (allowed " +
             format_number(p.edge_max_chain_difference_deg, 3) + " deg, " +
             format_number(p.edge_max_chain_difference_mm, 3) + " mm)";
}

// ICP from the chained pose, trusted only when the surface alone holds every direction
// (PairwiseParams::min_condition_ratio_untextured, the rule register_views applies to poses the
// texture did not hold): on a turned part, ICP from any start settles wherever its few features
// fit best and may spin the part about its axis.
RegistrationResult icp_from_chain(const View& source, const IcpTarget& target,
                                  const Eigen::Isometry3d& predicted, const ModelParams& p) {
  RegistrationResult r = icp(source.cloud, target, predicted, p.pairwise.icp);
  if (r.trustworthy() && r.condition_ratio < p.pairwise.min_condition_ratio_untextured) {
    r.status = RegistrationStatus::IllConditioned;
    r.reason =
        "ICP from the chained pose: the surface leaves one direction nearly free "
        "(condition ratio " +
        format_number(r.condition_ratio, 4) + " < " +
        format_number(p.pairwise.min_condition_ratio_untextured, 4) +
        ") and the texture did not register the pair";
  }
  return r;
}

// Where the surface alone holds every direction, ICP's own pose and information are the better
// edge: the photometric step counts every pixel as an independent observation and its information
// outweighs the surface in directions the surface fixes well (photometric.hpp,
// pixels_per_observation), which skews the pose graph. So ICP without anchors is run from the
// texture pose and replaces it when it is trusted, its condition ratio is at least
// edge_surface_condition_ratio, and it stayed within the texture agreement bounds of the start.
std::optional<RegistrationResult> surface_polish(const View& source, const IcpTarget& target,
                                                 const RegistrationResult& texture,
                                                 const ModelParams& p) {
  if (!(p.edge_surface_condition_ratio > 0)) return std::nullopt;
  RegistrationResult r = icp(source.cloud, target, texture.target_from_source, p.pairwise.icp);
  if (!r.trustworthy() || r.condition_ratio < p.edge_surface_condition_ratio) return std::nullopt;
  const Eigen::Isometry3d D = r.target_from_source * texture.target_from_source.inverse();
  const Eigen::Vector3d c = r.information_centre;
  if (Eigen::AngleAxisd(D.linear()).angle() > p.pairwise.texture_agreement_min_rad ||
      (D * c - c).norm() > p.pairwise.texture_agreement_min_mm)
    return std::nullopt;
  return r;
}

ModelEdge edge_from(int from, int to, RegistrationResult r, std::string method) {
  ModelEdge e;
  e.from = from;
  e.to = to;
  e.to_from_from = r.target_from_source;
  e.information = r.information;
  e.registration = std::move(r);
  e.method = std::move(method);
  return e;
}

}  // namespace

ModelEdge register_model_edge(View& source, View& target, int from, int to,
                              const Eigen::Isometry3d& predicted, const ModelParams& p) {
  // The target's ICP structure (kd-tree, normals) once for every ICP of the edge; build_model's
  // views already carry their normals, so register_views would build the same one.
  const IcpTarget prepared(target.cloud, p.pairwise.icp.normal_neighbours,
                           p.pairwise.icp.graph_correspondences);
  std::string why_not_texture = "the views have no texture";
  if (source.has_texture() && target.has_texture() && p.pairwise.coarse != CoarseMethod::None &&
      p.pairwise.coarse != CoarseMethod::Geometry) {
    PairwiseResult q = register_by_texture(source, target, prepared, p);
    if (q.result.trustworthy())
      check_against_chain(q.result, predicted,
                          q.result.target_from_source * cloud::centroid(source.cloud), p);
    if (q.result.trustworthy()) {
      if (std::optional<RegistrationResult> r = surface_polish(source, prepared, q.result, p))
        return edge_from(from, to, std::move(*r), "texture + surface icp");
      return edge_from(from, to, std::move(q.result), "texture");
    }
    // A pair whose texture pose contradicts the chain is not rescued by ICP from the chain.
    if (q.result.status == RegistrationStatus::Ambiguous)
      return edge_from(from, to, std::move(q.result), "texture");
    why_not_texture =
        "texture: " + std::string(to_string(q.result.status)) + " (" + q.result.reason + ")";
  }
  RegistrationResult r = icp_from_chain(source, prepared, predicted, p);
  if (!r.trustworthy()) r.reason = why_not_texture + "; " + r.reason;
  return edge_from(from, to, std::move(r), "chain icp");
}

}  // namespace inspect3d::reg
