// spu: stereo phase unwrapping with and without the adaptive depth constraint (Qian2021
// section 2.1) on the SPU rig (sl::spu_rig(): four 640x480 cameras, 912x1140 projector,
// 48-period 3-step fringes). Parts: the Stanford bunny scaled to 50 mm (shared data mesh) and the
// end cover, rendered with shot + read noise and defocus. Per part and ADC setting:
//   correct_order_fraction   unwrapped cam0 pixels whose absolute up is within p/2 of the truth
//                            (|up - up_true| < p / 2: the fringe order is right; comparing
//                            absolute coordinates avoids miscounting pixels that sit on a period
//                            boundary, where floor(up_true / p) flips under noise)
//   unwrapped_fraction       unwrapped / cam0 pixels with a valid wrapped phase and ground truth
//   correct_of_valid_fraction  correct / the same denominator
//   accuracy                 distance of the cam0-projector triangulated points (correct order
//                            only) to the ground-truth XYZ, um: mean |e|, RMS, median, max
// The paper reports a single-scan accuracy of 45 um for its (real) quad-camera system.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "exp_common.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect3d/sl/stereo_unwrap.hpp"

namespace inspect3d::cli {

namespace {

using nlohmann::json;

/// Renders every camera and decodes its wrapped phase.
struct RenderedPart {
  std::vector<sl::WrappedPhase> phases;
  sim::GroundTruthImages truth;  ///< cam0
};

RenderedPart render_part(const sim::Scene& scene, const Rig& rig, const SequenceSpec& seq,
                         const sim::RenderSettings& render) {
  const sim::RenderResult rr = sim::render_capture(scene, rig, make_frames(seq), render);
  RenderedPart out;
  for (size_t c = 0; c < rr.cameras.size(); ++c) {
    const std::vector<ImageF> frames = to_float_frames(rr.cameras[c].frames);
    sl::DecodeParams dp = sl::DecodeParams::for_bit_depth(rr.cameras[c].bits);
    dp.sensor = rig.cameras[c].sensor;
    out.phases.push_back(sl::decode_wrapped_phase(frames, seq, dp));
  }
  out.truth = rr.cameras[0].ground_truth;
  return out;
}

/// Order and accuracy figures of one unwrapping against cam0's ground truth.
json evaluate(const sl::StereoUnwrapResult& r, const RenderedPart& part, const Rig& rig,
              double period_px) {
  const sl::TriangulationResult tri =
      sl::triangulate(r.map, rig.cameras[0].device, rig.projector.device, {});
  size_t considered = 0, unwrapped = 0, correct = 0;
  std::vector<double> err, err_all;
  const sim::GroundTruthImages& gt = part.truth;
  for (size_t i = 0; i < r.map.valid.pixels.size(); ++i) {
    const double up_true = gt.proj_uv[2 * i];
    if (!part.phases[0].valid.pixels[i] || !std::isfinite(up_true) || gt.mask.pixels[i] != 255)
      continue;
    ++considered;
    if (!r.map.valid.pixels[i]) continue;
    ++unwrapped;
    const bool ok = std::abs(r.map.up.pixels[i] - up_true) < 0.5 * period_px;
    correct += ok;
    if (!tri.cloud.is_valid(i)) continue;
    const Eigen::Vector3d p = tri.cloud.positions[i].cast<double>();
    const Eigen::Vector3d q(gt.xyz[3 * i], gt.xyz[3 * i + 1], gt.xyz[3 * i + 2]);
    err_all.push_back((p - q).norm());
    if (ok) err.push_back((p - q).norm());
  }
  auto frac = [](size_t a, size_t b) { return b ? exp::round_to(double(a) / b, 6) : 0.0; };
  json passes = json::array();
  for (const auto& s : r.passes)
    passes.push_back({{"unwrapped", s.unwrapped},
                      {"no_candidate", s.no_candidate},
                      {"ambiguous", s.ambiguous},
                      {"mean_candidates", exp::round_to(s.mean_candidates, 3)}});
  return {{"pixels_considered", considered},
          {"pixels_unwrapped", unwrapped},
          {"pixels_correct_order", correct},
          {"pixels_wrong_order", unwrapped - correct},
          {"correct_order_fraction", frac(correct, unwrapped)},
          {"unwrapped_fraction", frac(unwrapped, considered)},
          {"correct_of_valid_fraction", frac(correct, considered)},
          {"accuracy_correct_order", exp::summary_json(exp::summarize(err), "_um", 1e3)},
          {"accuracy_all_unwrapped", exp::summary_json(exp::summarize(err_all), "_um", 1e3)},
          {"passes", passes},
          {"status", r.status}};
}

struct PartCase {
  std::string name;
  sim::Scene scene;
};

json run_part(const PartCase& pc, const Rig& rig, const SequenceSpec& seq,
              const sim::RenderSettings& render, const ExperimentOptions& o) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const RenderedPart part = render_part(pc.scene, rig, seq, render);
  const auto t1 = clock::now();
  json out = {{"render_s", exp::round_to(std::chrono::duration<double>(t1 - t0).count(), 3)}};
  for (bool adc : {true, false}) {
    sl::StereoUnwrapParams p = sl::spu_unwrap_params();
    p.adc.enabled = adc;
    const auto t2 = clock::now();
    const sl::StereoUnwrapResult r = sl::stereo_unwrap(part.phases, rig, p);
    const double secs = std::chrono::duration<double>(clock::now() - t2).count();
    json e = evaluate(r, part, rig, seq.periods_px[0]);
    e["unwrap_s"] = exp::round_to(secs, 3);
    std::ostringstream line;
    line << pc.name << (adc ? "  ADC on : " : "  ADC off: ") << "correct order "
         << 100.0 * e["correct_order_fraction"].get<double>() << " %, unwrapped "
         << 100.0 * e["unwrapped_fraction"].get<double>() << " %, mean |e| "
         << e["accuracy_correct_order"].value("mean_abs_um", 0.0) << " um, RMS "
         << e["accuracy_correct_order"].value("rms_um", 0.0) << " um (" << secs << " s)";
    exp::log_line(o, line.str());
    out[adc ? "adc_on" : "adc_off"] = std::move(e);
  }
  return out;
}

}  // namespace

