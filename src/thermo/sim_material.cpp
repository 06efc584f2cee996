#include "inspect3d/thermo/sim_material.hpp"

#include <cmath>

#include "inspect3d/core/error.hpp"

namespace inspect3d::thermo {

double ThermalMaterial::diffusivity_z_mm2_s() const {
  return k_z_w_mk / volumetric_heat_j_m3k() * 1e6;
}

double ThermalMaterial::diffusivity_xy_mm2_s() const {
  return k_xy_w_mk / volumetric_heat_j_m3k() * 1e6;
}

double ThermalMaterial::effusivity() const { return std::sqrt(k_z_w_mk * volumetric_heat_j_m3k()); }

const std::vector<ThermalMaterial>& thermal_materials() {
  static const std::vector<ThermalMaterial> table = {
      {"aluminium", 177.0, 177.0, 2770.0, 875.0, "Incropera & DeWitt 6th ed. table A.1, 2024-T6"},
      {"steel", 60.5, 60.5, 7854.0, 434.0,
       "Incropera & DeWitt 6th ed. table A.1, plain carbon steel"},
      {"cfrp", 3.5, 0.64, 1600.0, 1200.0,
       "typical quasi-isotropic carbon/epoxy laminate (not from a datasheet)"},
      {"pmma", 0.19, 0.19, 1190.0, 1470.0, "handbook PMMA (acrylic)"},
      {"air", 0.0263, 0.0263, 1.1614, 1007.0, "Incropera & DeWitt 6th ed. table A.4, 300 K"},
  };
  return table;
}

ThermalMaterial thermal_material(const std::string& name, const std::string& where,
                                 const std::string& field) {
  std::string names;
  for (const ThermalMaterial& m : thermal_materials()) {
    if (m.name == name) return m;
    names += (names.empty() ? "" : ", ") + m.name;
  }
  throw input_error(where, field, "unknown material '" + name + "' (known: " + names + ")");
}

}  // namespace inspect3d::thermo
