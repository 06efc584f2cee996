// inspect3d thermo simulate: a flash or step heated plate with flaws and fiducials seen by an IR
// camera (thermo/sim_thermogram.hpp), written as a thermogram directory
// (docs/thermogram-format.md) plus simulation.json (the ground truth), atomically.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "flag_checks.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/thermo/sim_thermogram.hpp"
#include "inspect3d/thermo/thermogram_io.hpp"

namespace inspect3d::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct SimulateOptions {
  std::string material = "pmma";
  double width_mm = 80.0, height_mm = 60.0, thickness_mm = 4.0;
  std::vector<std::string> flaws, fiducials;
  std::string heating = "flash", storage = "npy", out = "simulated.thermo";
  thermo::ThermalSimParams params;
  double h_front = 0.0, h_rear = 0.0;
};

/// "a,b,c" -> numbers; between min_n and max_n of them.
std::vector<double> numbers(const std::string& text, const std::string& flag, size_t min_n,
                            size_t max_n) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || !std::isfinite(x))
      throw input_error(flag, text, "'" + item + "' is not a number");
    v.push_back(x);
  }
  if (v.size() < min_n || v.size() > max_n)
    throw input_error(flag, text,
                      "expected " + std::to_string(min_n) + " to " + std::to_string(max_n) +
                          " comma-separated numbers");
  return v;
}

/// hole:x,y,diameter,depth[,adiabatic 0/1] or delam:x,y,diameter,depth[,gap_mm[,gap_k]].
void add_flaw(thermo::Plate& plate, const std::string& text) {
  const size_t colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  if (colon == std::string::npos || (kind != "hole" && kind != "delam"))
    throw input_error("--flaw", text, "expected hole:x,y,diameter,depth or delam:x,y,d,depth");
  const std::vector<double> v = numbers(text.substr(colon + 1), "--flaw", 4, 6);
  if (kind == "hole") {
    if (v.size() > 5) throw input_error("--flaw", text, "a hole takes 4 or 5 numbers");
    plate.holes.push_back({v[0], v[1], v[2], v[3], v.size() > 4 && v[4] != 0.0});
    return;
  }
  thermo::Delamination d{v[0], v[1], v[2], v[3]};
  if (v.size() > 4) d.gap_mm = v[4];
  if (v.size() > 5) d.gap_k_w_mk = v[5];
  plate.delaminations.push_back(d);
}

thermo::Plate plate_from(const SimulateOptions& o) {
  thermo::Plate plate = thermo::make_plate(thermo::thermal_material(o.material, "--material"),
                                           o.width_mm, o.height_mm, o.thickness_mm);
  plate.front_h_w_m2k = o.h_front;
  plate.rear_h_w_m2k = o.h_rear;
  for (const std::string& f : o.flaws) add_flaw(plate, f);
  for (const std::string& f : o.fiducials) {
    const std::vector<double> v = numbers(f, "--fiducial", 2, 4);
    thermo::Fiducial fid{v[0], v[1]};
    if (v.size() > 2) fid.inner_radius_mm = v[2];
    if (v.size() > 3) fid.outer_radius_mm = v[3];
    plate.fiducials.push_back(fid);
  }
  thermo::validate(plate, "--flaw/--fiducial");
  return plate;
}

json xy(const Eigen::Vector2d& p) { return json::array({p.x(), p.y()}); }

