// noise_limit: is the measured depth noise at the limit the image noise allows, and does the
// per-point `uncertainty` field predict it?
//
// One plane pose (the plane_steps plane at the rig's target), a central window of the camera at
// full resolution, R renderings with independent sensor noise (same geometry and sub-pixel
// jitter). Measured noise = pixel-wise standard deviation over the R repeats of the range along
// the camera ray, pooled as sqrt(mean variance): repeat-to-repeat scatter excludes systematic
// errors (projector quantization, interpolation), which do not change between repeats.
//
// Prediction for N-step phase shifting: sigma_phi = sqrt(2 / N) sigma_I / B (the phase's
// first-order noise for equally spaced steps; with signal-dependent shot noise it holds for the
// noise at the mean intensity A, averaged over the phase), sigma_up = sigma_phi p / (2 pi), and
// sigma_range = sigma_up / |d up / d range| along the pixel's ray (finite difference of the
// projector projection at the true point). A and B come from the rendered frames, sigma_I from
// the sensor model of docs/capture-format.md 2.1 (shot + read + 1/12 DN^2 quantization), all
// computed here without the decoder's or the triangulation's own noise code.
#include <cmath>
#include <limits>

#include "exp_common.hpp"
#include "inspect3d/sim/scenes.hpp"

namespace inspect3d::cli {

namespace {

using nlohmann::json;
constexpr double kPi = 3.14159265358979323846;

struct NoiseConfig {
  std::string name;
  std::string family;
  int steps = 0;  ///< phase families: N
};

std::vector<NoiseConfig> noise_configs() {
  return {{"gray_phase_N3", "gray_phase", 3}, {"gray_phase_N4", "gray_phase", 4},
          {"gray_phase_N8", "gray_phase", 8}, {"multi_frequency_N4", "multi_frequency", 4},
          {"strip_edge", "strip_edge", 0},    {"line_shift", "line_shift", 0}};
}

// sigma_I (DN) of a pixel reading `dn`, from the sensor model (gamma 1).
double sensor_sigma(const SensorModel& s, double dn) {
  const double dn_per_e = s.gain * s.dn_max() / s.full_well_e;
  const double electrons = std::max(dn - s.black_level_dn, 0.0) / dn_per_e;
  const double var_e = (s.shot_noise ? electrons : 0.0) + s.read_noise_e * s.read_noise_e;
  return std::sqrt(dn_per_e * dn_per_e * var_e + 1.0 / 12.0);
}

// Accumulates, per pixel, the decoded range and the predicted sigmas over the repeats.
struct PixelStats {
  std::vector<double> sum, sum2, unc2, mean_a, mean_b;
  std::vector<int> count;
  explicit PixelStats(size_t n) : sum(n), sum2(n), unc2(n), mean_a(n), mean_b(n), count(n) {}
};

// A and B of the sinusoid frames of axis x (finest period first for multi_frequency).
void add_phase_amplitudes(const std::vector<ImageF>& frames, const SequenceSpec& seq,
                          PixelStats& st) {
  const std::vector<FrameSpec> specs = make_frames(seq);
  std::vector<size_t> idx;
  for (size_t k = 0; k < specs.size(); ++k)
    if (specs[k].kind == FrameSpec::Kind::Sinusoid && specs[k].period_px == seq.periods_px[0])
      idx.push_back(k);
  const double n = static_cast<double>(idx.size());
  for (size_t i = 0; i < st.sum.size(); ++i) {
    double a = 0, c = 0, s = 0;
    for (size_t k : idx) {
      const double v = frames[k].pixels[i];
      a += v, c += v * std::cos(specs[k].phase_rad), s += v * std::sin(specs[k].phase_rad);
    }
    st.mean_a[i] += a / n;
    st.mean_b[i] += 2.0 / n * std::hypot(c, s);
  }
}

void add_scan(const exp::Scan& s, const Eigen::Vector3d& cam_centre, PixelStats& st) {
  const ScalarField* unc = s.cloud.scalar("uncertainty");
  for (size_t i = 0; i < s.cloud.size(); ++i) {
    if (!s.cloud.is_valid(i) || !unc) continue;
    const double t = (s.cloud.positions[i].cast<double>() - cam_centre).norm();
    st.sum[i] += t, st.sum2[i] += t * t, st.unc2[i] += unc->values[i] * unc->values[i];
    ++st.count[i];
  }
}

// sigma of the range predicted from sqrt(2/N) sigma_I / B, or NaN without a true point.
double predicted_sigma_range(const exp::SceneScanner& sc, size_t i, double a, double b, int steps,
                             double period) {
  const auto& gt = sc.ground_truth();
  const Eigen::Vector3d x(gt.xyz[3 * i], gt.xyz[3 * i + 1], gt.xyz[3 * i + 2]);
  const PosedDevice& cam = sc.rig().cameras[0].device;
  const PosedDevice& proj = sc.rig().projector.device;
  if (!x.allFinite() || !(b > 0)) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d dir = (x - cam.centre_in_world()).normalized();
  const double h = 0.01;  // mm; up is smooth along the ray, so the central difference is exact
  const auto p1 = proj.project_world(x + h * dir), p0 = proj.project_world(x - h * dir);
  if (!p1 || !p0) return std::numeric_limits<double>::quiet_NaN();
  const double dup_dt = (p1->x() - p0->x()) / (2 * h);
  const double sigma_phi = std::sqrt(2.0 / steps) * sensor_sigma(sc.rig().cameras[0].sensor, a) / b;
  return sigma_phi * period / (2 * kPi) / std::abs(dup_dt);
}

struct Pooled {
  double var = 0, unc2 = 0, pred2 = 0;
  size_t pixels = 0, outliers = 0;
};

Pooled pool(const exp::SceneScanner& sc, const PixelStats& st, int repeats, const NoiseConfig& c,
            double period) {
  Pooled p;
  for (size_t i = 0; i < st.sum.size(); ++i) {
    if (st.count[i] != repeats) continue;  // valid in every repeat only
    const double n = repeats, mean = st.sum[i] / n;
    const double var = std::max(st.sum2[i] - n * mean * mean, 0.0) / (n - 1);
    const double unc2 = st.unc2[i] / n;
    // A Gray order error moves a point by a whole period (mm); 100 predicted sigmas is far from
    // any Gaussian tail and far below such a jump.
    if (var > 1e4 * unc2) {
      ++p.outliers;
      continue;
    }
    if (c.steps > 0) {
      const double s =
          predicted_sigma_range(sc, i, st.mean_a[i] / n, st.mean_b[i] / n, c.steps, period);
      if (!std::isfinite(s)) continue;
      p.pred2 += s * s;
    }
    p.var += var, p.unc2 += unc2;
    ++p.pixels;
  }
  return p;
}

// Figures of one decoder setting from its accumulated statistics.
json config_json(const exp::SceneScanner& sc, const NoiseConfig& c, const PixelStats& st,
                 int repeats, double period) {
  const Pooled p = pool(sc, st, repeats, c, period);
  const double measured = std::sqrt(p.var / p.pixels), unc = std::sqrt(p.unc2 / p.pixels);
  json j = {{"family", c.family},
            {"pixels", p.pixels},
            {"outlier_pixels", p.outliers},
            {"measured_sigma_um", exp::round_to(measured * 1e3, 4)},
            {"uncertainty_rms_um", exp::round_to(unc * 1e3, 4)},
            {"ratio_measured_over_uncertainty", exp::round_to(measured / unc, 4)}};
  if (c.steps > 0) {
    const double pred = std::sqrt(p.pred2 / p.pixels);
    j["steps"] = c.steps;
    j["period_px"] = period;
    j["predicted_sigma_um"] = exp::round_to(pred * 1e3, 4);
    j["ratio_measured_over_predicted"] = exp::round_to(measured / pred, 4);
  }
  return j;
}

// Renders the configuration `repeats` times and decodes every rendering twice: with the sensor
// model given to the decoder (exact for the simulator) and with the decoder's own noise estimate
// (what `reconstruct` does by default).
json run_config(exp::SceneScanner& sc, const NoiseConfig& c, int repeats, int stream0) {
  SequenceSpec seq = exp::family_sequence(c.family, sc.rig());
  if (c.steps > 0) seq.steps = c.steps;
  exp::ScanParams params[2];
  params[1].noise_from_rig_sensor = false;
  const size_t n = static_cast<size_t>(sc.rig().cameras[0].device.model.width) *
                   sc.rig().cameras[0].device.model.height;
  std::vector<PixelStats> st(2, PixelStats(n));
  std::string status;
  double plane_rms = std::nan("");
  const Eigen::Vector3d centre = sc.rig().cameras[0].device.centre_in_world();
  for (int r = 0; r < repeats; ++r) {
    const std::vector<ImageF> frames = sc.render(seq, stream0 + r);
    for (int v = 0; v < 2; ++v) {
      const exp::Scan s = sc.reconstruct(frames, seq, params[v]);
      if (!s.status.empty()) status = s.status;
      if (c.steps > 0) add_phase_amplitudes(frames, seq, st[v]);
      add_scan(s, centre, st[v]);
      if (r == 0 && v == 0) plane_rms = exp::fit_plane(exp::cloud_points(s.cloud)).rms_mm;
    }
  }
  json j = config_json(sc, c, st[0], repeats, seq.periods_px[0]);
  const json e = config_json(sc, c, st[1], repeats, seq.periods_px[0]);
  j["estimated_noise"] = {
      {"uncertainty_rms_um", e["uncertainty_rms_um"]},
      {"ratio_measured_over_uncertainty", e["ratio_measured_over_uncertainty"]}};
  j["plane_residual_rms_um"] = exp::round_to(plane_rms * 1e3, 4);
  j["status"] = status;
  return j;
}

}  // namespace

json run_noise_limit(const ExperimentOptions& o) {
  const Rig rig = o.quick ? exp::crop_camera(exp::paper_rig(), 96, 72)
                          : exp::crop_camera(exp::paper_rig(), 320, 240);
  const int repeats = o.quick ? 4 : 10;
  sim::PlaneParams pp;
  const Eigen::Matrix3d world_from_proj =
      rig.projector.device.dev_from_world.rotation().transpose();
  pp.normal = world_from_proj * Eigen::Vector3d(0.027, 0.055, 0.998).normalized();
  pp.size = {80.0, 60.0};
  const sim::Scene scene = sim::make_plane_scene(pp);
  sim::RenderSettings render;
  render.seed = o.seed;
  render.rays_per_pixel = 4;
  exp::SceneScanner sc(scene, rig, render, o.progress);

  json configs = json::object();
  int stream = 0;
  for (const NoiseConfig& c : noise_configs()) {
    const json j = run_config(sc, c, repeats, stream);
    stream += repeats;
    exp::log_line(o, c.name + ": measured " + j["measured_sigma_um"].dump() + " um, uncertainty " +
                         j["uncertainty_rms_um"].dump() + " um");
    configs[c.name] = j;
  }
  return {{"window_px", {rig.cameras[0].device.model.width, rig.cameras[0].device.model.height}},
          {"repeats", repeats},
          {"measured_noise", "pixel-wise std over repeats of the range along the camera ray"},
          {"goal",
           {{"ratio_measured_over_predicted_max", 1.1},
            {"ratio_measured_over_uncertainty_range", {0.8, 1.2}}}},
          {"noise", exp::noise_settings_json(rig, render)},
          {"configs", configs}};
}

}  // namespace inspect3d::cli
