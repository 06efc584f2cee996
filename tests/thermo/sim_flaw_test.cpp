// Flaws in the thermal simulator: flat-bottom holes and delaminations show as hotter spots at
// the times diffusion predicts; the x and y line solves agree (a transposed plate gives the
// transposed field).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "inspect3d/thermo/sim_thermogram.hpp"

using namespace inspect3d::thermo;

namespace {

struct Histories {
  std::vector<double> times;
  std::vector<std::vector<double>> front;  ///< per frame, the front rise of every column
};

Histories run(const Plate& plate, const GridParams& g, const std::vector<double>& times) {
  const ConductionGrid grid = build_grid(plate, g);
  ConductionSolver solver(grid);
  Histories h{times, {}};
  run_schedule(solver, grid, {}, times, {},
               [&](int, const ConductionSolver& s) { h.front.push_back(s.front_surface_rise()); });
  return h;
}

size_t column(const Plate& p, const GridParams& g, double x, double y) {
  const int nx = static_cast<int>(std::lround(p.width_mm / g.dx_mm));
  return static_cast<size_t>(y / g.dx_mm) * nx + static_cast<size_t>(x / g.dx_mm);
}

/// First time the relative contrast (above - sound) / sound exceeds `level`; NaN if never.
double divergence_time(const Histories& h, size_t above, size_t sound, double level) {
  for (size_t k = 0; k < h.times.size(); ++k)
    if (h.front[k][above] > (1.0 + level) * h.front[k][sound]) return h.times[k];
  return NAN;
}

std::vector<double> log_times(double t0, double t1, int n) {
  std::vector<double> t;
  for (int k = 0; k < n; ++k) t.push_back(t0 * std::pow(t1 / t0, k / (n - 1.0)));
  return t;
}

}  // namespace

TEST(SimFlaws, FlatBottomHolesShowHotterAndDeeperLater) {
  Plate plate = make_plate(thermal_material("pmma"), 64.0, 24.0, 4.0);
  const std::vector<double> depths = {0.5, 1.0, 2.0};
  for (size_t i = 0; i < depths.size(); ++i)
    plate.holes.push_back({12.0 + 20.0 * i, 12.0, 10.0, depths[i]});
  GridParams g;
  g.dx_mm = 0.5;
  const Histories h = run(plate, g, log_times(0.05, 40.0, 120));
  const double alpha = plate.material.diffusivity_z_mm2_s(), e = plate.material.effusivity();
  const size_t sound = column(plate, g, 2.25, 2.25);  // corner, 7 mm from the nearest hole edge
  // The sound area is a semi-infinite solid until the rear reflection (Fo ~ 0.1):
  // T = q / (e sqrt(pi t)) (Carslaw & Jaeger 2.2(5) for an instantaneous plane source).
  const double q = 10000.0 * plate.emissivity;
  for (size_t k = 0; k < h.times.size(); ++k) {
    if (h.times[k] < 0.2 || h.times[k] > 12.0) continue;
    const double want = q / (e * std::sqrt(M_PI * h.times[k]));
    EXPECT_NEAR(h.front[k][sound] / want, 1.0, 0.01) << "t = " << h.times[k];
  }
  double previous = 0.0;
  for (size_t i = 0; i < depths.size(); ++i) {
    const size_t above = column(plate, g, plate.holes[i].x_mm, 12.0);
    EXPECT_GT(h.front.back()[above], 1.05 * h.front.back()[sound]) << "hole " << i;
    // 1-D image sources: a layer d thick over an insulator departs from 1/sqrt(t) by
    // 2 exp(-d^2 / (alpha t)), 2 % at t = d^2 / (alpha ln 100). A 10 mm hole is wide for these
    // depths, so the 1-D figure holds; air conducting a little (k 0.026 against 0.19) and heat
    // flowing around the hole delay it slightly (measured 0.95, 1.02, 1.04 x).
    const double td = divergence_time(h, above, sound, 0.02);
    const double want = depths[i] * depths[i] / (alpha * std::log(100.0));
    std::printf("[ figure ] hole %.1f mm: 2 %% divergence at %.3f s (1-D %.3f s)\n", depths[i], td,
                want);
    EXPECT_GT(td, previous);
    EXPECT_GT(td, 0.85 * want);
    EXPECT_LT(td, 1.25 * want);
    previous = td;
  }
}

