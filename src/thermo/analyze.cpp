#include "inspect3d/thermo/analyze.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "analyze_detail.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d::thermo {
namespace {

detail::MethodMaps method_maps(const Thermogram& input, const Thermogram& t, const PptResult& ppt,
                               const AnalyzeParams& p) {
  switch (p.method) {
    case Method::Tsr:
      return detail::tsr_maps(run_tsr(input, p.tsr));  // TSR fits the temperature rise itself
    case Method::Pct:
      return detail::pct_maps(run_pct(t, p.pct));
    case Method::Ppt:
      break;
  }
  return detail::ppt_maps(ppt, p.max_bins_searched);
}

int chosen_map(const detail::MethodMaps& m, const AnalyzeParams& p, const std::string& where) {
  if (p.map_index < 0)
    return most_significant_map(m.candidates, p.background, m.first_candidate, m.max_noise) +
           m.first_index;
  const int last = m.first_index + static_cast<int>(m.candidates.size()) - 1;
  if (p.map_index < m.first_index || p.map_index > last)
    throw input_error(where, "map_index",
                      std::to_string(p.map_index) + " is not one of " +
                          std::to_string(m.first_index) + ".." + std::to_string(last));
  return p.map_index;
}

/// Sound pixels: the given area, or everything farther than gap_px from every detected flaw
/// and inside the margin.
ImageU8 sound_area(const Analysis& a, const AnalyzeParams& p) {
  if (!p.background.sound.empty()) return p.background.sound;
  cv::Mat flaws(a.contrast.height, a.contrast.width, CV_8U, cv::Scalar(0));
  for (const Flaw& f : a.segmentation.flaws)
    for (int y = 0; y < a.contrast.height; ++y)
      for (int x = 0; x < a.contrast.width; ++x)
        if (f.detected(x, y)) flaws.at<std::uint8_t>(y, x) = 255;
  const int k = 2 * p.sound_gap_px + 1;
  cv::dilate(flaws, flaws, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
  ImageU8 sound(a.contrast.width, a.contrast.height, 0);
  const int m = p.background.margin_px;
  for (int y = m; y < sound.height - m; ++y)
    for (int x = m; x < sound.width - m; ++x) sound(x, y) = flaws.at<std::uint8_t>(y, x) ? 0 : 255;
  return sound;
}

void estimate_depths(Analysis& a, const PptResult& ppt, const AnalyzeParams& p) {
  std::vector<ImageF> phase;
  const int bins = std::min(ppt.bins(), p.max_bins_searched + 2);
  for (int n = 0; n < bins; ++n) {
    phase.push_back(remove_background(ppt.phase_image(n), p.background));
    a.frequencies_hz.push_back(ppt.frequencies_hz[n]);
  }
  const ImageU8 sound = sound_area(a, p);
  for (const Flaw& f : a.segmentation.flaws) {
    FlawReport r;
    r.flaw = f;
    r.blind = blind_frequency(phase, a.frequencies_hz, f.mask, sound, p.blind);
    if (!r.blind.found) {
      r.depth_note = r.blind.reason;
    } else if (p.diffusivity_mm2_s > 0.0) {
      r.depth_mm = depth_from_blind_frequency_mm(r.blind.frequency_hz, p.diffusivity_mm2_s, p.c1);
      r.depth_note = "z = C1 sqrt(alpha / (pi f_b)), C1 = " + std::to_string(p.c1) +
                     " (published, not calibrated on simulation)";
      if (a.differentiated) r.depth_note += "; step heating analysed as dT/dt";
    } else {
      r.depth_note = "no diffusivity given";
    }
    a.flaws.push_back(std::move(r));
  }
}

}  // namespace

std::string to_string(Method m) {
  switch (m) {
    case Method::Tsr:
      return "tsr";
    case Method::Pct:
      return "pct";
    case Method::Ppt:
      break;
  }
  return "ppt";
}

Analysis analyze(const Thermogram& input, const AnalyzeParams& p) {
  Analysis a;
  a.method = p.method;
  a.differentiated = p.differentiate_step && input.excitation.kind == ExcitationKind::Step;
  const Thermogram derivative = a.differentiated ? time_derivative(input) : Thermogram{};
  const Thermogram& t = a.differentiated ? derivative : input;
  PptParams pp = p.ppt;
  if (pp.max_bins == 0) pp.max_bins = p.max_bins_searched + 2;
  const PptResult ppt = run_ppt(t, pp);
  detail::MethodMaps maps = method_maps(input, t, ppt, p);
  a.map_index = chosen_map(maps, p, t.source);
  const size_t chosen = static_cast<size_t>(a.map_index - maps.first_index);
  a.map_what = maps.candidate_what[chosen];
  a.contrast = remove_background(maps.candidates[chosen], p.background);
  a.noise_sigma = p.background.sound.same_size(a.contrast)
                      ? masked_stats(a.contrast.pixels.data(), p.background.sound).stddev
                      : robust_sigma(detail::inner(a.contrast, p.background.margin_px));
  SegmentParams sp = p.segment;
  if (sp.noise_sigma <= 0.0) sp.noise_sigma = a.noise_sigma;
  a.segmentation = segment_flaws(a.contrast, sp);
  a.images = std::move(maps.images);
  estimate_depths(a, ppt, p);
  return a;
}

}  // namespace inspect3d::thermo
