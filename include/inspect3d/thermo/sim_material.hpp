#pragma once
// Thermal properties of the plates the thermal simulator (sim_conduction.hpp) heats, and of the
// air that fills flat-bottom holes. Values at about 300 K:
//
//   name       k_xy W/mK  k_z W/mK  rho kg/m^3  c J/kgK  alpha_z mm^2/s  source
//   aluminium  177        177       2770        875      73.0            [1], alloy 2024-T6
//   steel      60.5       60.5      7854        434      17.7            [1], plain carbon steel
//   cfrp       3.5        0.64      1600        1200     0.333           [2]
//   pmma       0.19       0.19      1190        1470     0.109           [3]
//   air        0.0263     0.0263    1.1614      1007     22.5            [4]
//
// [1] Incropera & DeWitt, Fundamentals of Heat and Mass Transfer, 6th ed., table A.1.
// [2] Typical quasi-isotropic carbon/epoxy laminate: in-plane 3-5 and through-thickness
//     0.5-0.8 W/mK are the usual ranges; not checked against a datasheet here.
// [3] Handbook PMMA (acrylic); alpha 0.11 mm^2/s as docs/thermogram-format.md uses for the
//     real PMMA plate.
// [4] Incropera & DeWitt, table A.4, 300 K.
//
// CFRP is transversely isotropic (k_x = k_y = k_xy != k_z); the others are isotropic.
#include <string>
#include <vector>

namespace inspect3d::thermo {

struct ThermalMaterial {
  std::string name;
  double k_xy_w_mk = 0.0;  ///< in-plane conductivity (x and y)
  double k_z_w_mk = 0.0;   ///< through-thickness conductivity
  double density_kg_m3 = 0.0;
  double specific_heat_j_kgk = 0.0;
  std::string source;

  [[nodiscard]] double volumetric_heat_j_m3k() const { return density_kg_m3 * specific_heat_j_kgk; }
  /// Through-thickness diffusivity k_z / (rho c), mm^2/s (what depth estimates need).
  [[nodiscard]] double diffusivity_z_mm2_s() const;
  [[nodiscard]] double diffusivity_xy_mm2_s() const;
  /// Thermal effusivity sqrt(k_z rho c), W s^0.5 / (m^2 K).
  [[nodiscard]] double effusivity() const;
};

/// The table above, in that order.
[[nodiscard]] const std::vector<ThermalMaterial>& thermal_materials();
/// One row of the table by name; InputError naming `where` and `field` for an unknown name.
[[nodiscard]] ThermalMaterial thermal_material(const std::string& name,
                                               const std::string& where = "material",
                                               const std::string& field = "name");

}  // namespace inspect3d::thermo
