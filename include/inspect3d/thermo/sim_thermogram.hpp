#pragma once
// Thermal simulation of a flash or step heated plate seen by an IR camera (issue 12 part 2):
//
//   Plate plate = make_plate(thermal_material("pmma"), 80, 60, 4);
//   plate.holes.push_back({20, 30, 6, 1.0});          // 6 mm flat-bottom hole, 1 mm deep
//   ThermalSimResult r = simulate_thermogram(plate, {});
//   Analysis a = analyze(r.thermogram, {});             // the ordinary processing chain
//
// The plate is discretized (sim_plate.hpp), stepped by Douglas ADI (sim_conduction.hpp) on a
// schedule that lands on every frame time, and imaged (sim_camera.hpp) at each frame.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "inspect3d/thermo/sim_camera.hpp"
#include "inspect3d/thermo/sim_conduction.hpp"
#include "inspect3d/thermo/thermogram.hpp"

namespace inspect3d::thermo {

struct HeatingParams {
  ExcitationKind kind = ExcitationKind::Flash;  ///< Flash or Step
  /// Flash: a Dirac pulse at t = 0 of this incident energy (absorbed: times the absorptivity).
  double flash_energy_j_m2 = 10000.0;
  double step_power_w_m2 = 2000.0;  ///< Step: incident power from t = 0 ...
  double step_duration_s = 0.0;     ///< ... for this long; 0: the whole record
};

struct TimeStepParams {
  double theta = 0.5;            ///< 0.5: Crank-Nicolson accuracy; 1: fully implicit
  int implicit_start_steps = 4;  ///< first steps with theta = 1 (damp the Dirac's stiff modes)
  double first_dt_s = 0.0;       ///< 0: 0.1 x the diffusion time of the front cell
  double growth = 1.2;           ///< each step at most this times the previous
  int steps_per_frame = 1;       ///< late steps are at most frame period / this
};

/// Steps `solver` (fresh) through `heating` and calls on_frame(k, solver) at each of `times_s`
/// (increasing, > 0). Returns the number of steps taken.
int run_schedule(ConductionSolver& solver, const ConductionGrid& grid, const HeatingParams& heating,
                 const std::vector<double>& times_s, const TimeStepParams& params,
                 const std::function<void(int, const ConductionSolver&)>& on_frame);

struct ThermalSimParams {
  GridParams grid;
  TimeStepParams time;
  HeatingParams heating;
  IrCameraParams camera;
  unsigned seed = 1;  ///< NETD noise
  int threads = 0;    ///< oneTBB arena; 0: all cores
};

struct FiducialTruth {
  Eigen::Vector2d centre_mm = Eigen::Vector2d::Zero();  ///< on the plate (z = 0)
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();  ///< projected into the IR image
  bool in_image = false;
};

struct ThermalSimResult {
  Thermogram thermogram;  ///< K, frames at k / fs for k = 1 .. frames; camera in `camera`
  PosedDevice camera;
  std::vector<FiducialTruth> fiducials;
  std::vector<Eigen::Vector2d> hole_px;          ///< hole centres projected, px
  std::vector<Eigen::Vector2d> delamination_px;  ///< same for delaminations
  int nx = 0, ny = 0, nz = 0;                    ///< grid
  int steps = 0;
  double absorbed_energy_j = 0.0;  ///< flash: deposited; step: power x time absorbed
  double stored_energy_j = 0.0;    ///< at the last frame
};

/// InputError naming "thermal simulation" and the field for bad parameters (non-positive sizes,
/// frame rate, frames, NETD < 0) or a bad plate (validate(Plate)).
[[nodiscard]] ThermalSimResult simulate_thermogram(const Plate& plate,
                                                   const ThermalSimParams& params);

/// The camera block a thermogram manifest carries for a simulated camera: K, distortion,
/// dev_from_world (4 x 4, plate frame), width, height.
[[nodiscard]] nlohmann::json camera_json(const PosedDevice& cam);

}  // namespace inspect3d::thermo
