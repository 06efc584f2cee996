// inspect3d simulate --motion hand-turned: a part turned by hand in front of the scanner, one
// capture (or fast organized view) per pose, with every true pose written down.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/capture.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/format.hpp"
#include "inspect3d/core/json_util.hpp"
#include "inspect3d/core/ply.hpp"
#include "inspect3d/core/rig.hpp"
#include "inspect3d/sim/capture_writer.hpp"
#include "inspect3d/sim/motion.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect3d/sim/view.hpp"
#include "progress.hpp"
#include "sequence_arg.hpp"
#include "simulate_run.hpp"

namespace inspect3d::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<Eigen::Isometry3d> read_poses(const std::string& path) {
  const json j = json_util::load_file(path);
  const json& list = json_util::member(j, "views", path, "views");
  if (!list.is_array() || list.empty())
    throw input_error(path, "views", "expected a non-empty array of {\"world_from_part\": 4x4}");
  std::vector<Eigen::Isometry3d> poses;
  for (size_t k = 0; k < list.size(); ++k) {
    const std::string field = "views[" + std::to_string(k) + "]";
    poses.push_back(json_util::rigid_transform(
        json_util::member(list[k], "world_from_part", path, field + ".world_from_part"), path,
        field + ".world_from_part"));
  }
  return poses;
}

std::vector<Eigen::Isometry3d> make_poses(const SimulateOptions& o, const sim::Scene& scene) {
  if (!o.poses.empty()) return read_poses(o.poses);
  sim::HandTurnedParams p;
  p.views = o.views;
  p.seed = o.motion_seed;
  // The hand holds the part's bounding-box centre where the rig looks (the default rig aims
  // at the world origin).
  p.part_centre = scene.merged_mesh().bounds().center().cast<double>();
  return sim::hand_turned_poses(p);
}

std::string view_name(size_t k) {
  char name[32];
  std::snprintf(name, sizeof name, "view_%03zu", k);
  return name;
}

json poses_json(const std::vector<Eigen::Isometry3d>& poses, const SimulateOptions& o,
                const sim::Scene& scene, const std::string& suffix) {
  json views = json::array();
  for (size_t k = 0; k < poses.size(); ++k)
    views.push_back(
        {{"name", view_name(k) + suffix}, {"world_from_part", json_util::to_json(poses[k])}});
  return {{"scene", scene.name},
          {"motion", o.poses.empty() ? "hand-turned" : "poses file"},
          {"motion_seed", o.motion_seed},
          {"texture", o.texture},
          {"convention", "p_world = world_from_part * p_part (mm), 4x4 row-major"},
          {"views", views}};
}

// Pixels of a written capture where a camera sees a surface the projector lights.
size_t capture_lit_pixels(const fs::path& dir) {
  size_t n = 0;
  for (size_t lit : lit_pixels_per_camera(dir, load_manifest(dir))) n += lit;
  return n;
}

// One line for the views that see nothing (the exit code says whether any view saw something).
void warn_dark_views(const std::vector<std::string>& dark, size_t views) {
  if (dark.empty() || dark.size() == views) return;
  std::string names;
  for (size_t i = 0; i < dark.size() && i < 5; ++i) names += (i ? ", " : "") + dark[i];
  std::cerr << "inspect3d: warning: " << dark.size() << " of " << views
            << " views see no lit surface (" << names << (dark.size() > 5 ? ", ..." : "") << ")\n";
}

}  // namespace

int run_motion_simulation(const SimulateOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<fs::path> inputs{o.scene, o.rig};
  if (!o.poses.empty()) inputs.push_back(o.poses);
  check_output_path(o.out, OutputKind::Directory, inputs);
  if (o.view_kind != "capture" && o.view_kind != "cloud")
    throw InputError("--view-kind: expected 'capture' or 'cloud', got '" + o.view_kind + "'");
  if (o.texture != "none" && o.texture != "speckle")
    throw InputError("--texture: expected 'none' or 'speckle', got '" + o.texture + "'");
  sim::Scene scene = scene_from_arg(o.scene, o.data);
  if (o.texture == "speckle") sim::apply_solid_texture(scene, {sim::SolidTexture::Kind::Speckle});
  const Rig rig = sim::binned_rig(rig_from_arg(o.rig), o.binning);
  const PinholeModel& proj = rig.projector.device.model;
  const SequenceSpec seq = sequence_from_arg(o.sequence, proj.width, proj.height);
  const auto poses = make_poses(o, scene);
  const bool clouds = o.view_kind == "cloud";
  size_t lit = 0;
  std::vector<std::string> dark;  // views that see no lit surface
  Progress progress("simulate", o.quiet);
  write_directory_atomically(o.out, [&](const fs::path& tmp) {
    for (size_t k = 0; k < poses.size(); ++k) {
      const sim::Scene posed = sim::posed_scene(scene, poses[k]);
      sim::RenderSettings render = o.render;
      render.seed = o.render.seed + k;  // independent noise per view
      size_t view_lit = 0;
      if (clouds) {
        sim::ViewParams vp;
        vp.render = render;
        const PointCloud cloud = sim::render_view(posed, rig, vp);
        view_lit = cloud.count_valid();
        write_ply(tmp / (view_name(k) + ".ply"), cloud);
      } else {
        const std::string what =
            "view " + std::to_string(k + 1) + "/" + std::to_string(poses.size()) + ", frame";
        sim::write_capture(tmp / view_name(k), posed, rig, seq, render, progress.callback(what));
        view_lit = capture_lit_pixels(tmp / view_name(k));
      }
      progress.update(static_cast<long>(k + 1), static_cast<long>(poses.size()), "view");
      if (view_lit == 0) dark.push_back(view_name(k));
      lit += view_lit;
    }
    progress.clear();
    write_text_file(tmp / "poses.json",
                    poses_json(poses, o, scene, clouds ? ".ply" : "").dump(2) + "\n");
  });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "simulated " << poses.size() << " hand-turned views of '" << scene.name << "' ("
            << (clouds ? "organized clouds" : "captures, sequence '" + seq.family + "'")
            << ", texture " << o.texture << ") in " << format_number(seconds, 3) << " s\nwrote "
            << o.out << "/poses.json and " << o.out << "/" << view_name(0) << (clouds ? ".ply" : "")
            << " ..\n";
  warn_dark_views(dark, poses.size());
  return check_any_lit(lit);
}

}  // namespace inspect3d::cli
