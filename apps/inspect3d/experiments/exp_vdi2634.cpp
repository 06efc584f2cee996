// vdi2634: calibrated end-to-end accuracy after VDI/VDE 2634 Part 2 (VDI2634 in
// docs/references.md). The two-camera + projector rig (exp_vdi2634.hpp, true_rig) is calibrated
// from simulated checkerboard and ChArUco captures; artefacts are then rendered with the TRUE rig
// and reconstructed with each calibration and, as the noise floor, with the exact rig:
//  - probing error form P_F and size P_S on a Ø10 mm sphere at 5 positions in the volume,
//  - sphere-spacing error SD on a ball bar (2 x Ø8 mm, 25 mm apart) at 7 positions/orientations,
//  - flatness error F on a 48 x 36 mm plane at 5 orientations,
// for the camera-projector pair (cam0 + projector) and the binocular pair (cam0 + cam1, projector
// uncalibrated, sl::match_phase); then the Song2013 plane steps (exp_vdi2634_steps.cpp) with
// the camera-projector pair. Measuring volume 40 x 30 x 10 mm (inside the ~52 x 39 mm field
// and the depth of field at 150 mm): L0 = 51 mm, sphere 0.2 L0, ball bar 0.5 L0 (VDI 2634-2
// asks 0.1-0.2 L0 and >= 0.3 L0).
#include "exp_vdi2634.hpp"

#include <chrono>
#include <cmath>
#include <numbers>

#include "inspect3d/core/format.hpp"
#include "inspect3d/sim/scenes.hpp"

namespace inspect3d::cli {

namespace {

using nlohmann::json;
using vdi::RigUnderTest;

constexpr double kProbeRadius = 5.0, kBarRadius = 4.0, kBarLength = 25.0, kSelectMm = 1.0;

struct BarPose {
  Eigen::Vector3d centre, direction;
};

std::vector<Eigen::Vector3d> probe_positions(bool quick) {
  std::vector<Eigen::Vector3d> p = {
      {0, 0, 0}, {-12, -9, -4}, {12, 9, -4}, {12, -9, 4}, {-12, 9, 4}};
  if (quick) p.resize(2);
  return p;
}

// VDI 2634-2: 7 positions spanning the volume: the two lateral axes, both face
// diagonals, two tilted through the depth, one space diagonal off-centre.
std::vector<BarPose> bar_poses(bool quick) {
  std::vector<BarPose> b = {{{0, 0, 0}, {1, 0, 0}},        {{0, 0, 0}, {0, 1, 0}},
                            {{0, 0, 0}, {0.8, 0.6, 0}},    {{0, 0, 0}, {-0.8, 0.6, 0}},
                            {{0, 4, 0}, {1, 0, 0.3}},      {{4, 0, 0}, {0, 1, 0.3}},
                            {{2, -2, -1}, {0.8, 0.6, 0.3}}};
  for (BarPose& p : b) p.direction.normalize();
  if (quick) b.resize(3);
  return b;
}

std::vector<Eigen::Vector3d> plane_normals(bool quick) {
  const double t = 20.0 * std::numbers::pi / 180.0;
  std::vector<Eigen::Vector3d> n = {{0, 0, 1},
                                    {std::sin(t), 0, std::cos(t)},
                                    {-std::sin(t), 0, std::cos(t)},
                                    {0, std::sin(t), std::cos(t)},
                                    {0, -std::sin(t), std::cos(t)}};
  if (quick) n.resize(2);
  return n;
}

sim::Scene spheres_scene(const std::vector<Eigen::Vector3d>& centres, double radius) {
  sim::Scene scene;
  for (const Eigen::Vector3d& c : centres) {
    sim::SphereParams sp;
    sp.centre = c;
    sp.radius = radius;
    const sim::Scene one = sim::make_sphere_scene(sp);
    scene.spheres.insert(scene.spheres.end(), one.spheres.begin(), one.spheres.end());
    scene.meshes.insert(scene.meshes.end(), one.meshes.begin(), one.meshes.end());
  }
  scene.name = "vdi2634_spheres";
  return scene;
}

// Figures of one rig under test in one mode, over all artefact positions.
struct Tally {
  std::vector<double> form, form_all, size, spacing, flat, flat_all;
  std::vector<size_t> probe_points, plane_points;
};

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::isnan(x) ? x : std::max(m, std::abs(x));
  return m;
}

std::vector<double> rounded(const std::vector<double>& v, int digits) {
  std::vector<double> out;
  for (double x : v) out.push_back(exp::round_to(x, digits));
  return out;
}

json tally_json(const Tally& t) {
  return {{"probing_form_um", exp::round_to(max_abs(t.form), 2)},
          {"probing_form_all_points_um", exp::round_to(max_abs(t.form_all), 2)},
          {"probing_size_max_abs_um", exp::round_to(max_abs(t.size), 2)},
          {"sphere_spacing_max_abs_um", exp::round_to(max_abs(t.spacing), 2)},
          {"flatness_um", exp::round_to(max_abs(t.flat), 2)},
          {"flatness_all_points_um", exp::round_to(max_abs(t.flat_all), 2)},
          {"probing_form_per_position_um", rounded(t.form, 2)},
          {"probing_size_per_position_um", rounded(t.size, 2)},
          {"sphere_spacing_per_position_um", rounded(t.spacing, 2)},
          {"flatness_per_orientation_um", rounded(t.flat, 2)},
          {"probe_points", t.probe_points},
          {"plane_points", t.plane_points}};
}

struct Run {
  const ExperimentOptions& o;
  Rig truth;
  SequenceSpec sequence;
  sim::RenderSettings render;
  std::vector<RigUnderTest> rigs;
  std::vector<Tally> tallies[2];  ///< [binocular][rig]
  int renders = 0;

