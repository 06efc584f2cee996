// TSR against exact power laws, PCT against a separable two-component cube, segmentation
// against painted flaws.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "inspect3d/thermo/contrast.hpp"
#include "inspect3d/thermo/pct.hpp"
#include "inspect3d/thermo/segment.hpp"
#include "inspect3d/thermo/tsr.hpp"

using namespace inspect3d;
using namespace inspect3d::thermo;

namespace {

/// Flash at t = 0 (one pre-flash frame at -dt, baseline 295 K): dT = q / sqrt(t) for x < 4
/// (semi-infinite), dT = q * t^-0.5 * exp(0.3 (ln t)^2) elsewhere (a log-log parabola).
Thermogram flash_cube(int n, double dt) {
  Thermogram t;
  t.width = 8;
  t.height = 2;
  t.excitation = {ExcitationKind::Flash, 0.0, 0.0};
  for (int k = -1; k < n; ++k) t.times_s.push_back(k * dt);
  t.values.resize(t.frame_pixels() * t.times_s.size());
  for (int k = 0; k < t.frames(); ++k)
    for (int p = 0; p < 16; ++p) {
      const double s = t.times_s[k];
      const double lt = std::log(std::max(s, 1e-9));
      const double rise =
          s <= 0 ? 0.0
                 : (p % 8 < 4 ? 2.0 / std::sqrt(s) : 2.0 / std::sqrt(s) * std::exp(0.3 * lt * lt));
      t.frame(k)[p] = static_cast<float>(295.0 + rise);
    }
  return t;
}

}  // namespace

TEST(Tsr, RecoversTheLogLogSlopesOfExactSignals) {
  const Thermogram t = flash_cube(300, 0.02);
  TsrParams p;
  p.degree = 3;
  const TsrResult r = run_tsr(t, p);
  EXPECT_EQ(r.first_frame, 2);  // frame 1 is t = 0
  EXPECT_EQ(r.clamped_samples, 0);
  for (double ts : {0.05, 0.5, 5.0}) {
    const ImageF d1 = r.first_derivative(ts), d2 = r.second_derivative(ts),
                 rec = r.reconstructed(ts);
    // Both signals are polynomials of degree <= 2 in ln t: the fit is exact up to the float
    // rounding of 295 K + dT (~3e-5 K relative 1e-5 in ln dT) propagated through the fit.
    EXPECT_NEAR(d1(0, 0), -0.5, 2e-3);
    EXPECT_NEAR(d2(0, 1), 0.0, 5e-3);
    const double lt = std::log(ts);
    EXPECT_NEAR(d1(5, 0), -0.5 + 0.6 * lt, 2e-3);
    EXPECT_NEAR(d2(5, 1), 0.6, 5e-3);
    EXPECT_NEAR(rec(0, 0), 2.0 / std::sqrt(ts), 1e-3 * 2.0 / std::sqrt(ts));
  }
}

TEST(Pct, SeparatesTwoSeparableComponents) {
  // Cube = 300 + g(t) a(x) + h(t) b(x), with a, b orthogonal patterns and g, h orthogonal
  // histories: PCT must return a and b (up to standardisation) as its two strongest EOFs.
  Thermogram t;
  t.width = 16;
  t.height = 8;
  const int n = 64;
  for (int k = 0; k < n; ++k) t.times_s.push_back(0.1 * k);
  t.values.resize(t.frame_pixels() * n);
  std::vector<double> a(128), b(128);
  for (int p = 0; p < 128; ++p) {
    a[p] = (p % 16) < 8 ? 1.0 : -1.0;
    b[p] = (p / 16) < 4 ? 0.5 : -0.5;
  }
  for (int k = 0; k < n; ++k)
    for (int p = 0; p < 128; ++p)
      t.frame(k)[p] = static_cast<float>(300.0 + std::sin(2 * M_PI * k / n) * (3 + a[p]) +
                                         std::cos(2 * M_PI * 3 * k / n) * b[p]);
  const PctResult r = run_pct(t, {2, 0});
  ASSERT_EQ(r.eofs.size(), 2u);
  EXPECT_GT(r.explained[0], r.explained[1]);
  EXPECT_NEAR(r.explained[0] + r.explained[1], 1.0, 1e-4);  // rank 2 exactly
  // Standardised histories differ only through a(x) (amplitude of the sine) and b(x): the
  // second EOF is constant on the four blocks of (a, b); check its values are sign-consistent
  // with the b pattern inside each a half.
  const ImageF& e1 = r.eofs[1];
  for (int x : {2, 12}) EXPECT_LT(e1(x, 1) * e1(x, 6), 0.0f) << x;
}

