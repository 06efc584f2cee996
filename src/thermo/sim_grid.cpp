// The plate as a finite-volume grid (sim_plate.hpp).
#include <algorithm>
#include <cmath>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/format.hpp"
#include "inspect3d/thermo/sim_plate.hpp"

namespace inspect3d::thermo {
namespace {

// Aluminium foil of the fiducials (Incropera table A.1, 2024-T6, as sim_material.hpp).
constexpr double kFoilHeatJ_m3K = 2770.0 * 875.0;

double sq(double v) { return v * v; }

struct CellMaterial {
  double k_xy = 0.0, k_z = 0.0, heat = 0.0;  // W/mK, W/mK, J/m^3K
};

/// The material of the cell centred at (x, y, z) mm.
CellMaterial material_at(const Plate& plate, double x, double y, double z) {
  const ThermalMaterial& m = plate.material;
  for (const FlatBottomHole& h : plate.holes) {
    if (z > h.depth_mm && sq(x - h.x_mm) + sq(y - h.y_mm) < sq(0.5 * h.diameter_mm)) {
      const ThermalMaterial air = thermal_material("air");
      const double k = h.adiabatic ? 0.0 : air.k_z_w_mk;
      return {k, k, air.volumetric_heat_j_m3k()};
    }
  }
  return {m.k_xy_w_mk, m.k_z_w_mk, m.volumetric_heat_j_m3k()};
}

/// Series conductance (W/K) of two half cells of lengths d1, d2 (m) and a resistance r (m^2K/W)
/// over `area` (m^2); 0 when either side does not conduct.
double series(double area, double d1, double k1, double d2, double k2, double r = 0.0) {
  if (k1 <= 0.0 || k2 <= 0.0) return 0.0;
  return area / (0.5 * d1 / k1 + r + 0.5 * d2 / k2);
}

/// Fraction of the column's area covered by fiducial rings (4 x 4 samples) and its absorptivity.
void fiducial_cover(const Plate& plate, double x0, double y0, double dx, double dy, double& covered,
                    double& absorptivity) {
  double sum_cover = 0.0, sum_abs = 0.0;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      const double x = x0 + (i + 0.5) * dx / 4, y = y0 + (j + 0.5) * dy / 4;
      double a = plate.emissivity, c = 0.0;
      for (const Fiducial& f : plate.fiducials)
        if (f.covers(x, y)) a = f.emissivity, c = f.thickness_mm;
      sum_cover += c;
      sum_abs += a;
    }
  covered = sum_cover / 16.0;  // mean foil thickness over the column, mm
  absorptivity = sum_abs / 16.0;
}

void set_conductances(const Plate& plate, ConductionGrid& g, const std::vector<CellMaterial>& mat) {
  const double dx = g.dx_mm * 1e-3, dy = g.dy_mm * 1e-3;
  for (int iz = 0; iz < g.nz; ++iz) {
    const double dz = (g.z_faces_mm[iz + 1] - g.z_faces_mm[iz]) * 1e-3;
    const double dz_next =
        iz + 1 < g.nz ? (g.z_faces_mm[iz + 2] - g.z_faces_mm[iz + 1]) * 1e-3 : 0.0;
    for (int iy = 0; iy < g.ny; ++iy)
      for (int ix = 0; ix < g.nx; ++ix) {
        const size_t i = g.index(ix, iy, iz);
        const CellMaterial& c = mat[i];
        if (ix + 1 < g.nx) g.gx[i] = series(dy * dz, dx, c.k_xy, dx, mat[i + 1].k_xy);
        if (iy + 1 < g.ny) g.gy[i] = series(dx * dz, dy, c.k_xy, dy, mat[i + g.nx].k_xy);
        if (iz + 1 >= g.nz) continue;
        const double xc = (ix + 0.5) * g.dx_mm, yc = (iy + 0.5) * g.dy_mm;
        double r = 0.0;
        for (const Delamination& d : plate.delaminations)
          if (std::abs(g.z_faces_mm[iz + 1] - d.depth_mm) < 1e-9 &&
              sq(xc - d.x_mm) + sq(yc - d.y_mm) < sq(0.5 * d.diameter_mm))
            r += d.resistance_m2k_w();
        g.gz[i] = series(dx * dy, dz, c.k_z, dz_next, mat[i + g.columns()].k_z, r);
      }
  }
}

/// Front/rear exchange with the ambient through the half cell: area / (dz / 2k + 1 / h).
void set_boundaries(const Plate& plate, ConductionGrid& g, const std::vector<CellMaterial>& mat) {
  const double area = g.column_area_m2();
  const double dz_front = (g.z_faces_mm[1] - g.z_faces_mm[0]) * 1e-3;
  const double dz_rear = (g.z_faces_mm[g.nz] - g.z_faces_mm[g.nz - 1]) * 1e-3;
  g.k_front.assign(g.columns(), 0.0);
  g.k_rear.assign(g.columns(), 0.0);
  for (size_t col = 0; col < g.columns(); ++col) {
    const CellMaterial& front = mat[col];
    const CellMaterial& rear = mat[col + (g.nz - 1) * g.columns()];
    g.k_front[col] = front.k_z;
    g.k_rear[col] = rear.k_z;
    if (plate.front_h_w_m2k > 0.0 && front.k_z > 0.0)
      g.g_front[col] = area / (0.5 * dz_front / front.k_z + 1.0 / plate.front_h_w_m2k);
    if (plate.rear_h_w_m2k > 0.0 && rear.k_z > 0.0)
      g.g_rear[col] = area / (0.5 * dz_rear / rear.k_z + 1.0 / plate.rear_h_w_m2k);
  }
}

}  // namespace

