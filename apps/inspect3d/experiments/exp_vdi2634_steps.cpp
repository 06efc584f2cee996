// vdi2634: the plane steps of Song2013 Sec. IV-A / Table I (as exp_plane_steps.cpp) measured
// with the calibrated rigs: a plane with normal [0.027, 0.055, 0.998] in the projector frame is
// moved toward the projector along its optical axis in 0.1 mm steps; each step is measured where
// consecutive fitted planes cross the line through the first plane's centre along the true
// normal (both mapped into the rig's frame).
#include "exp_vdi2634.hpp"
#include "inspect3d/sim/scenes.hpp"

namespace inspect3d::cli::vdi {

namespace {

using nlohmann::json;

Rig camera0_only(Rig rig) {
  rig.cameras.resize(1);
  return rig;
}

// Where the fitted plane crosses the line start + s * normal (rig frame).
double crossing(const exp::PlaneFit& f, const Eigen::Vector3d& start,
                const Eigen::Vector3d& normal) {
  return (f.offset() - f.normal.dot(start)) / f.normal.dot(normal);
}

json steps_json(const std::vector<double>& crossing_mm, double truth_mm) {
  std::vector<double> errors;
  for (size_t k = 1; k < crossing_mm.size(); ++k)
    errors.push_back(exp::round_to((crossing_mm[k] - crossing_mm[k - 1] - truth_mm) * 1e3, 4));
  const exp::Summary e = exp::summarize(errors);
  return {{"errors_um", errors},
          {"mean_abs_error_um", exp::round_to(e.mean_abs, 4)},
          {"max_abs_error_um", exp::round_to(e.max_abs, 4)},
          {"mean_error_um", exp::round_to(e.mean, 4)},
          {"measured_steps", e.n}};
}

}  // namespace

json plane_steps(const Rig& truth, const std::vector<RigUnderTest>& rigs,
                 const SequenceSpec& sequence, const sim::RenderSettings& render, int planes,
                 const ExperimentOptions& o) {
  const Rig truth0 = camera0_only(truth);
  const Eigen::Matrix3d world_from_proj =
      truth.projector.device.dev_from_world.rotation().transpose();
  Eigen::Vector3d normal = world_from_proj * Eigen::Vector3d(0.027, 0.055, 0.998).normalized();
  if (normal.z() < 0) normal = -normal;
  const Eigen::Vector3d direction = -(world_from_proj * Eigen::Vector3d::UnitZ());
  const double step_mm = 0.1, truth_mm = step_mm * normal.dot(direction);
  std::vector<std::vector<double>> crossings(rigs.size());
  for (int k = 0; k < planes; ++k) {
    sim::PlaneParams pp;
    pp.centre = k * step_mm * direction;
    pp.normal = normal;
    pp.size = {80.0, 60.0};  // larger than the projector's footprint, as exp_plane_steps
    sim::RenderSettings rs = render;
    rs.seed = render.seed * 1000 + 500 + static_cast<std::uint64_t>(k);
    Rendered r = vdi::render(sim::make_plane_scene(pp), truth0, sequence, rs);
    count_step(o, "scans");
    for (size_t i = 0; i < rigs.size(); ++i) {
      const Rig rig = camera0_only(rigs[i].rig);
      const exp::PlaneFit fit = exp::fit_plane(vdi::reconstruct(r, rig, sequence, false));
      const Eigen::Vector3d start = rigs[i].rig_from_world * Eigen::Vector3d::Zero();
      const Eigen::Vector3d n = rigs[i].rig_from_world.linear() * normal;
      crossings[i].push_back(fit.ok ? crossing(fit, start, n) : std::nan(""));
    }
  }
  json out = {{"planes", planes},
              {"commanded_step_mm", step_mm},
              {"truth_step_along_normal_mm", exp::round_to(truth_mm, 7)},
              {"family", sequence.family}};
  for (size_t i = 0; i < rigs.size(); ++i) out[rigs[i].name] = steps_json(crossings[i], truth_mm);
  exp::log_line(o, "plane steps: " + out.dump());
  return out;
}

}  // namespace inspect3d::cli::vdi
