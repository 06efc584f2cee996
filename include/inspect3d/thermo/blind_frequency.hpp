#pragma once
// Depth from the blind frequency of PPT phase contrast.
//
// A flaw at depth z shows phase contrast at low frequencies only: the thermal wave of frequency
// f decays over the diffusion length mu = sqrt(alpha / (pi f)) (mu = sqrt(2 alpha / omega)), so
// above some "blind frequency" f_b the flaw is out of reach. The depth is
//     z = C1 * mu(f_b) = C1 * sqrt(alpha / (pi f_b)).
// C1: for phase, thermal-wave theory and experiments put the depth range between 1.5 mu and
// 2 mu; the default C1 = 1.82 is the value Ibarra-Castanedo and Maldague report for PPT phase
// from experiments on flat-bottom holes (X. Maldague, "Theory and Practice of Infrared
// Technology for Nondestructive Testing", Wiley 2001, ch. 10; C. Ibarra-Castanedo and X.
// Maldague, "Pulsed phase thermography reviewed", QIRT Journal 1(1), 2004). The references were
// not available here to check the figure; it is NOT yet calibrated on our own simulation (there
// is no thermal simulator in inspect3d yet), and it is defined for flash (pulse) excitation: for
// step heating it only ranks depths.
//
// f_b is measured on the flaw's mean phase contrast against the sound area, bin by bin: from
// the bin where the contrast is most significant (|contrast| / threshold largest), up through
// the bins where it keeps its sign and stays above the threshold; f_b is where it falls below
// (linear interpolation between the last bin above and the first below). Starting from the
// strongest bin rather than bin 1 skips the sign change that phase contrast curves have at low
// frequencies (Ibarra-Castanedo & Maldague 2004, fig. of phase contrast vs frequency); a flaw
// whose contrast is not significant at any bin has no f_b (status, not a guess).
#include <string>
#include <vector>

#include "inspect3d/core/image.hpp"
#include "inspect3d/thermo/ppt.hpp"

namespace inspect3d::thermo {

struct BlindFrequencyParams {
  /// Smallest phase contrast that counts as detected, rad: a floor for noise-free (simulated)
  /// data, well above the float rounding of the DFT (~1e-5 rad); measured data are bounded by
  /// noise_factor instead.
  double min_contrast_rad = 0.001;
  /// The contrast must also exceed this many standard deviations of the sound area's phase at
  /// that bin (spatial noise and non-uniform heating).
  double noise_factor = 2.0;
};

struct BlindFrequencyResult {
  bool found = false;
  std::string reason;                 ///< why not found
  double frequency_hz = 0.0;          ///< f_b (interpolated)
  int peak_bin = 0;                   ///< most significant bin
  int last_bin = 0;                   ///< last bin of the run above threshold
  std::vector<double> contrast_rad;   ///< mean phase contrast (flaw - sound) per bin
  std::vector<double> threshold_rad;  ///< detection threshold per bin
};

/// f_b of the flaw pixels `flaw` (> 0) against `sound` (> 0) on the phase maps of bins 0, 1, ...
/// (`phase_maps[n]` at `frequencies_hz[n]`; raw phase, or phase with a background removed).
[[nodiscard]] BlindFrequencyResult blind_frequency(const std::vector<ImageF>& phase_maps,
                                                   const std::vector<double>& frequencies_hz,
                                                   const ImageU8& flaw, const ImageU8& sound,
                                                   const BlindFrequencyParams& params = {});
/// The same on the raw phase of every bin of a PPT result.
[[nodiscard]] BlindFrequencyResult blind_frequency(const PptResult& ppt, const ImageU8& flaw,
                                                   const ImageU8& sound,
                                                   const BlindFrequencyParams& params = {});

/// Published C1 for phase (see the file comment).
inline constexpr double kBlindFrequencyC1 = 1.82;

/// z = c1 * sqrt(alpha / (pi f_b)), mm; alpha in mm^2/s, f_b in Hz (> 0).
[[nodiscard]] double depth_from_blind_frequency_mm(double frequency_hz, double diffusivity_mm2_s,
                                                   double c1 = kBlindFrequencyC1);

}  // namespace inspect3d::thermo