Plate make_plate(const ThermalMaterial& material, double width_mm, double height_mm,
                 double thickness_mm) {
  Plate p;
  p.material = material;
  p.width_mm = width_mm;
  p.height_mm = height_mm;
  p.thickness_mm = thickness_mm;
  return p;
}

bool Fiducial::covers(double x, double y) const {
  const double r = std::sqrt(sq(x - x_mm) + sq(y - y_mm));
  return std::abs(r - inner_radius_mm) <= 0.5 * ring_width_mm ||
         std::abs(r - outer_radius_mm) <= 0.5 * ring_width_mm;
}

std::vector<double> graded_faces_mm(double thickness, std::vector<double> required,
                                    const GridParams& p) {
  required.push_back(thickness);
  std::sort(required.begin(), required.end());
  const double first = p.first_dz_mm > 0.0 ? p.first_dz_mm : thickness / 60.0;
  const double max_dz = std::max(first, thickness * p.max_dz_fraction);
  std::vector<double> faces = {0.0};
  size_t next = 0;
  while (faces.back() < thickness) {
    const double z = faces.back();
    while (next < required.size() && required[next] <= z + 1e-9) ++next;
    const double h = std::min(max_dz, first + p.dz_growth * z);
    // Land on the next required depth when it is less than 1.5 cells away: cells stay within
    // 0.5 .. 1.5 of the graded size and every flaw depth is a face.
    faces.push_back(required[next] - z < 1.5 * h ? required[next] : z + h);
  }
  return faces;
}

ConductionGrid build_grid(const Plate& plate, const GridParams& p) {
  validate(plate, "plate");
  ConductionGrid g;
  g.nx = std::max(1, static_cast<int>(std::lround(plate.width_mm / p.dx_mm)));
  g.ny = std::max(1, static_cast<int>(std::lround(plate.height_mm / p.dx_mm)));
  g.dx_mm = plate.width_mm / g.nx;
  g.dy_mm = plate.height_mm / g.ny;
  std::vector<double> required;
  for (const FlatBottomHole& h : plate.holes) required.push_back(h.depth_mm);
  for (const Delamination& d : plate.delaminations) required.push_back(d.depth_mm);
  g.z_faces_mm = graded_faces_mm(plate.thickness_mm, required, p);
  g.nz = static_cast<int>(g.z_faces_mm.size()) - 1;
  std::vector<CellMaterial> mat(g.cells());
  g.capacity_j_k.assign(g.cells(), 0.0);
  for (int iz = 0; iz < g.nz; ++iz) {
    const double zc = 0.5 * (g.z_faces_mm[iz] + g.z_faces_mm[iz + 1]);
    const double volume = g.column_area_m2() * (g.z_faces_mm[iz + 1] - g.z_faces_mm[iz]) * 1e-3;
    for (int iy = 0; iy < g.ny; ++iy)
      for (int ix = 0; ix < g.nx; ++ix) {
        const size_t i = g.index(ix, iy, iz);
        mat[i] = material_at(plate, (ix + 0.5) * g.dx_mm, (iy + 0.5) * g.dy_mm, zc);
        g.capacity_j_k[i] = mat[i].heat * volume;
      }
  }
  g.gx.assign(g.cells(), 0.0);
  g.gy.assign(g.cells(), 0.0);
  g.gz.assign(g.cells(), 0.0);
  g.g_front.assign(g.columns(), 0.0);
  g.g_rear.assign(g.columns(), 0.0);
  g.absorptivity.assign(g.columns(), plate.emissivity);
  set_conductances(plate, g, mat);
  set_boundaries(plate, g, mat);
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      double foil_mm = 0.0;
      const size_t col = static_cast<size_t>(iy) * g.nx + ix;
      fiducial_cover(plate, ix * g.dx_mm, iy * g.dy_mm, g.dx_mm, g.dy_mm, foil_mm,
                     g.absorptivity[col]);
      g.capacity_j_k[col] += kFoilHeatJ_m3K * g.column_area_m2() * foil_mm * 1e-3;
    }
  return g;
}

}  // namespace inspect3d::thermo

