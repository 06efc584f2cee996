// Thermal simulation driver: schedule, heating, camera (sim_thermogram.hpp).
#include "inspect3d/thermo/sim_thermogram.hpp"

#include <tbb/task_arena.h>

#include <algorithm>
#include <cassert>
#include <cmath>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/format.hpp"

namespace inspect3d::thermo {
namespace {

/// Frame times and the end of a step (where the source switches off), sorted.
std::vector<double> breakpoints(const HeatingParams& heating, const std::vector<double>& times) {
  std::vector<double> b = times;
  if (heating.kind == ExcitationKind::Step && heating.step_duration_s > 0.0 &&
      heating.step_duration_s < times.back())
    b.push_back(heating.step_duration_s);
  std::sort(b.begin(), b.end());
  b.erase(std::unique(b.begin(), b.end()), b.end());
  return b;
}

/// 0.1 x the diffusion time C / G of the front cell of column 0 (the finest cell).
double first_dt(const ConductionGrid& g, const TimeStepParams& p, double frame_dt) {
  if (p.first_dt_s > 0.0) return p.first_dt_s;
  const double g0 = g.nz > 1 ? g.gz[0] : g.g_front[0];
  return g0 > 0.0 ? std::min(frame_dt, 0.1 * g.capacity_j_k[0] / g0) : frame_dt;
}

void check_params(const ThermalSimParams& p) {
  const std::string where = "thermal simulation";
  const IrCameraParams& c = p.camera;
  if (c.frames < 2 || c.frames > kMaxThermogramFrames)
    throw input_error(where, "camera.frames", std::to_string(c.frames) + " not in 2..100000");
  if (!(c.frame_rate_hz > 0.0) || !std::isfinite(c.frame_rate_hz))
    throw input_error(where, "camera.frame_rate_hz", std::to_string(c.frame_rate_hz));
  if (!c.use_device && (c.width < 1 || c.height < 1 || c.width > 8192 || c.height > 8192))
    throw input_error(where, "camera.width/height", "must be in 1..8192");
  if (!(c.netd_k >= 0.0) || c.samples_per_axis < 1 || c.samples_per_axis > 16)
    throw input_error(where, "camera.netd_k/samples_per_axis", "NETD >= 0, samples 1..16");
  if (!(p.grid.dx_mm > 0.0) || !(p.time.growth >= 1.0) || p.time.steps_per_frame < 1 ||
      p.time.theta < 0.5 || p.time.theta > 1.0)
    throw input_error(where, "grid/time",
                      "dx > 0, growth >= 1, steps_per_frame >= 1, theta in "
                      "[0.5, 1]");
  const HeatingParams& h = p.heating;
  if (h.kind == ExcitationKind::None || !(h.flash_energy_j_m2 >= 0.0) ||
      !(h.step_power_w_m2 >= 0.0) || !(h.step_duration_s >= 0.0))
    throw input_error(where, "heating", "flash or step with non-negative energy / power");
}

std::vector<double> absorbed_per_column(const ConductionGrid& g, double incident_per_m2) {
  std::vector<double> q(g.columns());
  for (size_t c = 0; c < q.size(); ++c)
    q[c] = incident_per_m2 * g.absorptivity[c] * g.column_area_m2();
  return q;
}

}  // namespace

int run_schedule(ConductionSolver& solver, const ConductionGrid& grid, const HeatingParams& heating,
                 const std::vector<double>& times, const TimeStepParams& p,
                 const std::function<void(int, const ConductionSolver&)>& on_frame) {
  assert(!times.empty() && times.front() > 0.0);
  const double frame_dt = times.size() > 1 ? times[1] - times[0] : times[0];
  const std::vector<double> stops = breakpoints(heating, times);
  const bool step = heating.kind == ExcitationKind::Step;
  const std::vector<double> power =
      step ? absorbed_per_column(grid, heating.step_power_w_m2) : std::vector<double>{};
  const double off_at = heating.step_duration_s > 0.0 ? heating.step_duration_s : INFINITY;
  if (heating.kind == ExcitationKind::Flash)
    solver.deposit_front(absorbed_per_column(grid, heating.flash_energy_j_m2));
  double t = 0.0, dt = first_dt(grid, p, frame_dt);
  int steps = 0;
  size_t frame = 0;
  for (double stop : stops) {
    // Steps at most (this frame interval) / steps_per_frame: frames need not be evenly spaced.
    const double max_dt = (stop - t) / p.steps_per_frame;
    while (t < stop - 1e-12 * stop) {
      dt = std::min(dt, max_dt);
      // Land on the stop when it is less than 1.5 steps away (no sliver steps).
      const double h = stop - t < 1.5 * dt ? stop - t : dt;
      const bool on = step && t < off_at - 1e-12;
      solver.step(h, steps < p.implicit_start_steps ? 1.0 : p.theta,
                  on ? power : std::vector<double>{});
      t = stop - t < 1.5 * dt ? stop : t + h;
      ++steps;
      dt *= p.growth;
    }
    while (frame < times.size() && times[frame] <= t + 1e-12 * t) on_frame(frame++, solver);
  }
  return steps;
}

nlohmann::json camera_json(const PosedDevice& cam) {
  nlohmann::json j;
  j["width"] = cam.model.width;
  j["height"] = cam.model.height;
  for (int r = 0; r < 3; ++r)
    j["K"].push_back({cam.model.K(r, 0), cam.model.K(r, 1), cam.model.K(r, 2)});
  j["distortion"] = cam.model.distortion;
  const Eigen::Matrix4d m = cam.dev_from_world.matrix();
  for (int r = 0; r < 4; ++r) j["dev_from_world"].push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  j["frame"] = "plate: x, y on the front face (mm), z depth into the plate";
  return j;
}

namespace {

double absorbed_energy_j(const ConductionGrid& g, const HeatingParams& h, double record_s) {
  double area = 0.0;  // absorptivity-weighted area, m^2
  for (size_t c = 0; c < g.columns(); ++c) area += g.absorptivity[c] * g.column_area_m2();
  if (h.kind == ExcitationKind::Flash) return area * h.flash_energy_j_m2;
  const double on_s = h.step_duration_s > 0.0 ? std::min(h.step_duration_s, record_s) : record_s;
  return area * h.step_power_w_m2 * on_s;
}

void describe(Thermogram& t, const Plate& plate, const HeatingParams& h, const PosedDevice& cam) {
  t.unit = "K";
  t.excitation.kind = h.kind;
  t.excitation.start_s = 0.0;
  if (h.kind == ExcitationKind::Step)
    t.excitation.duration_s = h.step_duration_s > 0.0 ? h.step_duration_s : t.times_s.back();
  t.camera = camera_json(cam);
  t.source = "simulated " + plate.material.name + " plate";
}

/// Fiducial and flaw centres projected into the image.
void project_truth(const Plate& plate, ThermalSimResult& r) {
  const Thermogram& t = r.thermogram;
  const auto project = [&](double x, double y, bool* in) {
    const auto uv = r.camera.project_world(Eigen::Vector3d(x, y, 0.0));
    const Eigen::Vector2d px = uv ? *uv : Eigen::Vector2d(NAN, NAN);
    if (in)
      *in = uv && px.x() >= -0.5 && px.y() >= -0.5 && px.x() < t.width - 0.5 &&
            px.y() < t.height - 0.5;
    return px;
  };
  for (const Fiducial& f : plate.fiducials) {
    FiducialTruth ft;
    ft.centre_mm = {f.x_mm, f.y_mm};
    ft.centre_px = project(f.x_mm, f.y_mm, &ft.in_image);
    r.fiducials.push_back(ft);
  }
  for (const FlatBottomHole& h : plate.holes) r.hole_px.push_back(project(h.x_mm, h.y_mm, nullptr));
  for (const Delamination& d : plate.delaminations)
    r.delamination_px.push_back(project(d.x_mm, d.y_mm, nullptr));
}

}  // namespace

ThermalSimResult simulate_thermogram(const Plate& plate, const ThermalSimParams& p) {
  check_params(p);
  validate(plate, "thermal simulation: plate");
  if (!p.camera.use_device &&
      !(2.0 * p.camera.view_margin_mm < std::min(plate.width_mm, plate.height_mm)))
    throw input_error("thermal simulation", "camera.view_margin_mm",
                      format_number(p.camera.view_margin_mm) + " leaves no plate in view");
  ThermalSimResult r;
  Thermogram& t = r.thermogram;
  tbb::task_arena arena(p.threads > 0 ? p.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    const ConductionGrid grid = build_grid(plate, p.grid);
    r.nx = grid.nx, r.ny = grid.ny, r.nz = grid.nz;
    r.camera = ir_camera(plate, p.camera);
    const IrCameraSampler sampler(grid, plate, r.camera, p.camera.samples_per_axis);
    t.width = r.camera.model.width;
    t.height = r.camera.model.height;
    for (int k = 0; k < p.camera.frames; ++k) t.times_s.push_back((k + 1) / p.camera.frame_rate_hz);
    t.values.assign(t.frame_pixels() * t.times_s.size(), 0.0f);
    ConductionSolver solver(grid);
    r.steps = run_schedule(solver, grid, p.heating, t.times_s, p.time,
                           [&](int k, const ConductionSolver& s) {
                             sampler.render(s.front_surface_rise(), p.camera.ambient_k, t.frame(k));
                           });
    add_netd_noise(t.values, t.frame_pixels(), p.camera.netd_k, p.seed);
    r.stored_energy_j = solver.stored_energy_j();
    r.absorbed_energy_j = absorbed_energy_j(grid, p.heating, t.times_s.back());
    t.pixel_mm = sampler.pixel_mm();
  });
  describe(t, plate, p.heating, r.camera);
  project_truth(plate, r);
  return r;
}

}  // namespace inspect3d::thermo
