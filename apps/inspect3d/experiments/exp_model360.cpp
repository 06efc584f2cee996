// inspect3d experiment model360: a hand-turned sequence around all sides of the part, built into
// a 360-degree model (keyframes, coarse + fine threads, loop closure, pose graph, fusion); the
// fused model is compared with the true mesh (exact point-to-mesh distances) and every
// keyframe's pose with the simulator's truth.
#include <algorithm>
#include <cmath>

#include "exp_views.hpp"
#include "experiment.hpp"
#include "inspect3d/cloud/mls.hpp"
#include "inspect3d/register/model.hpp"
#include "inspect3d/sim/mesh_distance.hpp"

namespace inspect3d::cli {
namespace {

using nlohmann::json;

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

json distance_stats(const sim::MeshDistance& md, const PointCloud& c) {
  std::vector<Eigen::Vector3d> pts;
  for (size_t i = 0; i < c.size(); ++i)
    if (c.is_valid(i) && c.positions[i].allFinite())
      pts.push_back(c.origin + c.positions[i].cast<double>());
  const auto cp = md.closest_all(pts);
  std::vector<double> d;
  double sum = 0.0, sum_signed = 0.0;
  for (const auto& x : cp) {
    d.push_back(x.distance * 1000.0);
    sum += x.distance * 1000.0;
    sum_signed += x.signed_distance * 1000.0;
  }
  const double n = std::max<double>(1.0, static_cast<double>(d.size()));
  return {{"points", d.size()},
          {"mean_distance_um", sum / n},
          {"mean_signed_distance_um", sum_signed / n},
          {"p95_distance_um", quantile(d, 0.95)},
          {"max_distance_um", d.empty() ? 0.0 : *std::max_element(d.begin(), d.end())}};
}

json run_part(const exp::PartSpec& spec, const ExperimentOptions& o) {
  const int n_views = o.quick ? 24 : 96;
  const sim::Scene scene = exp::part_scene(spec, o);
  exp::ViewSet set =
      exp::hand_turned_views(scene, exp::view_rig(), n_views, o.seed, o.seed, o.quick ? 1 : 2);
  if (o.log) *o.log << spec.label() << ": " << n_views << " views rendered\n";
  TriangleMesh truth = scene.merged_mesh();
  truth.transform(set.world_from_part[0]);  // the model frame is the first view's frame
  const sim::MeshDistance md(truth);
  const json single = distance_stats(md, set.views[0].cloud);
  reg::ModelParams p;
  const reg::ModelResult r =
      reg::build_model(set.views, p, [&o](int done, int total, const std::string& what) {
        if (o.progress) o.progress->update(done, total, what);
      });
  if (o.progress) o.progress->clear();
  std::vector<double> rot, trans;
  const Eigen::Vector3d centre =
      set.world_from_part[0] * scene.merged_mesh().bounds().center().cast<double>();
  for (int v : r.keyframes) {
    const Eigen::Isometry3d t =
        set.world_from_part[0] * set.world_from_part[static_cast<size_t>(v)].inverse();
    const exp::PoseError e =
        exp::pose_error(r.model_from_view[static_cast<size_t>(v)], t, t.inverse() * centre);
    rot.push_back(e.rotation_deg);
    trans.push_back(e.translation_um);
  }
  // The same keyframes fused with their true poses: what the fusion gives without pose error.
  std::vector<const PointCloud*> clouds;
  std::vector<Eigen::Isometry3d> true_poses;
  for (int v : r.keyframes) {
    clouds.push_back(&set.views[static_cast<size_t>(v)].cloud);
    true_poses.push_back(set.world_from_part[0] *
                         set.world_from_part[static_cast<size_t>(v)].inverse());
  }
  PointCloud fused_true = reg::fuse_clouds(clouds, true_poses, p.fuse_voxel_mm);
  if (p.smooth_radius_mm > 0) {
    cloud::MlsParams mp;
    mp.radius_mm = p.smooth_radius_mm;
    fused_true = cloud::mls_smooth(fused_true, mp).cloud;
  }
  const json with_true_poses = distance_stats(md, fused_true);
  int loops = 0;
  for (const auto& e : r.edges) loops += e.loop;
  return {{"views", n_views},
          {"keyframes", r.keyframes.size()},
          {"loop_edges", loops},
          {"status", reg::to_string(r.status)},
          {"reason", r.reason},
          {"model_vs_true_mesh", distance_stats(md, r.model)},
          {"single_view_vs_true_mesh", single},
          {"model_from_true_poses_vs_true_mesh", with_true_poses},
          {"keyframe_pose_max_rotation_error_deg",
           rot.empty() ? 0.0 : *std::max_element(rot.begin(), rot.end())},
          {"keyframe_pose_max_displacement_error_um",
           trans.empty() ? 0.0 : *std::max_element(trans.begin(), trans.end())},
          {"seconds", r.seconds}};
}

}  // namespace

json run_model360(const ExperimentOptions& o) {
  json res = json::object();
  const std::vector<exp::PartSpec> parts =
      o.quick ? std::vector<exp::PartSpec>{{"bunny", true}}
              : std::vector<exp::PartSpec>{{"bunny", true}, {"end_cover", true}};
  for (const auto& spec : parts)
    if (case_selected(o, spec.label())) res[spec.label()] = run_part(spec, o);
  res["fusion_voxel_mm"] = reg::ModelParams{}.fuse_voxel_mm;
  res["scan_noise_um"] = 45;
  return res;
}

}  // namespace inspect3d::cli
