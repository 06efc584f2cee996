// inspect3d simulate: renders a structured-light capture of a scene with the virtual scanner.
#include <chrono>
#include <iostream>

#include "commands.hpp"
#include "data_paths.hpp"
#include "flag_checks.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/capture.hpp"
#include "inspect3d/core/format.hpp"
#include "inspect3d/core/image_io.hpp"
#include "inspect3d/core/rig.hpp"
#include "inspect3d/sim/capture_writer.hpp"
#include "inspect3d/sim/motion.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect3d/sim/view.hpp"
#include "progress.hpp"
#include "sequence_arg.hpp"
#include "simulate_run.hpp"

namespace inspect3d::cli {

Rig rig_from_arg(const std::string& arg) {
  return arg == "default" ? default_rig() : load_rig(arg);
}

sim::Scene scene_from_arg(const std::string& arg, const std::string& data_flag) {
  if (arg != "bunny") return sim::build_scene(arg);
  const std::filesystem::path mesh =
      data_file(data_folder_for(data_flag), "meshes/stanford-bunny.obj", "--scene bunny");
  return sim::build_named_scene("bunny", {{"path", mesh.string()}});
}

int check_any_lit(size_t lit_pixels) {
  if (lit_pixels > 0) return 0;
  std::cerr << "inspect3d: warning: the simulation lit no pixel in any camera (the scene is "
               "outside the view of the rig); the output is written but nothing can be "
               "reconstructed from it\n";
  return 1;
}

namespace {

void print_summary(const SimulateOptions& o, const std::string& shown_out, const sim::Scene& scene,
                   const CaptureManifest& m, double seconds) {
  std::cout << "simulated scene '" << scene.name << "' with sequence '" << m.sequence.family
            << "' (" << m.frames.size() << " frames, " << o.render.rays_per_pixel
            << " rays/pixel, seed " << o.render.seed << ") in " << format_number(seconds, 3)
            << " s\n";
  for (const auto& c : m.cameras) {
    const RigCamera* cam = m.rig.camera(c.camera);
    std::cout << "  " << c.camera << ": " << c.files.size() << " frames " << cam->device.model.width
              << "x" << cam->device.model.height << ", " << c.bit_depth << "-bit PNG, "
              << (c.files.empty() ? "" : c.files.front()) << " .. "
              << (c.files.empty() ? "" : c.files.back()) << "\n";
    std::cout << "  " << c.camera << " ground truth: " << c.ground_truth.depth << ", "
              << c.ground_truth.xyz << ", " << c.ground_truth.proj_uv << ", " << c.ground_truth.mask
              << "\n";
  }
  std::cout << "  scene mesh: " << m.scene_mesh << "\n";
  std::cout << "wrote " << shown_out << "/manifest.json\n";
}

// A scene outside every camera's view renders without error but is of no use: say so once
// (exit 1); when some camera sees the scene, name each camera that sees nothing.
int check_lit(const std::string& capture_dir, const CaptureManifest& m) {
  const std::vector<size_t> lit = lit_pixels_per_camera(capture_dir, m);
  size_t total = 0;
  for (size_t n : lit) total += n;
  for (size_t c = 0; c < lit.size() && total > 0; ++c)
    if (lit[c] == 0)
      std::cerr << "inspect3d: warning: " << m.cameras[c].camera
                << " sees no lit surface (the scene is outside its view or the projector's)\n";
  return check_any_lit(total);
}

}  // namespace

std::vector<size_t> lit_pixels_per_camera(const std::filesystem::path& capture_dir,
                                          const CaptureManifest& m) {
  std::vector<size_t> lit;
  for (const CameraFrames& c : m.cameras) {
    size_t n = 0;
    for (float v : read_gray_image(capture_dir / c.ground_truth.mask).values.pixels)
      n += v > 0 ? 1 : 0;
    lit.push_back(n);
  }
  return lit;
}

int run_simulation(const SimulateOptions& o, const std::string& shown_out) {
  const auto start = std::chrono::steady_clock::now();
  // Everything that can be wrong with the input is checked before the first byte is written,
  // the output path first (it is the cheapest check, and rendering takes seconds).
  check_output_path(o.out, OutputKind::Directory, {o.scene, o.rig});
  sim::Scene scene = scene_from_arg(o.scene, o.data);
  if (o.texture == "speckle") sim::apply_solid_texture(scene, {sim::SolidTexture::Kind::Speckle});
  const Rig rig = sim::binned_rig(rig_from_arg(o.rig), o.binning);
  const PinholeModel& proj = rig.projector.device.model;
  const SequenceSpec seq = sequence_from_arg(o.sequence, proj.width, proj.height);
  {
    Progress progress("simulate", o.quiet);
    sim::write_capture(o.out, scene, rig, seq, o.render, progress.callback("frame"));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const CaptureManifest m = load_manifest(o.out);
  print_summary(o, shown_out.empty() ? o.out : shown_out, scene, m, seconds);
  return check_lit(o.out, m);
}

void add_simulate_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<SimulateOptions>();
  std::string scenes;
  for (const auto& n : sim::scene_names()) scenes += (scenes.empty() ? "" : ", ") + n;
  CLI::App* sub = app.add_subcommand(
      "simulate",
      "Render a structured-light capture with the virtual scanner (frames + ground truth)");
  sub->add_option("--scene", o->scene, "Scene name (" + scenes + ") or scene JSON file")
      ->capture_default_str();
  sub->add_option("--rig", o->rig, "Rig JSON file (docs/capture-format.md), or 'default'")
      ->capture_default_str();
  sub->add_option("--sequence", o->sequence, kSequenceHelp)->capture_default_str();
  sub->add_option(
         "-o,--output", o->out,
         "Capture directory to write: new, empty, or one inspect3d wrote (replaced atomically)")
      ->capture_default_str();
  sub->add_option("--rays-per-pixel", o->render.rays_per_pixel,
                  "Stratified jittered camera rays per pixel (1 = pixel centre only)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  sub->add_option("--seed", o->render.seed, "Seed of the sub-pixel jitter and sensor noise")
      ->capture_default_str();
  sub->add_option("--threads", o->render.threads, "Worker threads (0 = all cores)")
      ->capture_default_str()
      ->check(kNonNegative);
  sub->add_flag("!--no-noise", o->render.noise, "Turn off shot and read noise (default: on)");
  sub->add_flag("!--no-blur", o->render.blur,
                "Turn off camera and projector defocus (default: on)");
  sub->add_flag("!--no-gamma", o->render.gamma, "Ignore the sensor gamma (default: applied)");
  sub->add_option("--motion", o->motion,
                  "none, or hand-turned: a sequence of views of the part turned by hand "
                  "(OUT/poses.json + OUT/view_NNN)")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "hand-turned"}));
  sub->add_option("--views", o->views, "Views of a hand-turned sequence")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  sub->add_option("--poses", o->poses,
                  "Hand-turned: poses.json ({\"views\": [{\"world_from_part\": 4x4}]}) to "
                  "render instead of generated poses");
  sub->add_option("--motion-seed", o->motion_seed, "Seed of the generated hand motion")
      ->capture_default_str();
  sub->add_option("--texture", o->texture,
                  "Part texture: none, or speckle (printed/painted pattern on every side)")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "speckle"}));
  sub->add_option("--view-kind", o->view_kind,
                  "Hand-turned views as 'capture' (fringe sequence, reconstructed later) or "
                  "'cloud' (fast organized PLY: white frame + ground truth + modelled noise)")
      ->capture_default_str()
      ->check(CLI::IsMember({"capture", "cloud"}));
  sub->add_option("--binning", o->binning, "Camera binning (2: 1280x960 -> 640x480)")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  sub->add_option("--data", o->data,
                  "Shared data folder, for --scene bunny (default: $INSPECT3D_DATA, else the "
                  "shared/data found in a folder above the executable)");
  sub->add_flag("--quiet,-q", o->quiet, "No progress display (it is shown only on a terminal)");
  sub->callback([o, &exit_code] {
    const bool motion = o->motion != "none" || !o->poses.empty();
    exit_code = motion ? run_motion_simulation(*o) : run_simulation(*o);
  });
}

}  // namespace inspect3d::cli
