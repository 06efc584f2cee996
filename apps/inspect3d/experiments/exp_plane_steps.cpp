// plane_steps: Song2013 Sec. IV-A / Table I. A slightly tilted plane is moved toward the
// projector in 0.1 mm steps; after each move it is reconstructed by every pattern family, a
// plane is fitted, and the step is measured where the fitted planes cross a fixed line through
// the first plane's centre along the true normal.
//
// Motion: along the projector's optical axis, toward the projector (the paper's "head-on
// orientation toward the projector"). Plane normal [0.027, 0.055, 0.998] in the projector frame,
// the orientation the paper measured. The planes are then 0.1 mm * (n . axis) apart along their
// normal; that is the truth the measured steps are compared with.
#include <chrono>
#include <cmath>
#include <sstream>

#include "exp_common.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/format.hpp"
#include "inspect3d/sim/scenes.hpp"

namespace inspect3d::cli {

namespace {

using exp::Scan;
using nlohmann::json;

const std::vector<std::string>& plane_families() {
  static const std::vector<std::string> f = {"gray_phase", "strip_edge", "line_shift",
                                             "multi_frequency"};
  return f;
}

struct Motion {
  Eigen::Vector3d normal;     ///< world, unit, z > 0
  Eigen::Vector3d direction;  ///< world, unit: toward the projector along its optical axis
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< centre of plane 0 (the rig's target)
};

Motion paper_motion(const Rig& rig) {
  const Eigen::Matrix3d world_from_proj =
      rig.projector.device.dev_from_world.rotation().transpose();
  Motion m;
  m.normal = world_from_proj * Eigen::Vector3d(0.027, 0.055, 0.998).normalized();
  if (m.normal.z() < 0) m.normal = -m.normal;
  m.direction = -(world_from_proj * Eigen::Vector3d::UnitZ());  // optical axis points away
  return m;
}

// Where the fitted plane crosses the line start + s * normal.
double crossing(const exp::PlaneFit& f, const Motion& m) {
  return (f.offset() - f.normal.dot(m.start)) / f.normal.dot(m.normal);
}

struct FamilyTrack {
  std::vector<double> crossing_mm;
  std::vector<double> valid_points, fit_rms_um;
  std::string status;
  Eigen::Vector3d first_normal = Eigen::Vector3d::Zero();
};

void measure_plane(exp::SceneScanner& scanner, const Rig& rig, size_t fam, const Motion& m,
                   FamilyTrack& t) {
  const SequenceSpec seq = exp::family_sequence(plane_families()[fam], rig);
  const Scan s = scanner.scan(seq, exp::ScanParams{}, static_cast<int>(fam));
  const exp::PlaneFit fit = exp::fit_plane(exp::cloud_points(s.cloud));
  if (!s.status.empty() || !fit.ok) {
    if (t.status.empty()) t.status = s.status.empty() ? "plane fit failed" : s.status;
    t.crossing_mm.push_back(std::nan(""));
    return;
  }
  if (t.crossing_mm.empty()) t.first_normal = fit.normal;
  t.crossing_mm.push_back(crossing(fit, m));
  t.valid_points.push_back(static_cast<double>(s.cloud.count_valid()));
  t.fit_rms_um.push_back(fit.rms_mm * 1e3);
}

json family_json(const FamilyTrack& t, double truth_mm, const Rig& rig) {
  std::vector<double> steps, errors;
  for (size_t k = 1; k < t.crossing_mm.size(); ++k) {
    const double step = t.crossing_mm[k] - t.crossing_mm[k - 1];
    steps.push_back(exp::round_to(step, 6));
    errors.push_back(exp::round_to((step - truth_mm) * 1e3, 4));
  }
  const exp::Summary e = exp::summarize(errors);
  const Eigen::Vector3d n_proj = rig.projector.device.dev_from_world.rotation() * t.first_normal;
  return {{"steps_mm", steps},
          {"errors_um", errors},
          {"mean_abs_error_um", exp::round_to(e.mean_abs, 4)},
          {"max_abs_error_um", exp::round_to(e.max_abs, 4)},
          {"mean_error_um", exp::round_to(e.mean, 4)},
          {"std_error_um", exp::round_to(e.stddev, 4)},
          {"measured_steps", e.n},
          {"mean_valid_points", exp::round_to(exp::summarize(t.valid_points).mean, 0)},
          {"mean_fit_rms_um", exp::round_to(exp::summarize(t.fit_rms_um).mean, 3)},
          {"fitted_normal_in_projector_frame",
           {exp::round_to(std::abs(n_proj.x()), 4), exp::round_to(std::abs(n_proj.y()), 4),
            exp::round_to(std::abs(n_proj.z()), 4)}},
          {"status", t.status}};
}

}  // namespace

json run_plane_steps(const ExperimentOptions& o) {
  // --quick: a central 320 x 240 window of the sensor at full resolution (line shifting needs
  // the full-resolution sampling of its 1 px lines), 4 planes.
  const Rig rig = o.quick ? exp::crop_camera(exp::paper_rig(), 320, 240) : exp::paper_rig();
  const int planes = o.quick ? 4 : 16;
  const double step_mm = 0.1;
  const Motion m = paper_motion(rig);
  const double truth_mm = step_mm * m.normal.dot(m.direction);
  sim::RenderSettings render;
  render.rays_per_pixel = o.quick ? 1 : 4;

  std::vector<FamilyTrack> tracks(plane_families().size());
  for (int k = 0; k < planes; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    sim::PlaneParams pp;
    pp.centre = m.start + k * step_mm * m.direction;
    pp.normal = m.normal;
    pp.size = {80.0, 60.0};  // larger than the projector's ~64 x 48 mm footprint
    const sim::Scene scene = sim::make_plane_scene(pp);
    render.seed = static_cast<std::uint64_t>(o.seed) * 1000 + k;  // independent noise per plane
    exp::SceneScanner scanner(scene, rig, render, o.progress);
    for (size_t f = 0; f < tracks.size(); ++f) measure_plane(scanner, rig, f, m, tracks[f]);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    exp::log_line(o, "plane " + std::to_string(k + 1) + "/" + std::to_string(planes) + " (" +
                         format_number(sec, 3) + " s)");
  }

  json fam = json::object();
  for (size_t f = 0; f < tracks.size(); ++f)
    fam[plane_families()[f]] = family_json(tracks[f], truth_mm, rig);
  return {{"planes", planes},
          {"commanded_step_mm", step_mm},
          {"motion", "along the projector optical axis, toward the projector"},
          {"step_measured_along", "true plane normal, through the first plane's centre"},
          {"truth_step_along_normal_mm", exp::round_to(truth_mm, 7)},
          {"plane_normal_in_projector_frame", {0.027, 0.055, 0.998}},
          {"noise", exp::noise_settings_json(rig, render)},
          {"families", fam},
          {"paper",
           {{"mean_abs_error_um", 1.4},
            {"max_abs_error_um", 2.2},
            {"steps_mm",
             {0.1021, 0.0993, 0.1014, 0.1011, 0.0980, 0.1012, 0.1008, 0.0978, 0.1020, 0.0992,
              0.0998, 0.0979, 0.1006, 0.0990, 0.1022}}}}};
}

}  // namespace inspect3d::cli