json truth_json(const thermo::Plate& p, const SimulateOptions& o,
                const thermo::ThermalSimResult& r) {
  const thermo::ThermalMaterial& m = p.material;
  json j = {{"format", "inspect3d-thermal-simulation"},
            {"version", 1},
            {"material",
             {{"name", m.name},
              {"k_xy_w_mk", m.k_xy_w_mk},
              {"k_z_w_mk", m.k_z_w_mk},
              {"density_kg_m3", m.density_kg_m3},
              {"specific_heat_j_kgk", m.specific_heat_j_kgk},
              {"diffusivity_z_mm2_s", m.diffusivity_z_mm2_s()},
              {"source", m.source}}},
            {"plate_mm", {p.width_mm, p.height_mm, p.thickness_mm}},
            {"heating", o.heating},
            {"grid", {{"nx", r.nx}, {"ny", r.ny}, {"nz", r.nz}, {"steps", r.steps}}},
            {"seed", o.params.seed},
            {"absorbed_energy_j", r.absorbed_energy_j},
            {"stored_energy_j", r.stored_energy_j},
            {"holes", json::array()},
            {"delaminations", json::array()},
            {"fiducials", json::array()}};
  for (size_t i = 0; i < p.holes.size(); ++i) {
    const thermo::FlatBottomHole& h = p.holes[i];
    j["holes"].push_back({{"centre_mm", {h.x_mm, h.y_mm}},
                          {"centre_px", xy(r.hole_px[i])},
                          {"diameter_mm", h.diameter_mm},
                          {"depth_mm", h.depth_mm},
                          {"adiabatic", h.adiabatic}});
  }
  for (size_t i = 0; i < p.delaminations.size(); ++i) {
    const thermo::Delamination& d = p.delaminations[i];
    j["delaminations"].push_back({{"centre_mm", {d.x_mm, d.y_mm}},
                                  {"centre_px", xy(r.delamination_px[i])},
                                  {"diameter_mm", d.diameter_mm},
                                  {"depth_mm", d.depth_mm},
                                  {"resistance_m2k_w", d.resistance_m2k_w()}});
  }
  for (size_t i = 0; i < p.fiducials.size(); ++i)
    j["fiducials"].push_back({{"centre_mm", xy(r.fiducials[i].centre_mm)},
                              {"centre_px", xy(r.fiducials[i].centre_px)},
                              {"in_image", r.fiducials[i].in_image},
                              {"inner_radius_mm", p.fiducials[i].inner_radius_mm},
                              {"outer_radius_mm", p.fiducials[i].outer_radius_mm}});
  return j;
}

/// The thermogram directory and simulation.json in one atomic directory: the thermogram is
/// written into a subfolder of the temporary directory and its files moved up.
void write_output(const fs::path& out, const thermo::Thermogram& t, const json& truth,
                  thermo::FrameStorage storage) {
  write_directory_atomically(out, [&](const fs::path& tmp) {
    const fs::path sub = tmp / "thermogram";
    thermo::write_thermogram(sub, t, {storage});
    for (const fs::directory_entry& e : fs::directory_iterator(sub))
      fs::rename(e.path(), tmp / e.path().filename());
    fs::remove(sub);
    write_text_file(tmp / "simulation.json", truth.dump(1) + "\n");
  });
}

int run_simulate(SimulateOptions o) {
  thermo::Plate plate = plate_from(o);
  thermo::ThermalSimParams& p = o.params;
  p.heating.kind =
      o.heating == "step" ? thermo::ExcitationKind::Step : thermo::ExcitationKind::Flash;
  check_output_path(o.out, OutputKind::Directory);
  const thermo::ThermalSimResult r = thermo::simulate_thermogram(plate, p);
  write_output(o.out, r.thermogram, truth_json(plate, o, r),
               o.storage == "png16" ? thermo::FrameStorage::Png16 : thermo::FrameStorage::Npy);
  std::cout << "simulated " << plate.material.name << " " << plate.thickness_mm << " mm, grid "
            << r.nx << " x " << r.ny << " x " << r.nz << ", " << r.steps << " steps; "
            << r.thermogram.width << " x " << r.thermogram.height << " x " << r.thermogram.frames()
            << " frames -> " << o.out << " (+ simulation.json)\n";
  return 0;
}

