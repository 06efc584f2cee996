// The second half of build_model: chain poses, loop closures, pose graph, fusion.
#include <algorithm>
#include <cmath>

#include "inspect3d/cloud/mls.hpp"
#include "inspect3d/cloud/transform.hpp"
#include "inspect3d/core/error.hpp"
#include "model_internal.hpp"

namespace inspect3d::reg::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The direction the scanner looked at keyframe k's view, in that view's frame.
Eigen::Vector3d viewing_direction(const View& v) {
  if (v.camera) return v.camera->dev_from_world.linear().transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d d = cloud::centroid(v.cloud) - v.viewpoint();
  return d.norm() > 0 ? d.normalized() : Eigen::Vector3d::UnitZ();
}

// An edge that keeps the chain connected when ICP could not refine it: the coarse pose with a
// weak, isotropic information (1 / (1 deg)^2 and 1 / (1 mm)^2), so any trustworthy edge wins.
ModelEdge weak_edge(int from, int to, const Eigen::Isometry3d& init, RegistrationResult r) {
  ModelEdge e;
  e.from = from;
  e.to = to;
  e.to_from_from = init;
  e.information.setZero();
  e.information.diagonal() << 3283.0, 3283.0, 3283.0, 1.0, 1.0, 1.0;
  e.method = "chain";
  e.registration = std::move(r);
  return e;
}

// Loop closures through the same edge registration as the chain (register_model_edge), checked
// against the poses chained through the fine edges; untrusted ones are kept in `rejected`.
void add_loop_closures(std::vector<View>& views, const ModelParams& p, const std::vector<int>& kf,
                       const std::vector<Eigen::Isometry3d>& M, std::vector<ModelEdge>& edges,
                       std::vector<ModelEdge>& rejected, const ModelProgress& progress) {
  const int n = static_cast<int>(kf.size());
  struct Candidate {
    double angle;
    int i, j;
  };
  std::vector<Candidate> cands;
  for (int j = 2; j < n; ++j)
    for (int i = 0; i + 1 < j; ++i) {
      const Eigen::Vector3d di = M[i].linear() * viewing_direction(views[kf[i]]);
      const Eigen::Vector3d dj = M[j].linear() * viewing_direction(views[kf[j]]);
      const double a = std::acos(std::clamp(di.dot(dj), -1.0, 1.0));
      if (a < p.loop_max_angle_deg * kPi / 180.0) cands.push_back({a, i, j});
    }
  std::sort(cands.begin(), cands.end(), [](const auto& a, const auto& b) {
    return a.angle < b.angle || (a.angle == b.angle && (a.j < b.j || (a.j == b.j && a.i < b.i)));
  });
  // At most two loop edges per keyframe: enough to close every loop, bounded cost.
  std::vector<int> used(kf.size(), 0);
  int done = 0;
  for (const auto& c : cands) {
    if (used[c.i] >= 2 || used[c.j] >= 2) continue;
    const Eigen::Isometry3d predicted = M[c.i].inverse() * M[c.j];
    ModelEdge e = register_model_edge(views[kf[c.j]], views[kf[c.i]], c.j, c.i, predicted, p);
    e.loop = true;
    if (progress) progress(++done, static_cast<int>(cands.size()), "loop closures");
    if (!e.registration.trustworthy()) {
      rejected.push_back(std::move(e));
      continue;
    }
    edges.push_back(std::move(e));
    used[c.i]++;
    used[c.j]++;
  }
}

}  // namespace

ModelResult finish_model(std::vector<View>& views, const ModelParams& p, const std::vector<int>& kf,
                         const std::vector<Eigen::Isometry3d>& coarse_init,
                         const std::vector<int>& keyframe_of_view,
                         const std::vector<Eigen::Isometry3d>& keyframe_from_view,
                         std::vector<ModelEdge> chain, std::string reason,
                         std::chrono::steady_clock::time_point start,
                         const ModelProgress& progress) {
  ModelResult out;
  out.keyframes = kf;
  const int n = static_cast<int>(kf.size());
  bool all_trusted = true;
  for (auto& e : chain) {
    if (e.registration.trustworthy()) continue;
    all_trusted = false;
    reason += "keyframe " + std::to_string(e.from) + " (" + views[kf[e.from]].name + "): fine " +
              to_string(e.registration.status) + " (" + e.registration.reason + "); ";
    e = weak_edge(e.from, e.to, coarse_init[e.from], e.registration);
  }
  std::vector<Eigen::Isometry3d> M(kf.size(), Eigen::Isometry3d::Identity());
  for (const auto& e : chain) M[e.from] = M[e.to] * e.to_from_from;
  out.edges = chain;
  if (p.loop_max_angle_deg > 0)
    add_loop_closures(views, p, kf, M, out.edges, out.rejected_loops, progress);
  std::vector<Eigen::Vector3d> centres;
  for (const auto& e : out.edges)
    centres.push_back(e.registration.correspondences > 0
                          ? e.registration.information_centre
                          : (e.to_from_from * cloud::centroid(views[kf[e.from]].cloud)).eval());
  optimize_pose_graph(M, out.edges, centres, p.pose_graph_iterations);
  out.model_from_keyframe = M;
  out.model_from_view.resize(views.size(), Eigen::Isometry3d::Identity());
  for (size_t v = 0; v < views.size(); ++v)
    if (keyframe_of_view[v] >= 0)
      out.model_from_view[v] = M[keyframe_of_view[v]] * keyframe_from_view[v];
  std::vector<const PointCloud*> clouds;
  for (int k = 0; k < n; ++k) clouds.push_back(&views[kf[k]].cloud);
  out.model = fuse_clouds(clouds, M, p.fuse_voxel_mm);
  if (p.smooth_radius_mm > 0 && !out.model.empty()) {
    cloud::MlsParams mp;
    mp.radius_mm = p.smooth_radius_mm;
    PointCloud smoothed = cloud::mls_smooth(out.model, mp).cloud;
    out.model = std::move(smoothed);
  }
  out.status = all_trusted && n >= 2 ? RegistrationStatus::Ok
               : n < 2               ? RegistrationStatus::Failed
                                     : RegistrationStatus::HighResidual;
  if (n < 2) reason += "fewer than 2 keyframes (the part did not move past keyframe_motion); ";
  out.reason = reason;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace inspect3d::reg::detail
