// The thermal simulator's conduction model against the 1-D analytic flash solution (Parker et
// al. 1961), under refinement, and its energy balance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "inspect3d/thermo/sim_thermogram.hpp"

using namespace inspect3d::thermo;

namespace {

/// Parker et al. 1961, eq. 2: rise of the front (x = 0) or rear (x = L) face of an adiabatic
/// plate after a Dirac pulse of q (J/m^2) absorbed at the front, in units of q / (rho c L):
/// 1 + 2 sum_n (+-1)^n exp(-n^2 pi^2 alpha t / L^2).
double parker(double fo, bool rear) {  // fo = alpha t / L^2 (Fourier number)
  double sum = 1.0;
  for (int n = 1; n < 100000; ++n) {
    const double term = 2.0 * std::exp(-n * n * M_PI * M_PI * fo);
    sum += rear && (n % 2) ? -term : term;
    if (term < 1e-16) break;
  }
  return sum;
}

struct ParkerError {
  double front = 0.0;  ///< max relative error of the front rise
  double rear = 0.0;   ///< max error of the rear rise relative to the final rise
};

/// A one-column steel plate (1-D), flash, frames at fs; errors over frames whose Fourier number
/// is at least fo_min.
ParkerError parker_error(const GridParams& gp, int steps_per_frame, double fo_min) {
  Plate plate = make_plate(thermal_material("steel"), 1.0, 1.0, 3.0);
  GridParams g = gp;
  g.dx_mm = 1.0;
  const ConductionGrid grid = build_grid(plate, g);
  const double alpha = plate.material.diffusivity_z_mm2_s(), L = plate.thickness_mm;
  const double fs = 200.0, fo_per_s = alpha / (L * L);
  std::vector<double> times;
  for (int k = 1; k <= 150; ++k) times.push_back(k / fs);  // to Fo = 1.47
  HeatingParams heating;
  TimeStepParams tp;
  tp.steps_per_frame = steps_per_frame;
  const double q = heating.flash_energy_j_m2 * plate.emissivity;
  const double scale = q / (plate.material.volumetric_heat_j_m3k() * L * 1e-3);
  ParkerError e;
  ConductionSolver solver(grid);
  run_schedule(solver, grid, heating, times, tp, [&](int k, const ConductionSolver& s) {
    const double fo = times[k] * fo_per_s;
    if (fo < fo_min) return;
    const double front = s.front_surface_rise()[0], rear = s.rear_surface_rise()[0];
    const double want_front = scale * parker(fo, false), want_rear = scale * parker(fo, true);
    e.front = std::max(e.front, std::abs(front - want_front) / want_front);
    e.rear = std::max(e.rear, std::abs(rear - want_rear) / scale);
  });
  return e;
}

}  // namespace

TEST(SimConduction, FlashMatchesParkerFrontAndRear) {
  const ParkerError e = parker_error({}, 1, 0.02);
  std::printf(
      "[ figure ] Parker, steel 3 mm, default grid: max rel. error front %.4f %%, rear %.4f %%\n",
      100 * e.front, 100 * e.rear);
  EXPECT_LT(e.front, 0.01);
  EXPECT_LT(e.rear, 0.01);
}

TEST(SimConduction, ErrorShrinksWithRefinement) {
  double previous = 1.0;
  for (int level = 0; level < 3; ++level) {
    GridParams g;
    g.first_dz_mm = 3.0 / (30 << level);
    g.max_dz_fraction = 1.0 / (8 << level);
    g.dz_growth = 0.3 / (1 << level);
    const ParkerError e = parker_error(g, 1 << level, 0.02);
    std::printf("[ figure ] Parker, level %d: front %.5f %%, rear %.5f %%\n", level, 100 * e.front,
                100 * e.rear);
    EXPECT_LT(e.front, 0.7 * previous);
    previous = e.front;
  }
}