  vdi::Rendered shoot(const sim::Scene& scene) {
    sim::RenderSettings rs = render;
    rs.seed = render.seed * 100 + static_cast<std::uint64_t>(renders++);
    vdi::Rendered r = vdi::render(scene, truth, sequence, rs);
    count_step(o, "scans");
    return r;
  }
  template <class Measure>
  void each_rig(vdi::Rendered& r, Measure&& measure) {
    for (int bino = 0; bino < 2; ++bino)
      for (size_t k = 0; k < rigs.size(); ++k)
        measure(tallies[bino][k], rigs[k], vdi::reconstruct(r, rigs[k].rig, sequence, bino == 1));
  }
};

void measure_probing(Run& run) {
  for (const Eigen::Vector3d& c : probe_positions(run.o.quick)) {
    vdi::Rendered r = run.shoot(spheres_scene({c}, kProbeRadius));
    run.each_rig(r, [&](Tally& t, const RigUnderTest& rig, const auto& pts) {
      const vdi::SphereFigures f =
          vdi::sphere_figures(pts, rig.rig_from_world * c, kProbeRadius, kSelectMm);
      t.form.push_back(f.form_um), t.form_all.push_back(f.form_all_um);
      t.size.push_back(f.size_um), t.probe_points.push_back(f.points);
    });
  }
}

void measure_ball_bar(Run& run) {
  for (const BarPose& b : bar_poses(run.o.quick)) {
    const Eigen::Vector3d a = b.centre - 0.5 * kBarLength * b.direction;
    const Eigen::Vector3d c = b.centre + 0.5 * kBarLength * b.direction;
    vdi::Rendered r = run.shoot(spheres_scene({a, c}, kBarRadius));
    run.each_rig(r, [&](Tally& t, const RigUnderTest& rig, const auto& pts) {
      const vdi::SphereFigures fa =
          vdi::sphere_figures(pts, rig.rig_from_world * a, kBarRadius, kSelectMm);
      const vdi::SphereFigures fc =
          vdi::sphere_figures(pts, rig.rig_from_world * c, kBarRadius, kSelectMm);
      const bool ok = fa.points >= 10 && fc.points >= 10;
      t.spacing.push_back(ok ? ((fa.centre - fc.centre).norm() - kBarLength) * 1e3 : std::nan(""));
    });
  }
}

void measure_planes(Run& run) {
  for (const Eigen::Vector3d& n : plane_normals(run.o.quick)) {
    sim::PlaneParams pp;
    pp.normal = n;
    vdi::Rendered r = run.shoot(sim::make_plane_scene(pp));
    run.each_rig(r, [&](Tally& t, const RigUnderTest&, const auto& pts) {
      const vdi::PlaneFigures f = vdi::plane_figures(pts);
      t.flat.push_back(f.flatness_um), t.flat_all.push_back(f.flatness_all_um);
      t.plane_points.push_back(f.points);
    });
  }
}

// The goal of issue 10: P_F and F within 2x of the exact rig's, SD <= 10 um.
json goal_json(const json& mode) {
  json g = json::object();
  const json& e = mode["exact"];
  for (const auto& [name, f] : mode.items()) {
    if (name == "exact") continue;
    const bool pf = f["probing_form_um"].get<double>() <= 2.0 * e["probing_form_um"].get<double>();
    const bool fl = f["flatness_um"].get<double>() <= 2.0 * e["flatness_um"].get<double>();
    const bool sd = f["sphere_spacing_max_abs_um"].get<double>() <= 10.0;
    g[name] = {{"probing_form_within_2x_exact", pf},
               {"flatness_within_2x_exact", fl},
               {"sphere_spacing_within_10um", sd},
               {"met", pf && fl && sd}};
  }
  return g;
}

}  // namespace

