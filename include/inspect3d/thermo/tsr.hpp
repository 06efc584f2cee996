#pragma once
// Thermographic signal reconstruction (TSR; S. M. Shepard, "Advances in pulsed thermography",
// Proc. SPIE 4360, 2001): per pixel, a polynomial of degree d in log time fitted to the log of
// the temperature rise,
//     ln dT(t) = sum_{j=0}^{d} a_j u^j,   u = (ln t - c) / s   (c, s centre and scale ln t),
// which denoises the history and gives its log-log derivatives analytically:
//     d ln dT / d ln t = (1/s) sum_j j a_j u^(j-1),  d2 ln dT / d(ln t)^2 = (1/s^2) sum j(j-1) ...
// A semi-infinite solid after a flash cools as t^(-1/2) (first derivative -0.5, second 0); a
// flaw or the back wall bends the curve away from that line earlier the shallower it is.
// t is measured from the start of the excitation; dT from the mean of the frames before it
// (flash), or from the first frame (no earlier frames, step heating).
#include <vector>

#include "inspect3d/core/image.hpp"
#include "inspect3d/thermo/thermogram.hpp"

namespace inspect3d::thermo {

struct TsrParams {
  int degree = 5;  ///< Shepard uses 5 to 7; higher follows the noise
  /// First fitted frame: -1 = the first frame after the excitation ends (flash) or after its
  /// start (step, none), i.e. the first with t - t_start > 0 that is not lit by the flash.
  int first_frame = -1;
  int threads = 0;  ///< oneTBB arena, 0 = default
};

struct TsrResult {
  int width = 0;
  int height = 0;
  int degree = 0;
  int first_frame = 0;
  std::vector<double> times_s;      ///< t - t_start of the fitted frames
  double log_time_centre = 0.0;     ///< c
  double log_time_scale = 1.0;      ///< s
  std::vector<double> baseline;     ///< dT reference per pixel (K)
  std::vector<float> coefficients;  ///< pixel-major: (degree + 1) per pixel, a_0 first
  int clamped_samples = 0;  ///< samples with dT <= 0 (noise), fitted as a tiny positive rise

  /// Reconstructed dT, first and second log-log derivative at time t (s since the start).
  [[nodiscard]] ImageF reconstructed(double t_s) const;
  [[nodiscard]] ImageF first_derivative(double t_s) const;
  [[nodiscard]] ImageF second_derivative(double t_s) const;
};

/// TSR of every pixel. InputError naming t.source and "tsr.*" when fewer than degree + 2 frames
/// remain after the excitation, the degree is outside 1..9, or no frame precedes (or is at) the
/// excitation start to measure the rise from.
[[nodiscard]] TsrResult run_tsr(const Thermogram& t, const TsrParams& params = {});

}  // namespace inspect3d::thermo