TEST(SimFlaws, DelaminationShowsAndAdiabaticHoleIsHotterThanAirHole) {
  Plate plate = make_plate(thermal_material("cfrp"), 40.0, 20.0, 3.0);
  plate.delaminations.push_back({10.0, 10.0, 8.0, 1.0});
  plate.holes.push_back({30.0, 10.0, 8.0, 1.0});
  Plate adiabatic = plate;
  adiabatic.holes[0].adiabatic = true;
  GridParams g;
  g.dx_mm = 0.5;
  const std::vector<double> times = log_times(0.1, 20.0, 40);
  const Histories h = run(plate, g, times), ha = run(adiabatic, g, times);
  const size_t sound = column(plate, g, 20.0, 2.0), delam = column(plate, g, 10.0, 10.0);
  const size_t hole = column(plate, g, 30.0, 10.0);
  // Above the delamination the surface is hotter while the layer above it holds the heat, and
  // slightly colder late (measured peak +11.7 % at 2.6 s, -3.7 % at 20 s): the thin layer
  // equalizes laterally with the sound area (k_xy = 5.5 k_z) while it still loses heat through
  // the gap to the colder material below.
  double delam_peak = 0.0, hole_peak = 0.0;
  for (size_t k = 0; k < times.size(); ++k) {
    const double s = h.front[k][sound];
    delam_peak = std::max(delam_peak, h.front[k][delam] / s - 1.0);
    hole_peak = std::max(hole_peak, h.front[k][hole] / s - 1.0);
    // No heat enters an adiabatic hole; air takes a little: the adiabatic spot is hotter.
    EXPECT_GE(ha.front[k][hole], h.front[k][hole] - 1e-12);
  }
  EXPECT_GT(delam_peak, 0.02);
  EXPECT_GT(hole_peak, 0.05);
}

TEST(SimFlaws, TransposedPlateGivesTransposedField) {
  // A homogeneous plate heated unevenly: its x and y operators commute, so the ADI splitting
  // is symmetric and a transposed plate must give the transposed field (a flaw would break the
  // commutation and leave an O(dt^2) splitting difference).
  const Plate a = make_plate(thermal_material("cfrp"), 12.0, 8.0, 2.0);
  const Plate b = make_plate(thermal_material("cfrp"), 8.0, 12.0, 2.0);
  GridParams g;
  g.dx_mm = 0.5;
  const ConductionGrid ga = build_grid(a, g), gb = build_grid(b, g);
  const int nx = 24, ny = 16;
  ASSERT_EQ(ga.nx, nx);
  ASSERT_EQ(gb.nx, ny);
  std::vector<double> qa(ga.columns()), qb(gb.columns());
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) qa[y * nx + x] = qb[x * ny + y] = 0.01 * (1 + (x * x + 3 * y) % 7);
  ConductionSolver sa(ga), sb(gb);
  sa.deposit_front(qa);
  sb.deposit_front(qb);
  HeatingParams none;
  none.kind = ExcitationKind::None;
  std::vector<double> fa, fb;
  run_schedule(sa, ga, none, {0.5, 2.0}, {},
               [&](int, const ConductionSolver& s) { fa = s.front_surface_rise(); });
  run_schedule(sb, gb, none, {0.5, 2.0}, {},
               [&](int, const ConductionSolver& s) { fb = s.front_surface_rise(); });
  double worst = 0.0, spread = 0.0;
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      worst = std::max(worst, std::abs(fa[y * nx + x] - fb[x * ny + y]));
      spread = std::max(spread, std::abs(fa[y * nx + x] - fa[0]));
    }
  // Same arithmetic in another order: rounding only (rises ~1 K).
  EXPECT_LT(worst, 1e-10);
  EXPECT_GT(spread, 1e-3);  // the heating is still uneven: the comparison means something
}
