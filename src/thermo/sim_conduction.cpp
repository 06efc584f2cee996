// Douglas ADI steps of the finite-volume conduction model (sim_conduction.hpp).
#include "inspect3d/thermo/sim_conduction.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cassert>

namespace inspect3d::thermo {

ConductionSolver::ConductionSolver(const ConductionGrid& grid)
    : g_(grid),
      u_(grid.cells(), 0.0),
      v_(grid.cells(), 0.0),
      ky_(grid.cells(), 0.0),
      kz_(grid.cells(), 0.0) {}

void ConductionSolver::deposit_front(const std::vector<double>& joules) {
  assert(joules.size() == g_.columns());
  for (size_t col = 0; col < g_.columns(); ++col) u_[col] += joules[col] / g_.capacity_j_k[col];
}

/// v = C u + dt [(1 - theta) Kx u + Ky u + Kz u] + dt s; keeps Ky u and Kz u for the sweeps.
void ConductionSolver::explicit_part(double dt, double theta, const std::vector<double>& power) {
  const int nx = g_.nx, ny = g_.ny, nz = g_.nz;
  const size_t plane = g_.columns();
  tbb::parallel_for(tbb::blocked_range<int>(0, nz), [&](const tbb::blocked_range<int>& r) {
    for (int iz = r.begin(); iz < r.end(); ++iz)
      for (int iy = 0; iy < ny; ++iy)
        for (int ix = 0; ix < nx; ++ix) {
          const size_t i = g_.index(ix, iy, iz), col = i - iz * plane;
          const double ui = u_[i];
          double kx = 0.0, ky = 0.0, kz = 0.0;
          if (ix > 0) kx += g_.gx[i - 1] * (u_[i - 1] - ui);
          if (ix + 1 < nx) kx += g_.gx[i] * (u_[i + 1] - ui);
          if (iy > 0) ky += g_.gy[i - nx] * (u_[i - nx] - ui);
          if (iy + 1 < ny) ky += g_.gy[i] * (u_[i + nx] - ui);
          if (iz > 0) kz += g_.gz[i - plane] * (u_[i - plane] - ui);
          if (iz + 1 < nz) kz += g_.gz[i] * (u_[i + plane] - ui);
          if (iz == 0) kz -= g_.g_front[col] * ui;
          if (iz + 1 == nz) kz -= g_.g_rear[col] * ui;
          double s = g_.capacity_j_k[i] * ui + dt * ((1.0 - theta) * kx + ky + kz);
          if (iz == 0 && !power.empty()) s += dt * power[col];
          v_[i] = s;
          ky_[i] = ky;
          kz_[i] = kz;
        }
  });
}

/// (C - a Kx) v1 = v, line by line along x (Thomas algorithm, in place).
void ConductionSolver::sweep_x(double a) {
  const int nx = g_.nx;
  const size_t rows = static_cast<size_t>(g_.ny) * g_.nz;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, rows), [&](const tbb::blocked_range<size_t>& r) {
    std::vector<double> cp(nx);
    for (size_t row = r.begin(); row < r.end(); ++row) {
      const size_t base = row * nx;
      double prev_cp = 0.0, g_lo = 0.0;
      for (int ix = 0; ix < nx; ++ix) {
        const size_t i = base + ix;
        const double g_up = ix + 1 < nx ? g_.gx[i] : 0.0;
        const double lo = -a * g_lo;
        const double denom = g_.capacity_j_k[i] + a * (g_lo + g_up) - lo * prev_cp;
        cp[ix] = prev_cp = -a * g_up / denom;
        v_[i] = (v_[i] - (ix > 0 ? lo * v_[i - 1] : 0.0)) / denom;
        g_lo = g_up;
      }
      for (int ix = nx - 2; ix >= 0; --ix) v_[base + ix] -= cp[ix] * v_[base + ix + 1];
    }
  });
}

/// (C - a Ky) v2 = C v1 - a Ky u, all x lines of a z plane at once (x innermost: contiguous).
void ConductionSolver::sweep_y(double a) {
  const int nx = g_.nx, ny = g_.ny;
  tbb::parallel_for(tbb::blocked_range<int>(0, g_.nz), [&](const tbb::blocked_range<int>& r) {
    std::vector<double> cp(static_cast<size_t>(nx) * ny);
    for (int iz = r.begin(); iz < r.end(); ++iz) {
      for (int iy = 0; iy < ny; ++iy)
        for (int ix = 0; ix < nx; ++ix) {
          const size_t i = g_.index(ix, iy, iz), j = static_cast<size_t>(iy) * nx + ix;
          const double g_lo = iy > 0 ? g_.gy[i - nx] : 0.0;
          const double g_up = iy + 1 < ny ? g_.gy[i] : 0.0;
          const double c = g_.capacity_j_k[i];
          const double rhs = c * v_[i] - a * ky_[i];
          const double prev_cp = iy > 0 ? cp[j - nx] : 0.0;
          const double denom = c + a * (g_lo + g_up) + a * g_lo * prev_cp;
          cp[j] = -a * g_up / denom;
          v_[i] = (rhs + (iy > 0 ? a * g_lo * v_[i - nx] : 0.0)) / denom;
        }
      for (int iy = ny - 2; iy >= 0; --iy)
        for (int ix = 0; ix < nx; ++ix) {
          const size_t i = g_.index(ix, iy, iz);
          v_[i] -= cp[static_cast<size_t>(iy) * nx + ix] * v_[i + nx];
        }
    }
  });
}

