// thermo_sim: the thermal simulator used to calibrate and test the thermogram analysis (issue 12
// parts 2 and 3). Per material (PMMA, CFRP, steel) one flash-heated plate 4 mm thick with 12
// flat-bottom holes (depths 0.5-2 mm x diameters 3, 6, 10 mm), convective faces (h = 10
// W/m^2K), 6 kJ/m^2, an IR camera of the grid's pixel size (0.5 mm) with NETD 25 mK, seeded;
// records of 500 frames over 11 mm^2 / alpha; plus the PMMA plate under step heating. Then:
//   parker            1-D accuracy of the conduction model against Parker et al. 1961
//   per hole          detected by thermo::analyze on its automatic map or on PPT bin 1 (a flaw
//                     centroid within max(D/2, 2 px) of the hole), f_b of the chain (segmented
//                     flaw, background-removed phase) and an oracle f_b (true disc of D/4
//                     radius against sound pixels >= D/2 + 4 mm from every hole)
//   c1                C1 = z / sqrt(alpha / (pi f_b)) per hole, geometric mean per material and
//                     pooled over the flash plates (least squares on log z), chain and oracle;
//                     only f_b measured on the thermal-wave lobe (negative phase contrast)
//                     counts: the positive tail is truncation leakage (HoleResult)
//   depth_errors      per depth, the chain's estimates with the published and the fitted C1
//   detection         against depth / diameter
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "experiment.hpp"
#include "inspect3d/thermo/analyze.hpp"
#include "inspect3d/thermo/sim_thermogram.hpp"

