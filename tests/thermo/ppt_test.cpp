// PPT against analytic spectra and a brute-force DFT; blind frequency and depth.
#include "inspect3d/thermo/ppt.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "../../src/thermo/fast_atan2.hpp"
#include "inspect3d/thermo/blind_frequency.hpp"
#include "inspect3d/thermo/contrast.hpp"

using namespace inspect3d;
using namespace inspect3d::thermo;

namespace {

/// n frames at fs, every pixel (x, y) = offset + amp * cos(2 pi f k dt + phase0 + 0.1 x).
Thermogram cosine(int w, int h, int n, double fs, double f, double amp, double phase0) {
  Thermogram t;
  t.width = w;
  t.height = h;
  for (int k = 0; k < n; ++k) t.times_s.push_back(k / fs);
  t.values.resize(t.frame_pixels() * n);
  for (int k = 0; k < n; ++k)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        t.frame(k)[y * w + x] =
            static_cast<float>(300.0 + amp * std::cos(2 * M_PI * f * k / fs + phase0 + 0.1 * x));
  return t;
}

}  // namespace

TEST(Ppt, CosineAtBinMHasItsAmplitudePhaseAndFrequency) {
  const int n = 200;
  const double fs = 20.0, f = 7 * fs / n;  // bin 7 at 0.7 Hz (not 0.35: bins are fs / N apart)
  const Thermogram t = cosine(70, 3, n, fs, f, 2.0, 0.4);  // 210 px: several blocks
  const PptResult r = run_ppt(t);
  ASSERT_EQ(r.bins(), n / 2 + 1);
  EXPECT_DOUBLE_EQ(r.frequencies_hz[7], 0.7);
  EXPECT_DOUBLE_EQ(r.frequencies_hz.back(), fs / 2);  // Nyquist
  const double dt = 1 / fs;
  for (int x : {0, 13, 69}) {
    const size_t p = 2 * 70 + x;
    int best = 1;
    for (int b = 1; b < r.bins(); ++b)
      if (r.amplitude[b * r.pixels() + p] > r.amplitude[best * r.pixels() + p]) best = b;
    EXPECT_EQ(best, 7);
    // |F_7| = dt * amp * N / 2; float series of ~300 K: relative error ~1e-6.
    EXPECT_NEAR(r.amplitude[7 * r.pixels() + p], dt * 2.0 * n / 2, 1e-4);
    const double expected = std::remainder(0.4 + 0.1 * x, 2 * M_PI);
    EXPECT_NEAR(std::remainder(r.phase[7 * r.pixels() + p] - expected, 2 * M_PI), 0.0, 1e-5);
    EXPECT_NEAR(r.amplitude[p], dt * n * 300.0, 1e-3);  // DC: dt * N * mean
    EXPECT_LT(r.amplitude[8 * r.pixels() + p], 1e-4);   // no leakage for a whole-bin tone
  }
}

TEST(Ppt, MatchesBruteForceDftOnNoise) {
  const int n = 37;  // prime: not a radix-2 path
  Thermogram t;
  t.width = 5;
  t.height = 2;
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(310.0f, 1.5f);
  for (int k = 0; k < n; ++k) t.times_s.push_back(0.1 + 0.04 * k);
  for (int i = 0; i < 10 * n; ++i) t.values.push_back(noise(rng));
  const PptResult r = run_ppt(t);
  for (size_t p = 0; p < 10; ++p)
    for (int b = 0; b < r.bins(); ++b) {
      std::complex<double> sum = 0;
      for (int k = 0; k < n; ++k)
        sum += static_cast<double>(t.frame(k)[p]) * std::polar(1.0, -2 * M_PI * b * k / n);
      sum *= 0.04;
      // Float DFT of values with mean removed: errors ~1e-6 of sum |x - mean| * dt.
      EXPECT_NEAR(r.amplitude[b * 10 + p], std::abs(sum), 2e-4) << b;
      if (b > 0 && std::abs(sum) > 0.05) {
        EXPECT_NEAR(std::remainder(r.phase[b * 10 + p] - std::arg(sum), 2 * M_PI), 0.0, 1e-3);
      }
    }
}

TEST(Ppt, FlashWindowStartsAfterTheFlash) {
  Thermogram t = cosine(2, 2, 50, 10.0, 1.0, 1.0, 0.0);
  t.excitation = {ExcitationKind::Flash, 0.1, 0.15};  // lit until 0.25 s: frames 0..2
  const PptResult r = run_ppt(t);
  EXPECT_EQ(r.first_frame, 3);
  EXPECT_EQ(r.frame_count, 47);
  EXPECT_NEAR(r.frequencies_hz[1], 10.0 / 47, 1e-12);
}