TEST(Segment, FindsPaintedFlawsWithBoundsAreaAndCentroid) {
  ImageF map(40, 30, 0.0f);
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.01f);
  for (float& v : map.pixels) v = noise(rng);
  for (int y = 5; y < 10; ++y)
    for (int x = 4; x < 12; ++x) map(x, y) += 0.2f;  // 8 x 5 = 40 px, +20 sigma
  for (int y = 20; y < 26; ++y)
    for (int x = 30; x < 33; ++x) map(x, y) -= 0.3f;  // 3 x 6 = 18 px
  const SegmentResult r = segment_flaws(map);
  ASSERT_EQ(r.flaws.size(), 2u) << r.reason;
  const Flaw& big = r.flaws[0];  // 40 * 0.2 = 8 beats 18 * 0.3 = 5.4
  EXPECT_EQ(big.area_px, 40);
  EXPECT_EQ(big.x_min, 4);
  EXPECT_EQ(big.y_max, 9);
  EXPECT_NEAR(big.centroid_x, 7.5, 1e-9);
  EXPECT_NEAR(big.centroid_y, 7.0, 1e-9);
  EXPECT_NEAR(big.mean_contrast, 0.2, 0.01);
  EXPECT_LT(r.flaws[1].mean_contrast, -0.25);
  EXPECT_NEAR(r.threshold, 0.04, 0.01);  // 4 robust sigma of 0.01
  ImageU8 truth = mask_from_rects(40, 30, {{4, 5, 8, 5}});
  EXPECT_DOUBLE_EQ(mask_iou(big.mask, truth), 1.0);
  SegmentParams pos;
  pos.polarity = Polarity::Positive;
  EXPECT_EQ(segment_flaws(map, pos).flaws.size(), 1u);
}

TEST(Segment, MinusSixDecibelSizingOfAGaussianBlob) {
  // c = exp(-r^2 / (2 s^2)), s = 4 px: the half-peak contour has radius s sqrt(2 ln 2) = 4.71 px,
  // area pi r^2 = 69.7 px. The peak is the largest 3 x 3 mean (0.959 here), so the cut sits a
  // little lower (0.48) and the area is a little larger (73.8 px): within 15 %.
  ImageF map(41, 41, 0.0f);
  for (int y = 0; y < 41; ++y)
    for (int x = 0; x < 41; ++x)
      map(x, y) = static_cast<float>(std::exp(-((x - 20) * (x - 20) + (y - 20) * (y - 20)) / 32.0));
  SegmentParams p;
  p.threshold = 0.01;  // detection far out in the tail; sizing must not depend on it
  const SegmentResult r = segment_flaws(map, p);
  ASSERT_EQ(r.flaws.size(), 1u);
  EXPECT_NEAR(r.flaws[0].area_px, 69.7, 0.15 * 69.7);
  EXPECT_GT(r.flaws[0].detected.pixels.size(), 0u);
  EXPECT_NEAR(r.flaws[0].centroid_x, 20.0, 1e-9);
  SegmentParams whole = p;
  whole.size_fraction = 0.0;  // no sizing: the detected component, much larger
  EXPECT_GT(segment_flaws(map, whole).flaws[0].area_px, 4 * 69.7);
}