namespace inspect3d::thermo {
namespace {

void require(bool ok, const std::string& where, const std::string& field, double value,
             const std::string& what) {
  if (!ok) throw input_error(where, field, format_number(value) + ": " + what);
}

void validate_disc(const Plate& p, double x, double y, double d, double depth,
                   const std::string& where, const std::string& field) {
  require(x >= 0.0 && x <= p.width_mm, where, field + ".x_mm", x, "outside the plate");
  require(y >= 0.0 && y <= p.height_mm, where, field + ".y_mm", y, "outside the plate");
  require(d > 0.0 && std::isfinite(d), where, field + ".diameter_mm", d, "must be > 0");
  require(depth > 0.0 && depth < p.thickness_mm, where, field + ".depth_mm", depth,
          "must lie strictly inside (0, thickness)");
}

}  // namespace

void validate(const Plate& p, const std::string& where) {
  const ThermalMaterial& m = p.material;
  require(m.k_xy_w_mk > 0.0 && m.k_z_w_mk > 0.0, where, "material.k", m.k_z_w_mk, "must be > 0");
  require(m.volumetric_heat_j_m3k() > 0.0, where, "material.rho_c", m.volumetric_heat_j_m3k(),
          "must be > 0");
  for (const auto& [v, field] : {std::pair{p.width_mm, "width_mm"},
                                 {p.height_mm, "height_mm"},
                                 {p.thickness_mm, "thickness_mm"}})
    require(v > 0.0 && v < 1e5, where, field, v, "must be in (0, 1e5) mm");
  require(p.emissivity > 0.0 && p.emissivity <= 1.0, where, "emissivity", p.emissivity,
          "must be in (0, 1]");
  require(p.front_h_w_m2k >= 0.0 && p.rear_h_w_m2k >= 0.0, where, "h_w_m2k",
          std::min(p.front_h_w_m2k, p.rear_h_w_m2k), "must be >= 0");
  for (size_t i = 0; i < p.holes.size(); ++i) {
    const FlatBottomHole& h = p.holes[i];
    validate_disc(p, h.x_mm, h.y_mm, h.diameter_mm, h.depth_mm, where,
                  "holes[" + std::to_string(i) + "]");
  }
  for (size_t i = 0; i < p.delaminations.size(); ++i) {
    const Delamination& d = p.delaminations[i];
    const std::string field = "delaminations[" + std::to_string(i) + "]";
    validate_disc(p, d.x_mm, d.y_mm, d.diameter_mm, d.depth_mm, where, field);
    require(d.gap_mm > 0.0 && d.gap_k_w_mk > 0.0, where, field + ".gap", d.gap_mm,
            "gap and its conductivity must be > 0");
  }
  for (size_t i = 0; i < p.fiducials.size(); ++i) {
    const Fiducial& f = p.fiducials[i];
    const std::string field = "fiducials[" + std::to_string(i) + "]";
    validate_disc(p, f.x_mm, f.y_mm, 2.0 * f.outer_radius_mm, 0.5 * p.thickness_mm, where, field);
    require(f.inner_radius_mm > 0.5 * f.ring_width_mm && f.outer_radius_mm > f.inner_radius_mm,
            where, field + ".inner_radius_mm", f.inner_radius_mm,
            "rings must not overlap (0 < inner - width / 2, inner < outer)");
    require(f.emissivity > 0.0 && f.emissivity <= 1.0 && f.thickness_mm >= 0.0, where,
            field + ".emissivity", f.emissivity, "must be in (0, 1], thickness >= 0");
  }
}

}  // namespace inspect3d::thermo
