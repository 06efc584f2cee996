// thermo_sim figures (exp_thermo_sim.cpp): C1 fits, depth errors, detection against depth /
// diameter, and the 1-D Parker accuracy of the conduction model.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>

#include "inspect3d/thermo/blind_frequency.hpp"
#include "inspect3d/thermo/sim_thermogram.hpp"

namespace inspect3d::cli {
namespace {

using nlohmann::json;
using namespace thermo;

/// C1 that makes z = C1 sqrt(alpha / (pi f_b)) exact.
double c1_of(double z, double alpha, double fb) { return z / std::sqrt(alpha / (M_PI * fb)); }

struct C1Fit {
  std::vector<double> logs;
  [[nodiscard]] json summary() const {
    if (logs.empty()) return {{"holes", 0}};
    double m = 0.0, s = 0.0;
    for (double l : logs) m += l;
    m /= logs.size();
    for (double l : logs) s += (l - m) * (l - m);
    const double sd = logs.size() > 1 ? std::sqrt(s / (logs.size() - 1)) : 0.0;
    // Geometric mean: least squares on log z; the spread is the factor of one sd.
    return {{"c1", std::exp(m)}, {"spread_factor", std::exp(sd)}, {"holes", logs.size()}};
  }
};

/// Only blind frequencies measured on the thermal-wave lobe (lobe -1) calibrate C1.
void add(C1Fit& f, const json& h, const char* key, const char* lobe, double alpha) {
  if (!h[key].is_null() && h[lobe] == -1)
    f.logs.push_back(std::log(c1_of(h["depth_mm"], alpha, h[key])));
}

/// Per depth: the chain's estimates with the published and with the fitted C1.
json depth_errors(const json& run, double c1_fit) {
  std::map<double, std::vector<double>> fb_by_depth;
  std::map<double, int> holes_by_depth, tail_by_depth;
  const double alpha = run["alpha_z_mm2_s"];
  for (const json& h : run["holes"]) {
    ++holes_by_depth[h["depth_mm"]];
    if (h["detected"] && !h["chain_fb_hz"].is_null()) {
      fb_by_depth[h["depth_mm"]].push_back(h["chain_fb_hz"]);
      if (h["chain_lobe"] == 1) ++tail_by_depth[h["depth_mm"]];
    }
  }
  json rows = json::array();
  for (const auto& [z, n] : holes_by_depth) {
    json row = {{"depth_mm", z},
                {"holes", n},
                {"with_depth", fb_by_depth[z].size()},
                {"f_b_on_the_tail", tail_by_depth[z]}};
    for (const auto& [name, c1] : {std::pair{"published", kBlindFrequencyC1}, {"fitted", c1_fit}}) {
      double sum = 0.0, abs_err = 0.0;
      for (double fb : fb_by_depth[z]) {
        const double est = depth_from_blind_frequency_mm(fb, alpha, c1);
        sum += est, abs_err += std::abs(est - z);
      }
      const double k = static_cast<double>(fb_by_depth[z].size());
      if (k > 0)
        row[name] = {{"c1", c1}, {"mean_estimate_mm", sum / k}, {"mean_abs_error_mm", abs_err / k}};
    }
    rows.push_back(row);
  }
  return rows;
}

json detection_by_ratio(const std::vector<json>& runs) {
  const std::vector<double> edges = {0.0, 0.1, 0.2, 0.35, 0.5, 1.0};
  json rows = json::array();
  for (size_t b = 0; b + 1 < edges.size(); ++b) {
    int n = 0, found = 0;
    for (const json& r : runs)
      for (const json& h : r["holes"]) {
        const double ratio = h["depth_mm"].get<double>() / h["diameter_mm"].get<double>();
        if (ratio < edges[b] || ratio >= edges[b + 1]) continue;
        ++n;
        found += h["detected"].get<bool>() ? 1 : 0;
      }
    if (n > 0)
      rows.push_back({{"depth_over_diameter", {edges[b], edges[b + 1]}},
                      {"holes", n},
                      {"detected", found},
                      {"rate", static_cast<double>(found) / n}});
  }
  return rows;
}

void print(std::ostream& log, const json& out) {
  for (const json& m : out["materials"]) {
    log << m["material"].get<std::string>() << ": C1 chain " << m["c1_chain"].dump() << ", oracle "
        << m["c1_oracle"].dump() << "\n";
    for (const json& row : m["depth_errors"]) log << "  " << row.dump() << "\n";
  }
  log << "pooled C1: chain " << out["c1_pooled_chain"].dump() << ", oracle "
      << out["c1_pooled_oracle"].dump() << "\n";
  for (const json& row : out["detection"]) log << "detection " << row.dump() << "\n";
}

}  // namespace

json thermo_sim_figures(const std::vector<json>& runs, std::ostream* log) {
  json out = {{"materials", json::array()}};
  C1Fit pooled_chain, pooled_oracle;
  for (const json& r : runs) {
    C1Fit chain, oracle;
    const double alpha = r["alpha_z_mm2_s"];
    for (const json& h : r["holes"]) {
      if (h["detected"]) add(chain, h, "chain_fb_hz", "chain_lobe", alpha);
      add(oracle, h, "oracle_fb_hz", "oracle_lobe", alpha);
    }
    if (r["heating"] == "flash") {  // C1 is defined for flash excitation
      pooled_chain.logs.insert(pooled_chain.logs.end(), chain.logs.begin(), chain.logs.end());
      pooled_oracle.logs.insert(pooled_oracle.logs.end(), oracle.logs.begin(), oracle.logs.end());
    }
    json m = r;
    m["c1_chain"] = chain.summary();
    m["c1_oracle"] = oracle.summary();
    out["materials"].push_back(m);
  }
  out["c1_pooled_chain"] = pooled_chain.summary();
  out["c1_pooled_oracle"] = pooled_oracle.summary();
  const double c1 = out["c1_pooled_chain"].value("c1", kBlindFrequencyC1);
  for (json& m : out["materials"]) m["depth_errors"] = depth_errors(m, c1);
  out["detection"] = detection_by_ratio(runs);
  if (log) print(*log, out);
  return out;
}

/// Front and rear max relative errors of a 1-D steel plate (3 mm, default grid, 200 Hz over
/// Fo 0.02 .. 1.47) against Parker et al. 1961 eq. 2 (as tests/thermo/sim_conduction_test.cpp).
json thermo_sim_parker() {
  const Plate plate = make_plate(thermal_material("steel"), 1.0, 1.0, 3.0);
  GridParams g;
  g.dx_mm = 1.0;
  const ConductionGrid grid = build_grid(plate, g);
  const double alpha = plate.material.diffusivity_z_mm2_s(), L = plate.thickness_mm;
  std::vector<double> times;
  for (int k = 1; k <= 150; ++k) times.push_back(k / 200.0);
  const HeatingParams heating;
  const double scale = heating.flash_energy_j_m2 * plate.emissivity /
                       (plate.material.volumetric_heat_j_m3k() * L * 1e-3);
  double front = 0.0, rear = 0.0;
  ConductionSolver solver(grid);
  run_schedule(solver, grid, heating, times, {}, [&](int k, const ConductionSolver& s) {
    const double fo = alpha * times[k] / (L * L);
    if (fo < 0.02) return;
    double pf = 1.0, pr = 1.0;
    for (int n = 1; n < 1000; ++n) {
      const double term = 2.0 * std::exp(-n * n * M_PI * M_PI * fo);
      pf += term, pr += n % 2 ? -term : term;
    }
    front = std::max(front, std::abs(s.front_surface_rise()[0] / (scale * pf) - 1.0));
    rear = std::max(rear, std::abs(s.rear_surface_rise()[0] - scale * pr) / scale);
  });
  return {{"plate", "steel 3 mm, 1-D, default grid"},
          {"cells_z", grid.nz},
          {"front_max_rel_error", front},
          {"rear_max_error_of_final_rise", rear}};
}

}  // namespace inspect3d::cli
