#include "inspect3d/thermo/blind_frequency.hpp"

#include <cassert>
#include <cmath>

#include "inspect3d/thermo/contrast.hpp"

namespace inspect3d::thermo {
namespace {

/// Where contrast - threshold crosses 0 between bin n (above) and n + 1 (below).
double interpolated_end(const BlindFrequencyResult& r, const std::vector<double>& f, int n,
                        double sign) {
  if (n + 1 >= static_cast<int>(f.size())) return f[n];
  const double above = sign * r.contrast_rad[n] - r.threshold_rad[n];
  const double below = sign * r.contrast_rad[n + 1] - r.threshold_rad[n + 1];
  return f[n] + (f[n + 1] - f[n]) * above / (above - below);
}

}  // namespace

BlindFrequencyResult blind_frequency(const std::vector<ImageF>& phase_maps,
                                     const std::vector<double>& frequencies_hz, const ImageU8& flaw,
                                     const ImageU8& sound, const BlindFrequencyParams& params) {
  assert(phase_maps.size() == frequencies_hz.size());
  BlindFrequencyResult r;
  int best = 0;
  double best_significance = 1.0;
  for (size_t n = 0; n < phase_maps.size(); ++n) {
    const MaskedStats f = masked_stats(phase_maps[n].pixels.data(), flaw);
    const MaskedStats s = masked_stats(phase_maps[n].pixels.data(), sound);
    r.contrast_rad.push_back(f.count > 0 && s.count > 0 ? f.mean - s.mean : 0.0);
    r.threshold_rad.push_back(std::max(params.min_contrast_rad, params.noise_factor * s.stddev));
    const double significance = std::abs(r.contrast_rad[n]) / r.threshold_rad[n];
    if (n > 0 && significance > best_significance)
      best = static_cast<int>(n), best_significance = significance;
  }
  if (best == 0) {
    r.reason =
        "no bin with phase contrast above the threshold: not a flaw, or deeper than the "
        "lowest frequency (" +
        std::to_string(frequencies_hz.size() > 1 ? frequencies_hz[1] : 0.0) + " Hz) reaches";
    return r;
  }
  const double sign = r.contrast_rad[best] > 0.0 ? 1.0 : -1.0;
  int n = best;
  while (n + 1 < static_cast<int>(phase_maps.size()) &&
         sign * r.contrast_rad[n + 1] > r.threshold_rad[n + 1])
    ++n;
  r.found = true;
  r.peak_bin = best;
  r.last_bin = n;
  r.frequency_hz = interpolated_end(r, frequencies_hz, n, sign);
  return r;
}

BlindFrequencyResult blind_frequency(const PptResult& ppt, const ImageU8& flaw,
                                     const ImageU8& sound, const BlindFrequencyParams& params) {
  assert(flaw.same_size(ppt.width, ppt.height) && sound.same_size(ppt.width, ppt.height));
  std::vector<ImageF> maps;
  for (int n = 0; n < ppt.bins(); ++n) maps.push_back(ppt.phase_image(n));
  return blind_frequency(maps, ppt.frequencies_hz, flaw, sound, params);
}

double depth_from_blind_frequency_mm(double frequency_hz, double diffusivity_mm2_s, double c1) {
  assert(frequency_hz > 0.0 && diffusivity_mm2_s > 0.0);
  return c1 * std::sqrt(diffusivity_mm2_s / (M_PI * frequency_hz));
}

}  // namespace inspect3d::thermo