TEST(SimConduction, AdiabaticPlateKeepsTheFlashEnergy) {
  Plate plate = make_plate(thermal_material("cfrp"), 20.0, 16.0, 2.0);
  plate.holes.push_back({8.0, 8.0, 5.0, 0.8});
  plate.delaminations.push_back({14.0, 8.0, 4.0, 0.5});
  plate.fiducials.push_back({5.0, 5.0, 1.5, 3.0});
  GridParams g;
  g.dx_mm = 0.5;
  const ConductionGrid grid = build_grid(plate, g);
  double absorbed = 0.0;
  for (size_t c = 0; c < grid.columns(); ++c)
    absorbed += grid.absorptivity[c] * grid.column_area_m2();
  HeatingParams heating;
  absorbed *= heating.flash_energy_j_m2;
  ConductionSolver solver(grid);
  double worst = 0.0;
  run_schedule(solver, grid, heating, {0.5, 1.0, 2.0, 4.0}, {},
               [&](int, const ConductionSolver& s) {
                 worst = std::max(worst, std::abs(s.stored_energy_j() - absorbed) / absorbed);
               });
  // Douglas ADI with conservative fluxes conserves C u exactly; only rounding remains (~1e-15
  // per step, tens of steps).
  EXPECT_LT(worst, 1e-10);
}

TEST(SimConduction, StepHeatingMatchesTheSemiInfiniteSolidAndItsEnergy) {
  // PMMA 6 mm, 1-D: until the rear is felt (Fo < 0.05: t < 16 s) the front of a solid heated
  // by a constant absorbed flux q rises as 2 q sqrt(t / pi) / e (Carslaw & Jaeger 2.9(5)).
  const Plate plate = make_plate(thermal_material("pmma"), 1.0, 1.0, 6.0);
  GridParams g;
  g.dx_mm = 1.0;
  const ConductionGrid grid = build_grid(plate, g);
  HeatingParams heating;
  heating.kind = inspect3d::thermo::ExcitationKind::Step;
  heating.step_power_w_m2 = 1000.0;
  heating.step_duration_s = 30.0;
  const double q = heating.step_power_w_m2 * plate.emissivity, e = plate.material.effusivity();
  std::vector<double> times;
  for (int k = 1; k <= 40; ++k) times.push_back(k * 1.0);
  ConductionSolver solver(grid);
  double worst = 0.0, energy_error = 0.0;
  run_schedule(solver, grid, heating, times, {}, [&](int k, const ConductionSolver& s) {
    const double t = times[k];
    if (t <= 16.0) {
      const double want = 2.0 * q * std::sqrt(t / M_PI) / e;
      worst = std::max(worst, std::abs(s.front_surface_rise()[0] / want - 1.0));
    }
    // Adiabatic faces: the stored heat is the absorbed q t (until the step ends at 30 s).
    const double absorbed = q * std::min(t, 30.0) * grid.column_area_m2();
    energy_error = std::max(energy_error, std::abs(s.stored_energy_j() / absorbed - 1.0));
  });
  std::printf("[ figure ] step heating, PMMA 6 mm: max rel. error of the front rise %.4f %%\n",
              100 * worst);
  // Default grid (front cell L / 60 = 0.1 mm, against a diffusion length of 0.33 mm at 1 s):
  // measured +0.53 % at 1 s falling to +0.23 % at 16 s; the flash tests' 1 % bound.
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(energy_error, 1e-10);
}

TEST(SimConduction, ConvectionCoolsAThinPlateExponentially) {
  // Aluminium 2 mm, h = 50 W/m^2K on both faces: Biot h L / k = 6e-4, so the plate is
  // isothermal to ~Bi and cools as exp(-2 h t / (rho c L)), tau = 48.5 s.
  Plate plate = make_plate(thermal_material("aluminium"), 1.0, 1.0, 2.0);
  plate.front_h_w_m2k = plate.rear_h_w_m2k = 50.0;
  GridParams g;
  g.dx_mm = 1.0;
  const ConductionGrid grid = build_grid(plate, g);
  const double tau = plate.material.volumetric_heat_j_m3k() * 2e-3 / (2 * 50.0);
  const HeatingParams heating;
  const double t0 = heating.flash_energy_j_m2 * plate.emissivity /
                    (plate.material.volumetric_heat_j_m3k() * 2e-3);
  ConductionSolver solver(grid);
  double worst = 0.0;
  run_schedule(
      solver, grid, heating, {5.0, 10.0, 20.0, 40.0}, {}, [&](int k, const ConductionSolver& s) {
        const double t = 5.0 * (1 << k);
        worst =
            std::max(worst, std::abs(s.rear_surface_rise()[0] / (t0 * std::exp(-t / tau)) - 1.0));
      });
  // Lumped model error ~ Bi (6e-4) plus the time stepping of the 1-D model.
  EXPECT_LT(worst, 2e-3);
}