json run_spu(const ExperimentOptions& o) {
  const Rig rig = sl::spu_rig();
  const SequenceSpec seq = sl::spu_sequence();
  sim::RenderSettings render;
  render.seed = o.seed;
  render.rays_per_pixel = o.quick ? 1 : 4;
  const std::string bunny_path =
      data_file(o.data, "meshes/stanford-bunny.obj", "experiment spu").string();
  std::vector<PartCase> parts;
  parts.push_back(
      {"bunny", sim::build_named_scene("bunny", {{"path", bunny_path}, {"size", 50.0}})});
  if (!o.quick) parts.push_back({"end_cover", sim::build_named_scene("end_cover")});
  json res = json::object();
  for (const PartCase& pc : parts) res[pc.name] = run_part(pc, rig, seq, render, o);
  const sl::StereoUnwrapParams p = sl::spu_unwrap_params();
  return {{"rig",
           {{"cameras", rig.cameras.size()},
            {"camera_px", {640, 480}},
            {"projector_px", {912, 1140}},
            {"period_px", seq.periods_px[0]},
            {"steps", seq.steps},
            {"working_distance_mm", 250.0},
            {"depth_range_mm", {p.z_min_mm, p.z_max_mm}}}},
          {"params",
           {{"phase_tolerance_rad", p.phase_tolerance_rad},
            {"min_agreeing_cameras", p.min_agreeing_cameras},
            {"ambiguity_ratio", p.ambiguity_ratio},
            {"adc_block_px", p.adc.block_px},
            {"adc_neighbour_blocks", p.adc.neighbour_blocks},
            {"adc_margin_mm", p.adc.margin_mm},
            {"adc_passes", p.adc.passes}}},
          {"noise", exp::noise_settings_json(rig, render)},
          {"parts", res},
          {"paper",
           {{"reference", "Qian2021 section 3 (real quad-camera scanner)"},
            {"single_scan_accuracy_um", 45.0}}}};
}

}  // namespace inspect3d::cli
