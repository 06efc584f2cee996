// inspect3d model build VIEW... -o MODEL_DIR: a 360-degree model from views of a hand-turned part.
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "flag_checks.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/format.hpp"
#include "inspect3d/core/json_util.hpp"
#include "inspect3d/core/ply.hpp"
#include "inspect3d/register/model.hpp"
#include "progress.hpp"

namespace inspect3d::cli {
namespace {

using nlohmann::json;

struct ModelOptions {
  std::vector<std::string> views;
  std::string out = "model";
  double keyframe_motion = reg::ModelParams{}.keyframe_motion;
  double voxel = reg::ModelParams{}.fuse_voxel_mm;
  double scale = 1.0;
  bool quiet = false;
};

json poses_json(const reg::ModelResult& r, const std::vector<reg::View>& views) {
  json vj = json::array();
  for (size_t v = 0; v < views.size(); ++v) {
    const auto it = std::find(r.keyframes.begin(), r.keyframes.end(), static_cast<int>(v));
    vj.push_back({{"view", views[v].name},
                  {"keyframe", it == r.keyframes.end() ? -1 : it - r.keyframes.begin()},
                  {"model_from_view", json_util::to_json(r.model_from_view[v])}});
  }
  json ej = json::array();
  for (const auto& e : r.edges)
    ej.push_back({{"from", e.from},
                  {"to", e.to},
                  {"loop", e.loop},
                  {"status", reg::to_string(e.registration.status)},
                  {"fitness", e.registration.fitness},
                  {"inlier_rmse_mm", e.registration.inlier_rmse_mm}});
  return {{"convention",
           "p_model = model_from_view * p_view (mm), 4x4 row-major; model frame = "
           "the first view's frame"},
          {"status", reg::to_string(r.status)},
          {"reason", r.reason},
          {"keyframes", r.keyframes},
          {"views", vj},
          {"edges", ej},
          {"model_points", r.model.size()},
          {"seconds", r.seconds}};
}

int run_model_build(const ModelOptions& o) {
  std::vector<std::filesystem::path> inputs(o.views.begin(), o.views.end());
  check_output_path(o.out, OutputKind::Directory, inputs);
  reg::ViewLoadParams lp;
  lp.scale = o.scale;
  std::vector<reg::View> views;
  Progress progress("model build", o.quiet);
  for (size_t i = 0; i < o.views.size(); ++i) {
    views.push_back(reg::load_view(o.views[i], lp));
    progress.update(static_cast<long>(i + 1), static_cast<long>(o.views.size()), "loading views");
  }
  reg::ModelParams p;
  p.keyframe_motion = o.keyframe_motion;
  p.fuse_voxel_mm = o.voxel;
  const reg::ModelResult r =
      reg::build_model(views, p, [&progress](int done, int total, const std::string& what) {
        progress.update(done, total, what);
      });
  progress.clear();
  write_directory_atomically(o.out, [&](const std::filesystem::path& tmp) {
    write_ply(tmp / "model.ply", r.model);
    write_text_file(tmp / "poses.json", poses_json(r, views).dump(2) + "\n");
  });
  std::cout << "model of " << views.size() << " views: " << r.keyframes.size() << " keyframes, "
            << r.edges.size() << " edges, " << r.model.size() << " points, "
            << reg::to_string(r.status) << (r.reason.empty() ? "" : " (" + r.reason + ")") << " in "
            << format_number(r.seconds, 3) << " s\nwrote " << o.out << "/model.ply and " << o.out
            << "/poses.json\n";
  return r.status == reg::RegistrationStatus::Ok ? 0 : 1;
}

}  // namespace

void add_model_command(CLI::App& app, int& exit_code) {
  CLI::App* model =
      app.add_subcommand("model", "360-degree models from views of a hand-turned part");
  model->require_subcommand(1);
  auto o = std::make_shared<ModelOptions>();
  CLI::App* build = model->add_subcommand(
      "build",
      "Register views in capture order (coarse every view, fine at keyframes, loop closure, pose "
      "graph) and fuse them. Exit 0 when every keyframe registered trustworthily, 1 otherwise");
  build->add_option("views", o->views, "Views in capture order (capture dirs, PLY, PCD)")
      ->required()
      ->expected(2, 100000);
  build->add_option("-o,--output", o->out, "Model directory (model.ply, poses.json)")
      ->capture_default_str();
  build
      ->add_option("--keyframe-motion", o->keyframe_motion,
                   "Motion since the last keyframe (rad + mm/40) that makes a new keyframe")
      ->capture_default_str()
      ->check(kPositive);
  build->add_option("--voxel", o->voxel, "Fusion voxel (mm)")
      ->capture_default_str()
      ->check(kPositive);
  build->add_option("--scale", o->scale, "Multiply PLY/PCD coordinates by this (1000 for metres)")
      ->capture_default_str()
      ->check(kPositive);
  build->add_flag("--quiet,-q", o->quiet, "No progress display (it is shown only on a terminal)");
  build->callback([o, &exit_code] { exit_code = run_model_build(*o); });
}

}  // namespace inspect3d::cli
