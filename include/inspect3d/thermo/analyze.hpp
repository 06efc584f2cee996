#pragma once
// The thermogram analysis chain that `inspect3d thermo analyze` runs, as a library call:
//   (step heating: dT/dt)  ->  PPT | TSR | PCT  ->  maps  ->  the most significant map minus
//   its background  ->  flaws (detection + -6 dB sizing)  ->  per flaw: PPT blind frequency and
//   depth (when the diffusivity is given).
#include <limits>
#include <string>
#include <vector>

#include "inspect3d/thermo/blind_frequency.hpp"
#include "inspect3d/thermo/contrast.hpp"
#include "inspect3d/thermo/pct.hpp"
#include "inspect3d/thermo/ppt.hpp"
#include "inspect3d/thermo/segment.hpp"
#include "inspect3d/thermo/tsr.hpp"

namespace inspect3d::thermo {

enum class Method { Ppt, Tsr, Pct };
[[nodiscard]] std::string to_string(Method m);

struct AnalyzeParams {
  Method method = Method::Ppt;
  PptParams ppt;
  TsrParams tsr;
  PctParams pct;
  /// Step heating: analyse dT/dt, the flash response (thermogram.hpp, time_derivative).
  bool differentiate_step = true;
  /// Map that is segmented: PPT phase bin, TSR second-derivative time index (of
  /// kTsrTimes log-spaced times), PCT component. -1: the most significant one (largest
  /// smoothed |contrast| over its robust noise).
  int map_index = -1;
  int max_bins_searched = 64;  ///< PPT bins 1..this are candidates (and blind-frequency bins)
  BackgroundParams background{BackgroundKind::Polynomial, {}, 2, 0, 6};
  SegmentParams segment;
  BlindFrequencyParams blind;
  double diffusivity_mm2_s = 0.0;  ///< through-thickness alpha; 0: no depth estimate
  double c1 = kBlindFrequencyC1;
  /// Without a given sound area, the sound pixels for the blind frequency are those farther
  /// than this from every detected flaw (and inside the background margin).
  int sound_gap_px = 3;
};

inline constexpr int kTsrTimes = 16;

struct FlawReport {
  Flaw flaw;
  BlindFrequencyResult blind;  ///< PPT phase contrast of the flaw, every method
  double depth_mm = std::numeric_limits<double>::quiet_NaN();
  std::string depth_note;
};

struct NamedImage {
  std::string name;  ///< file stem, e.g. "phase_bin03"
  std::string what;  ///< e.g. "PPT phase (rad) at 0.0946 Hz"
  ImageF image;
};

struct Analysis {
  Method method = Method::Ppt;
  bool differentiated = false;  ///< dT/dt was analysed (step heating)
  int map_index = 0;            ///< the map segmented
  std::string map_what;
  ImageF contrast;           ///< that map minus its background
  double noise_sigma = 0.0;  ///< robust sigma of `contrast` inside the margin
  SegmentResult segmentation;
  std::vector<FlawReport> flaws;
  std::vector<NamedImage> images;      ///< the method's maps, for output
  std::vector<double> frequencies_hz;  ///< PPT bins used for the blind frequency
};

/// Runs the chain. Bad input (windows, degrees) -> InputError; no flaw -> empty `flaws` with
/// segmentation.reason.
[[nodiscard]] Analysis analyze(const Thermogram& t, const AnalyzeParams& params = {});

/// Index of the most significant map (see AnalyzeParams::map_index) after background removal,
/// among maps[first..] whose noise is at most `max_noise` (first of them when none is).
[[nodiscard]] int most_significant_map(const std::vector<ImageF>& maps,
                                       const BackgroundParams& background, int first = 0,
                                       double max_noise = std::numeric_limits<double>::infinity());

}  // namespace inspect3d::thermo