void add_plate_options(CLI::App* sub, SimulateOptions& o) {
  std::vector<std::string> names;
  for (const thermo::ThermalMaterial& m : thermo::thermal_materials())
    if (m.name != "air") names.push_back(m.name);
  sub->add_option("--material", o.material, "Plate material (thermo/sim_material.hpp table)")
      ->capture_default_str()
      ->check(CLI::IsMember(names));
  sub->add_option("--width-mm", o.width_mm, "Plate width (x)")
      ->capture_default_str()
      ->check(kPositive);
  sub->add_option("--height-mm", o.height_mm, "Plate height (y)")
      ->capture_default_str()
      ->check(kPositive);
  sub->add_option("--thickness-mm", o.thickness_mm, "Plate thickness")
      ->capture_default_str()
      ->check(kPositive);
  sub->add_option("--flaw", o.flaws,
                  "hole:x,y,diameter,depth[,adiabatic] (flat-bottom hole from the rear, depth = "
                  "material left above it) or delam:x,y,diameter,depth[,gap_mm[,gap_k_w_mk]] "
                  "(mm; repeatable)")
      ->take_all();
  sub->add_option("--fiducial", o.fiducials,
                  "x,y[,inner_radius,outer_radius]: aluminium double ring (mm; repeatable)")
      ->take_all();
  sub->add_option("--h-front", o.h_front, "Front convection coefficient, W/m^2K (0: adiabatic)")
      ->capture_default_str()
      ->check(kNonNegative);
  sub->add_option("--h-rear", o.h_rear, "Rear convection coefficient, W/m^2K")
      ->capture_default_str()
      ->check(kNonNegative);
}

void add_run_options(CLI::App* sub, SimulateOptions& o) {
  thermo::ThermalSimParams& p = o.params;
  sub->add_option("--heating", o.heating, "flash (Dirac at t = 0) or step (from t = 0)")
      ->capture_default_str()
      ->check(CLI::IsMember({"flash", "step"}));
  sub->add_option("--energy", p.heating.flash_energy_j_m2, "Flash energy, J/m^2 (incident)")
      ->capture_default_str()
      ->check(kNonNegative);
  sub->add_option("--power", p.heating.step_power_w_m2, "Step power, W/m^2 (incident)")
      ->capture_default_str()
      ->check(kNonNegative);
  sub->add_option("--step-s", p.heating.step_duration_s, "Step length, s (0: the whole record)")
      ->capture_default_str()
      ->check(kNonNegative);
  sub->add_option("--frames", p.camera.frames, "Frames recorded")
      ->capture_default_str()
      ->check(CLI::Range(2, 100000));
  sub->add_option("--fps", p.camera.frame_rate_hz, "Frame rate, Hz")
      ->capture_default_str()
      ->check(kPositive);
  sub->add_option("--camera-width", p.camera.width, "IR image width, px")
      ->capture_default_str()
      ->check(CLI::Range(1, 8192));
  sub->add_option("--camera-height", p.camera.height, "IR image height, px")
      ->capture_default_str()
      ->check(CLI::Range(1, 8192));
  sub->add_option("--netd", p.camera.netd_k, "NETD (noise sigma), K")
      ->capture_default_str()
      ->check(kNonNegative);
  sub->add_option("--dx", p.grid.dx_mm, "Lateral cell size, mm")
      ->capture_default_str()
      ->check(kPositive);
  sub->add_option("--seed", p.seed, "Noise seed")->capture_default_str();
  sub->add_option("--threads", p.threads, "Worker threads (0: all cores)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  sub->add_option("--storage", o.storage, "Frames as npy (float32, exact) or png16")
      ->capture_default_str()
      ->check(CLI::IsMember({"npy", "png16"}));
  sub->add_option("-o,--output", o.out, "Output thermogram directory")->capture_default_str();
}

}  // namespace

void add_thermo_simulate_command(CLI::App* thermo, int& exit_code) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* sub = thermo->add_subcommand(
      "simulate",
      "Simulate flash / step thermography of a plate with flat-bottom holes, delaminations and "
      "fiducials (3-D finite volumes, Douglas ADI) seen by an IR camera; writes a thermogram "
      "directory with simulation.json (truth), atomically. Exit 0 on success, 2 on bad input");
  add_plate_options(sub, *o);
  add_run_options(sub, *o);
  sub->callback([o, &exit_code] { exit_code = run_simulate(*o); });
}

}  // namespace inspect3d::cli