namespace inspect3d::cli {
namespace {

using nlohmann::json;
using namespace thermo;

struct PlateCase {
  std::string material;
  double thickness_mm = 4.0;
  std::vector<double> depths_mm;
  std::vector<double> diameters_mm;
  double fps = 10.0;
  int frames = 500;
  double dx_mm = 0.5;
  double pitch_mm = 20.0;
  int max_bins = 160;
  bool step = false;  ///< step heating (analysed as dT/dt) instead of a flash
};

/// Records scaled by the diffusivity: 11 mm^2 / alpha (100 s for PMMA), 500 frames, so that
/// bin n sits at the same Fourier number in every material and the 0.5 .. 2 mm holes' blind
/// frequencies (C1 ~ 1.5-2) fall between bins 2 and 60.
std::vector<PlateCase> cases(bool quick) {
  if (quick) return {{"pmma", 4.0, {0.5, 1.0}, {6.0, 10.0}, 5.0, 250, 1.0, 20.0, 100}};
  std::vector<PlateCase> out;
  for (const char* m : {"pmma", "cfrp", "steel"}) {
    const double record_s = 11.0 / thermal_material(m).diffusivity_z_mm2_s();
    out.push_back(
        {m, 4.0, {0.5, 1.0, 1.5, 2.0}, {3.0, 6.0, 10.0}, 500 / record_s, 500, 0.5, 20.0, 120});
  }
  // Step heating on for the whole record (as the real PMMA set): does the flash C1 transfer?
  out.push_back(out.front());
  out.back().step = true;
  return out;
}

/// Holes on a grid: one column per depth, one row per diameter.
Plate plate_of(const PlateCase& c) {
  Plate p = make_plate(thermal_material(c.material), c.pitch_mm * c.depths_mm.size(),
                       c.pitch_mm * c.diameters_mm.size(), c.thickness_mm);
  p.front_h_w_m2k = p.rear_h_w_m2k = 10.0;
  for (size_t j = 0; j < c.diameters_mm.size(); ++j)
    for (size_t i = 0; i < c.depths_mm.size(); ++i)
      p.holes.push_back(
          {(i + 0.5) * c.pitch_mm, (j + 0.5) * c.pitch_mm, c.diameters_mm[j], c.depths_mm[i]});
  return p;
}

ThermalSimParams sim_params(const PlateCase& c, const Plate& p, unsigned seed) {
  ThermalSimParams s;
  s.grid.dx_mm = c.dx_mm;
  s.heating.flash_energy_j_m2 = 6000.0;
  if (c.step) {
    s.heating.kind = ExcitationKind::Step;
    s.heating.step_power_w_m2 = 1000.0;
  }
  s.camera.frame_rate_hz = c.fps;
  s.camera.frames = c.frames;
  s.camera.netd_k = 0.025;
  s.camera.width = static_cast<int>(std::lround((p.width_mm - 2.0) / c.dx_mm));
  s.camera.height = static_cast<int>(std::lround((p.height_mm - 2.0) / c.dx_mm));
  s.seed = seed;
  return s;
}

/// Pixels within radius_px of (cx, cy) (inside = true) or farther than radius_px from every
/// centre (inside = false), leaving a border of `margin` px out.
ImageU8 disc_mask(int w, int h, const std::vector<Eigen::Vector2d>& centres,
                  const std::vector<double>& radius_px, bool inside, int margin) {
  ImageU8 m(w, h, 0);
  for (int y = margin; y < h - margin; ++y)
    for (int x = margin; x < w - margin; ++x) {
      bool near = false;
      for (size_t i = 0; i < centres.size(); ++i)
        near = near || std::hypot(x - centres[i].x(), y - centres[i].y()) <= radius_px[i];
      m(x, y) = near == inside ? 255 : 0;
    }
  return m;
}

struct HoleResult {
  double depth_mm = 0.0, diameter_mm = 0.0;
  bool detected = false;       ///< by either analysis below
  bool detected_auto = false;  ///< on the chain's automatic (most significant) map
  bool detected_bin1 = false;  ///< on PPT phase bin 1 (the lowest frequency: deep flaws)
  double chain_fb_hz = NAN, oracle_fb_hz = NAN, position_error_px = NAN;
  /// Sign of the phase contrast at the bin f_b starts from: negative is the thermal-wave lobe
  /// of a hole (its phase leads less); positive is the slowly decaying tail that the contrast
  /// left at the end of the record puts on every bin (truncation leakage).
  int chain_lobe = 0, oracle_lobe = 0;
};

/// The oracle f_b of each hole: its central disc against the far sound area.
void oracle_blind(const ThermalSimResult& r, const Plate& p, const PptResult& ppt,
                  std::vector<HoleResult>& out) {
  const double px = r.thermogram.pixel_mm;
  std::vector<double> keep_out;
  for (const FlatBottomHole& h : p.holes) keep_out.push_back((0.5 * h.diameter_mm + 4.0) / px);
  const int w = r.thermogram.width, hgt = r.thermogram.height;
  const ImageU8 sound = disc_mask(w, hgt, r.hole_px, keep_out, false, 3);
  for (size_t i = 0; i < p.holes.size(); ++i) {
    const ImageU8 flaw = disc_mask(w, hgt, {r.hole_px[i]},
                                   {std::max(1.0, 0.25 * p.holes[i].diameter_mm / px)}, true, 0);
    const BlindFrequencyResult b = blind_frequency(ppt, flaw, sound);
    if (!b.found) continue;
    out[i].oracle_fb_hz = b.frequency_hz;
    out[i].oracle_lobe = b.contrast_rad[b.peak_bin] < 0.0 ? -1 : 1;
  }
}

/// Detection and the chain's f_b: the flaw nearest each hole, within max(D/2, 2 px). The
/// automatic map's f_b is kept when both analyses find the hole.
void chain_results(const ThermalSimResult& r, const Plate& p, const Analysis& a, bool auto_map,
                   std::vector<HoleResult>& out) {
  for (size_t i = 0; i < p.holes.size(); ++i) {
    const double reach = std::max(2.0, 0.5 * p.holes[i].diameter_mm / r.thermogram.pixel_mm);
    const FlawReport* best = nullptr;
    double best_d = INFINITY;
    for (const FlawReport& f : a.flaws) {
      const double d =
          std::hypot(f.flaw.centroid_x - r.hole_px[i].x(), f.flaw.centroid_y - r.hole_px[i].y());
      if (d <= reach && d < best_d) best = &f, best_d = d;
    }
    if (!best) continue;
    (auto_map ? out[i].detected_auto : out[i].detected_bin1) = true;
    if (out[i].detected && !auto_map) continue;
    out[i].detected = true;
    out[i].position_error_px = best_d;
    if (best->blind.found) {
      out[i].chain_fb_hz = best->blind.frequency_hz;
      out[i].chain_lobe = best->blind.contrast_rad[best->blind.peak_bin] < 0.0 ? -1 : 1;
    }
  }
}

struct CaseRun {
  PlateCase c;
  double alpha = 0.0;
  std::vector<HoleResult> holes;
  json figures;
};

CaseRun run_case(const PlateCase& c, unsigned seed, std::ostream* log) {
  CaseRun run{c, thermal_material(c.material).diffusivity_z_mm2_s(), {}, {}};
  const Plate p = plate_of(c);
  const auto t0 = std::chrono::steady_clock::now();
  const ThermalSimResult r = simulate_thermogram(p, sim_params(c, p, seed));
  const auto t1 = std::chrono::steady_clock::now();
  AnalyzeParams ap;
  ap.diffusivity_mm2_s = run.alpha;
  ap.max_bins_searched = c.max_bins;
  ap.background.margin_px = 3;
  const Analysis a = analyze(r.thermogram, ap);
  ap.map_index = 1;
  const Analysis a1 = analyze(r.thermogram, ap);
  PptParams pp;
  pp.max_bins = c.max_bins + 2;
  // As the chain does: step heating analysed as dT/dt, the flash response.
  const PptResult ppt = run_ppt(c.step ? time_derivative(r.thermogram) : r.thermogram, pp);
  const auto t2 = std::chrono::steady_clock::now();
  for (const FlatBottomHole& h : p.holes) run.holes.push_back({h.depth_mm, h.diameter_mm});
  chain_results(r, p, a, true, run.holes);
  chain_results(r, p, a1, false, run.holes);
  oracle_blind(r, p, ppt, run.holes);
  const double sim_s = std::chrono::duration<double>(t1 - t0).count();
  const double ana_s = std::chrono::duration<double>(t2 - t1).count();
  run.figures = {{"grid", {r.nx, r.ny, r.nz}},
                 {"steps", r.steps},
                 {"image_px", {r.thermogram.width, r.thermogram.height}},
                 {"frames", c.frames},
                 {"fps", c.fps},
                 {"pixel_mm", r.thermogram.pixel_mm},
                 {"alpha_z_mm2_s", run.alpha},
                 {"flaws_found", a.flaws.size()},
                 {"map", a.map_what},
                 {"flaws_found_bin1", a1.flaws.size()},
                 {"simulate_s", sim_s},
                 {"analyze_s", ana_s}};
  if (log)
    *log << c.material << (c.step ? " (step)" : "") << ": grid " << r.nx << " x " << r.ny << " x "
         << r.nz << ", " << r.steps << " steps, simulated in " << sim_s << " s, analysed in "
         << ana_s << " s, " << a.flaws.size() << " flaws on " << a.map_what << "\n";
  return run;
}

}  // namespace

// Figures from the runs: exp_thermo_sim_figures.cpp.
json thermo_sim_figures(const std::vector<json>& runs, std::ostream* log);
json thermo_sim_parker();

json run_thermo_sim(const ExperimentOptions& o) {
  std::vector<json> runs;
  for (const PlateCase& c : cases(o.quick)) {
    const CaseRun r = run_case(c, o.seed, o.log);
    count_step(o, "plates");
    json holes = json::array();
    const auto number = [](double v) { return std::isfinite(v) ? json(v) : json(); };
    for (const HoleResult& h : r.holes)
      holes.push_back({{"depth_mm", h.depth_mm},
                       {"diameter_mm", h.diameter_mm},
                       {"detected", h.detected},
                       {"detected_auto_map", h.detected_auto},
                       {"detected_bin1", h.detected_bin1},
                       {"position_error_px", number(h.position_error_px)},
                       {"chain_fb_hz", number(h.chain_fb_hz)},
                       {"chain_lobe", h.chain_lobe},
                       {"oracle_fb_hz", number(h.oracle_fb_hz)},
                       {"oracle_lobe", h.oracle_lobe}});
    runs.push_back({{"material", c.material + (c.step ? "_step" : "")},
                    {"heating", c.step ? "step" : "flash"},
                    {"alpha_z_mm2_s", r.alpha},
                    {"run", r.figures},
                    {"holes", holes}});
  }
  json out = thermo_sim_figures(runs, o.log);
  out["parker"] = thermo_sim_parker();
  out["seed"] = o.seed;
  out["quick"] = o.quick;
  return out;
}

}  // namespace inspect3d::cli
