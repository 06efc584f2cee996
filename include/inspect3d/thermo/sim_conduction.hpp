#pragma once
// Transient heat conduction on a ConductionGrid (sim_plate.hpp): temperature rise above the
// ambient, C du/dt = (Kx + Ky + Kz) u + s, finite volumes (K: face conductances, C: rho c V).
//
// Time stepping: the Douglas ADI scheme (J. Douglas, Numer. Math. 4, 1962; Douglas & Gunn, Numer.
// Math. 6, 1964), three tridiagonal line solves per step, one per direction:
//   (C - theta dt Kx) v1 = C u + dt [(1 - theta) Kx + Ky + Kz] u + dt s
//   (C - theta dt Ky) v2 = C v1 - theta dt Ky u
//   (C - theta dt Kz) u' = C v2 - theta dt Kz u
// Why this one: a flash plate is stiff through the thickness (front cells of ~L / 60 against
// frame periods of 10-100 diffusion times of such a cell) and laterally coarse, so explicit
// schemes would need 10^3-10^5 steps per frame; Douglas ADI is unconditionally stable for any
// dt, second order in time for theta = 1/2 (Crank-Nicolson accuracy) at the cost of 3 line
// solves, and conserves energy exactly with adiabatic faces (each K has zero column sums). Its
// weakness, Crank-Nicolson's slowly damped oscillation of stiff modes after the Dirac start, is
// avoided by the step schedule (sim_thermogram.hpp): tiny first steps growing geometrically and
// the first few steps fully implicit (theta = 1, Rannacher's start). Line solves run in
// parallel (oneTBB) over independent lines: each line's arithmetic is fixed, so results do not
// depend on the thread count.
#include <vector>

#include "inspect3d/thermo/sim_plate.hpp"

namespace inspect3d::thermo {

class ConductionSolver {
 public:
  /// Starts at zero rise. The grid must outlive the solver.
  explicit ConductionSolver(const ConductionGrid& grid);

  /// A flash: adds `joules` (per column, already times absorptivity) to the front cells.
  void deposit_front(const std::vector<double>& joules);
  /// One step of dt (s) with `front_power_w` per column absorbed at the front (empty: none).
  void step(double dt_s, double theta, const std::vector<double>& front_power_w = {});

  /// Temperature rise of every cell, K (grid index).
  [[nodiscard]] const std::vector<double>& rise() const { return u_; }
  /// Rise of the front (rear) surface per column: the two outer cell values extrapolated to the
  /// face by a parabola whose slope there is set by the flux through the face, -k dT/dz = the
  /// power absorbed in the last step minus the loss to the ambient (0 for an adiabatic face
  /// after a flash): exact for a quadratic profile, O(dz^2) otherwise.
  [[nodiscard]] std::vector<double> front_surface_rise() const;
  [[nodiscard]] std::vector<double> rear_surface_rise() const;
  /// Heat stored, J (sum of C u).
  [[nodiscard]] double stored_energy_j() const;

 private:
  void explicit_part(double dt, double theta, const std::vector<double>& power);
  void sweep_x(double a);
  void sweep_y(double a);
  void sweep_z(double a);
  [[nodiscard]] std::vector<double> surface_rise(int iz0, int iz1, const std::vector<double>& k,
                                                 const std::vector<double>& g_out,
                                                 const std::vector<double>& power) const;

  const ConductionGrid& g_;
  std::vector<double> u_;      ///< rise, K
  std::vector<double> v_;      ///< intermediate solution
  std::vector<double> ky_;     ///< Ky u at the start of the step
  std::vector<double> kz_;     ///< Kz u at the start of the step
  std::vector<double> power_;  ///< front power of the last step (W per column), empty: none
};

}  // namespace inspect3d::thermo