TEST(BlindFrequency, FindsWhereAnInjectedPhaseContrastEnds) {
  // Synthetic PPT result: the flaw's phase is offset by c_n = -0.1 * max(0, 1 - n / 6) rad at
  // bin n >= 2, which crosses the 0.02 rad threshold at n = 4.8: f_b = 4.8 * df; bin 1 has a
  // small opposite lobe (+0.03 rad, above threshold) as measured curves do, which must not end
  // the run.
  PptResult ppt;
  ppt.width = 10;
  ppt.height = 10;
  const int bins = 20;
  const double df = 0.05;
  for (int n = 0; n < bins; ++n) ppt.frequencies_hz.push_back(n * df);
  ppt.phase.assign(100 * bins, 0.0f);
  ppt.amplitude.assign(100 * bins, 1.0f);
  const ImageU8 flaw = mask_from_rects(10, 10, {{3, 3, 4, 4}});
  const ImageU8 sound = mask_from_rects(10, 10, {{0, 0, 10, 2}});
  for (int n = 0; n < bins; ++n)
    for (size_t p = 0; p < 100; ++p)
      if (flaw.pixels[p])
        ppt.phase[n * 100 + p] =
            static_cast<float>(n == 1 ? 0.03 : -0.1 * std::max(0.0, 1.0 - n / 6.0));
  BlindFrequencyParams bp;
  bp.min_contrast_rad = 0.02;
  const BlindFrequencyResult r = blind_frequency(ppt, flaw, sound, bp);
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_EQ(r.peak_bin, 2);
  EXPECT_EQ(r.last_bin, 4);
  EXPECT_NEAR(r.frequency_hz, 4.8 * df, 1e-6);  // exact for a linear contrast
  // z = 1.82 sqrt(alpha / (pi f_b)): alpha 0.11 mm^2/s (PMMA), f_b 0.24 Hz -> 0.6952 mm.
  EXPECT_NEAR(depth_from_blind_frequency_mm(0.24, 0.11), 1.82 * std::sqrt(0.11 / (M_PI * 0.24)),
              1e-12);
  EXPECT_NEAR(depth_from_blind_frequency_mm(0.24, 0.11), 0.6952, 1e-4);
}

TEST(BlindFrequency, NoContrastIsAStatusNotAThrow) {
  PptResult ppt;
  ppt.width = 4;
  ppt.height = 4;
  ppt.frequencies_hz = {0.0, 0.1, 0.2};
  ppt.phase.assign(48, 0.3f);
  ppt.amplitude.assign(48, 1.0f);
  const BlindFrequencyResult r = blind_frequency(ppt, mask_from_rects(4, 4, {{0, 0, 2, 2}}),
                                                 mask_from_rects(4, 4, {{2, 2, 2, 2}}));
  EXPECT_FALSE(r.found);
  EXPECT_FALSE(r.reason.empty());
}

TEST(FastAtan2, MatchesStdAtan2) {
  // 1e6 random points over 12 decades of magnitude plus the axes and zeros. Cephes' atanf is
  // good to ~1 float ulp of the reduced argument; with the octant reductions the error stays
  // below 4e-7 rad (measured 2.4e-7), far below the phase noise of any thermogram.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::uniform_real_distribution<float> decade(-6.0f, 6.0f);
  double worst = 0.0;
  for (int i = 0; i < 1000000; ++i) {
    const float y = unit(rng) * std::pow(10.0f, decade(rng));
    const float x = unit(rng) * std::pow(10.0f, decade(rng));
    worst = std::max(worst, std::abs(static_cast<double>(detail::fast_atan2(y, x)) -
                                     std::atan2(static_cast<double>(y), static_cast<double>(x))));
  }
  EXPECT_LT(worst, 4e-7);
  for (float y : {0.0f, -0.0f, 1.0f, -1.0f})
    for (float x : {0.0f, -0.0f, 2.0f, -2.0f})
      EXPECT_NEAR(detail::fast_atan2(y, x), std::atan2(y, x), 4e-7) << y << " " << x;
}

TEST(FastAtan2, VectorPolarMatchesScalar) {
  // 103 pairs (not a multiple of any SIMD width) incl. zeros, axes and signed zeros.
  std::mt19937 rng(9);
  std::normal_distribution<float> g(0.0f, 10.0f);
  std::vector<float> pairs;
  for (int i = 0; i < 95; ++i) pairs.push_back(g(rng)), pairs.push_back(g(rng));
  for (float v : {0.0f, -0.0f, 3.0f, -3.0f}) pairs.push_back(v), pairs.push_back(0.0f);
  for (float v : {-0.0f, 2.0f, -2.0f, 0.0f}) pairs.push_back(0.0f), pairs.push_back(v);
  const int n = static_cast<int>(pairs.size() / 2);
  std::vector<float> amplitude(n), phase(n);
  detail::polar_interleaved(pairs.data(), amplitude.data(), phase.data(), n, 0.5f);
  for (int i = 0; i < n; ++i) {
    const float re = pairs[2 * i], im = pairs[2 * i + 1];
    EXPECT_NEAR(amplitude[i], 0.5 * std::hypot(re, im), 1e-6 * (1 + std::hypot(re, im)));
    EXPECT_NEAR(phase[i], std::atan2(im, re), 4e-7) << re << " " << im;
  }
}