/// (C - a Kz) u' = C v2 - a Kz u, all x lines of a y row at once.
void ConductionSolver::sweep_z(double a) {
  const int nx = g_.nx, nz = g_.nz;
  const size_t plane = g_.columns();
  tbb::parallel_for(tbb::blocked_range<int>(0, g_.ny), [&](const tbb::blocked_range<int>& r) {
    std::vector<double> cp(static_cast<size_t>(nx) * nz);
    for (int iy = r.begin(); iy < r.end(); ++iy) {
      for (int iz = 0; iz < nz; ++iz)
        for (int ix = 0; ix < nx; ++ix) {
          const size_t i = g_.index(ix, iy, iz), j = static_cast<size_t>(iz) * nx + ix;
          const size_t col = i - iz * plane;
          const double g_lo = iz > 0 ? g_.gz[i - plane] : 0.0;
          const double g_up = iz + 1 < nz ? g_.gz[i] : 0.0;
          const double g_out =
              (iz == 0 ? g_.g_front[col] : 0.0) + (iz + 1 == nz ? g_.g_rear[col] : 0.0);
          const double c = g_.capacity_j_k[i];
          const double rhs = c * v_[i] - a * kz_[i];
          const double prev_cp = iz > 0 ? cp[j - nx] : 0.0;
          const double denom = c + a * (g_lo + g_up + g_out) + a * g_lo * prev_cp;
          cp[j] = -a * g_up / denom;
          u_[i] = (rhs + (iz > 0 ? a * g_lo * u_[i - plane] : 0.0)) / denom;
        }
      for (int iz = nz - 2; iz >= 0; --iz)
        for (int ix = 0; ix < nx; ++ix) {
          const size_t i = g_.index(ix, iy, iz);
          u_[i] -= cp[static_cast<size_t>(iz) * nx + ix] * u_[i + plane];
        }
    }
  });
}

void ConductionSolver::step(double dt, double theta, const std::vector<double>& front_power_w) {
  assert(dt > 0.0 && theta >= 0.5 && theta <= 1.0);
  assert(front_power_w.empty() || front_power_w.size() == g_.columns());
  explicit_part(dt, theta, front_power_w);
  power_ = front_power_w;
  const double a = theta * dt;
  sweep_x(a);
  sweep_y(a);
  sweep_z(a);
}

std::vector<double> ConductionSolver::surface_rise(int iz0, int iz1, const std::vector<double>& k,
                                                   const std::vector<double>& g_out,
                                                   const std::vector<double>& power) const {
  std::vector<double> out(g_.columns());
  if (g_.nz < 2) {
    std::copy(u_.begin(), u_.begin() + static_cast<long>(g_.columns()), out.begin());
    return out;
  }
  const auto thickness = [&](int iz) { return g_.z_faces_mm[iz + 1] - g_.z_faces_mm[iz]; };
  // T(z) = Ts + a z + b z^2 (z from the face, m) through both cell centres, a = -flux / k.
  const double z0 = 0.5 * thickness(iz0) * 1e-3,
               z1 = (thickness(iz0) + 0.5 * thickness(iz1)) * 1e-3;
  const double area = g_.column_area_m2();
  for (size_t col = 0; col < g_.columns(); ++col) {
    const double t0 = u_[iz0 * g_.columns() + col], t1 = u_[iz1 * g_.columns() + col];
    const double flux = ((power.empty() ? 0.0 : power[col]) - g_out[col] * t0) / area;
    const double a = k[col] > 0.0 ? -flux / k[col] : 0.0;
    const double b = (t1 - t0 - a * (z1 - z0)) / (z1 * z1 - z0 * z0);
    out[col] = t0 - a * z0 - b * z0 * z0;
  }
  return out;
}

std::vector<double> ConductionSolver::front_surface_rise() const {
  return surface_rise(0, 1, g_.k_front, g_.g_front, power_);
}

std::vector<double> ConductionSolver::rear_surface_rise() const {
  return surface_rise(g_.nz - 1, g_.nz - 2, g_.k_rear, g_.g_rear, {});
}

double ConductionSolver::stored_energy_j() const {
  double e = 0.0;
  for (size_t i = 0; i < u_.size(); ++i) e += g_.capacity_j_k[i] * u_[i];
  return e;
}

}  // namespace inspect3d::thermo