json run_vdi2634(const ExperimentOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  Run run{o, vdi::true_rig(o.quick ? 2 : 1), {}, {}, {}, {}, 0};
  run.sequence = exp::family_sequence("gray_phase", run.truth);
  run.render.seed = o.seed;
  run.render.rays_per_pixel = o.quick ? 1 : 4;
  run.rigs.push_back({"exact", run.truth, Eigen::Isometry3d::Identity()});
  json calibrations = json::object();
  for (sl::BoardType type : {sl::BoardType::Checkerboard, sl::BoardType::Charuco}) {
    // 8 poses (ChArUco: + 3 partly outside the view); --quick: 6 (+ 2), for the test's time.
    const vdi::Calibration c = vdi::calibrate(run.truth, type, o.quick ? 6 : 8, run.render, o);
    calibrations[c.board] = c.summary;
    run.rigs.push_back({c.board, c.result.rig, run.truth.cameras[0].device.dev_from_world});
    exp::log_line(o, c.board + " calibration: " + c.summary.dump());
  }
  for (auto& t : run.tallies) t.resize(run.rigs.size());
  measure_probing(run);
  measure_ball_bar(run);
  measure_planes(run);
  const json steps =
      vdi::plane_steps(run.truth, run.rigs, run.sequence, run.render, o.quick ? 3 : 16, o);
  json modes = json::object();
  for (int bino = 0; bino < 2; ++bino) {
    json m = json::object();
    for (size_t k = 0; k < run.rigs.size(); ++k)
      m[run.rigs[k].name] = tally_json(run.tallies[bino][k]);
    modes[bino ? "binocular" : "camera_projector"] = m;
    exp::log_line(o, std::string(bino ? "binocular" : "camera-projector") + ": " + m.dump());
  }
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {{"standard", "VDI/VDE 2634 Part 2 (2012)"},
          {"measuring_volume_mm", {40, 30, 10}},
          {"probing_sphere_diameter_mm", 2 * kProbeRadius},
          {"ball_bar", {{"sphere_diameter_mm", 2 * kBarRadius}, {"spacing_mm", kBarLength}}},
          {"plane_size_mm", {48, 36}},
          {"discarded_fraction", 0.003},
          {"sequence", sequence_to_json(run.sequence)},
          {"noise", exp::noise_settings_json(run.truth, run.render)},
          {"calibrations", calibrations},
          {"camera_projector", modes["camera_projector"]},
          {"binocular", modes["binocular"]},
          {"plane_steps_camera_projector", steps},
          {"goal",
           {{"camera_projector", goal_json(modes["camera_projector"])},
            {"binocular", goal_json(modes["binocular"])}}},
          {"seconds", exp::round_to(sec, 1)}};
}

}  // namespace inspect3d::cli
