// gray_phase sequence variants against the synthetic capture's known projector coordinates
// (tests/sl/synthetic_capture.hpp): Gray bits without complements or references (thresholded at
// the phase mean), a Gray edge offset (edges anywhere relative to the phase wrap) and the
// complementary Gray code (Zhang2012) with its two-order rule.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "inspect3d/core/pattern.hpp"
#include "inspect3d/sl/decode.hpp"
#include "synthetic_capture.hpp"

namespace inspect3d {
namespace {

using test::Synthetic;

struct Errors {
  size_t valid = 0, order = 0;
  double sum_sq = 0;  ///< over pixels without an order error
  [[nodiscard]] double order_fraction() const { return valid ? double(order) / valid : 1.0; }
  [[nodiscard]] double rms() const {
    return valid > order ? std::sqrt(sum_sq / double(valid - order)) : 0.0;
  }
};

/// Errors of a map against the synthetic truth; an error of more than half a period is a wrong
/// fringe order.
Errors errors_of(const sl::ProjectorMap& m, const Synthetic& s, double period) {
  Errors e;
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      if (!m.valid(x, y)) continue;
      ++e.valid;
      const double err = m.up(x, y) - s.up(x, y);
      if (std::abs(err) > period / 2)
        ++e.order;
      else
        e.sum_sq += err * err;
    }
  return e;
}

/// Frames of `spec` evaluated at the camera pixels' continuous projector coordinates, with no
/// projector pixel grid: sinusoids exact, Gray frames of offset 0 perfectly sharp steps at
/// u = c p (on the phase wrap, not at the pixel border c p - 0.5), shifted by s.gray_shift_px.
std::vector<ImageF> synthesize_sharp(const SequenceSpec& spec, const Synthetic& s) {
  std::mt19937 rng(s.seed);
  std::normal_distribution<float> noise(0.0f, static_cast<float>(s.noise_dn));
  std::vector<ImageF> out;
  for (const FrameSpec& f : make_frames(spec)) {
    const double shift = f.kind == FrameSpec::Kind::GrayBit ? s.gray_shift_px : 0.0;
    ImageF cam(s.width, s.height);
    for (int y = 0; y < s.height; ++y)
      for (int x = 0; x < s.width; ++x) {
        const double v = f.value(s.up(x, y) + shift);
        cam(x, y) = static_cast<float>(s.offset + s.gain * v + (s.noise_dn > 0 ? noise(rng) : 0));
      }
    out.push_back(std::move(cam));
  }
  return out;
}

SequenceSpec gray_phase(double period) {
  SequenceSpec spec = test::spec_for("gray_phase");
  spec.periods_px = {period};
  return spec;
}

Errors decode_errors(const SequenceSpec& spec, const Synthetic& s) {
  return errors_of(sl::decode(test::synthesize(spec, s), spec), s, spec.periods_px[0]);
}

TEST(GrayPhaseVariants, NoComplementsNoReferencesThresholdsAtThePhaseMean) {
  // The phase frames' mean is (white + black) / 2 of a sinusoid, the same threshold the
  // references give: noise-free, every pixel decodes to the bilinear-distortion level (~1e-3 px
  // for a 16 px fringe), and a noisy blurred capture has no order error either.
  SequenceSpec spec = gray_phase(16.0);
  spec.complements = false;
  spec.references = false;
  Synthetic s;
  const Errors exact = decode_errors(spec, s);
  EXPECT_EQ(exact.valid, static_cast<size_t>(s.width * s.height));
  EXPECT_EQ(exact.order, 0u);
  EXPECT_LT(exact.rms(), 0.01);
  s.noise_dn = 2.0;
  s.blur_px = 1.2;
  s.projector_bits = 8;
  const Errors noisy = decode_errors(spec, s);
  EXPECT_GT(noisy.valid, 0.95 * s.width * s.height);
  EXPECT_EQ(noisy.order, 0u);
}

TEST(GrayPhaseVariants, GrayEdgeOffsetIsDecodedWhereverTheEdgesSit) {
  // Edges on the wrap (0.5), a quarter period after it (4.5), before it (-0.3, -8): noise-free
  // decoding is exact everywhere; with noise and blur no pixel takes a wrong order.
  for (double offset : {0.5, 4.5, -0.3, -8.0, 8.0}) {
    SequenceSpec spec = gray_phase(16.0);
    spec.gray_offset_px = offset;
    Synthetic s;
    const Errors exact = decode_errors(spec, s);
    EXPECT_EQ(exact.valid, static_cast<size_t>(s.width * s.height)) << offset;
    EXPECT_EQ(exact.order, 0u) << offset;
    EXPECT_LT(exact.rms(), 0.01) << offset;
    s.noise_dn = 2.0;
    s.blur_px = 1.2;
    const Errors noisy = decode_errors(spec, s);
    EXPECT_GT(noisy.valid, 0.95 * s.width * s.height) << offset;
    EXPECT_EQ(noisy.order, 0u) << offset;
  }
}

TEST(GrayPhaseVariants, SharpEdgesOnTheWrapNeedTheOffsetInTheDecoder) {
  // Sharp Gray edges exactly on the phase wrap (u = c p, synthesize_sharp). Decoded as if they sat
  // at c p - 0.5 (the only layout before gray_offset_px), the half pixel before each wrap reads
  // the previous word with a strong bit, no weak bit triggers the order correction, and those
  // pixels jump by a period: 0.5 / 16 = 3.1 % of them. Told the edges' place (offset 0.5), the
  // decoder errs only where noise moves the phase across the wrap (sigma_u ~ 0.01 px here).
  SequenceSpec assumed = gray_phase(16.0);
  Synthetic s;
  s.noise_dn = 0.5;
  const std::vector<ImageF> frames = synthesize_sharp(assumed, s);
  SequenceSpec told = assumed;
  told.gray_offset_px = 0.5;
  const Errors before = errors_of(sl::decode(frames, assumed), s, 16.0);
  const Errors after = errors_of(sl::decode(frames, told), s, 16.0);
  std::printf(
      "edges on the wrap: decoded with offset 0: wrong period %.3f %% of %zu; with 0.5: "
      "%.3f %% of %zu\n",
      100 * before.order_fraction(), before.valid, 100 * after.order_fraction(), after.valid);
  EXPECT_NEAR(before.order_fraction(), 0.5 / 16, 0.005);  // the test can fail: errors exist
  EXPECT_LT(after.order_fraction(), 0.002);
  EXPECT_GT(after.valid, 0.99 * s.width * s.height);
}

/// Same capture decoded with the complementary Gray code and with the plain code + weak-bit
/// correction (the extra frames dropped): the frames are identical, only the rule differs.
struct Compared {
  Errors cgc, plain;
};

/// `sharp`: frames of offset 0 from synthesize_sharp (edges on the wrap), decoded with `offset`.
Compared compare_rules(double offset, const Synthetic& s, bool sharp = false) {
  SequenceSpec spec = gray_phase(16.0);
  spec.complementary_gray = true;
  if (!sharp) spec.gray_offset_px = offset;
  const std::vector<ImageF> frames = sharp ? synthesize_sharp(spec, s) : test::synthesize(spec, s);
  spec.gray_offset_px = offset;
  const std::vector<FrameSpec> specs = make_frames(spec);
  std::vector<ImageF> plain_frames;
  for (size_t i = 0; i < frames.size(); ++i)
    if (specs[i].role.find("cgc") == std::string::npos) plain_frames.push_back(frames[i]);
  SequenceSpec plain = spec;
  plain.complementary_gray = false;
  return {errors_of(sl::decode(frames, spec), s, 16.0),
          errors_of(sl::decode(plain_frames, plain), s, 16.0)};
}

TEST(GrayPhaseVariants, ComplementaryGrayCodeIsExactNoiseFree) {
  for (double offset : {0.0, 0.5, -4.0}) {
    const Compared c = compare_rules(offset, Synthetic{});
    EXPECT_EQ(c.cgc.valid, 320u * 240u) << offset;
    EXPECT_EQ(c.cgc.order, 0u) << offset;
    EXPECT_LT(c.cgc.rms(), 0.01) << offset;
  }
}

TEST(GrayPhaseVariants, ComplementaryGrayCodeNeedsNoWeakBit) {
  // Sharp Gray frames (offset 0: steps on the wrap, told as such) displaced by 0.3 projector px
  // against the fringes (misregistration): next to every edge a 0.3 px band reads the
  // neighbouring word with a strong bit, which the weak-bit correction cannot see (~0.3 / 16 =
  // 1.9 % of the pixels); the two-order rule never uses a word near its own edges.
  Synthetic s;
  s.gray_shift_px = 0.3;
  s.noise_dn = 0.5;
  const Compared c = compare_rules(0.5, s, true);
  EXPECT_GT(c.plain.order_fraction(), 0.01);  // the test can fail: the plain rule does err here
  EXPECT_EQ(c.cgc.order, 0u);
  EXPECT_GT(c.cgc.valid, 0.99 * s.width * s.height);
  // Blurred and noisy: both rules are free of order errors, with the same phase accuracy.
  s.gray_shift_px = 0.0;
  s.noise_dn = 2.0;
  s.blur_px = 1.2;
  const Compared b = compare_rules(0.5, s);
  EXPECT_EQ(b.cgc.order, 0u);
  EXPECT_EQ(b.plain.order, 0u);
  EXPECT_NEAR(b.cgc.rms(), b.plain.rms(), 0.1 * b.plain.rms());
}

TEST(GrayPhaseVariants, ComparisonTableOfTheTwoRules) {
  // The numbers of docs/accuracy.md ("gray_phase variants"): wrong-period fraction and error RMS
  // of the two rules on the same captures. Checked loosely here (the RMS agrees within 10 %, the
  // complementary code has no order error), printed for the table.
  struct Case {
    const char* name;
    double shift, noise, blur;
    bool sharp;
  };
  for (const Case& k : {Case{"sharp, on the wrap", 0.0, 0.5, 0.0, true},
                        Case{"sharp, Gray 0.3 px off", 0.3, 0.5, 0.0, true},
                        Case{"blurred 1.2 cam px, noise 2 DN", 0.0, 2.0, 1.2, false},
                        Case{"blurred, Gray 0.3 px off", 0.3, 2.0, 1.2, false}}) {
    Synthetic s;
    s.gray_shift_px = k.shift;
    s.noise_dn = k.noise;
    s.blur_px = k.blur;
    const Compared c = compare_rules(0.5, s, k.sharp);
    std::printf(
        "%-32s plain: valid %zu, wrong period %.4f %%, rms %.4f px | cgc: valid %zu, "
        "wrong period %.4f %%, rms %.4f px\n",
        k.name, c.plain.valid, 100 * c.plain.order_fraction(), c.plain.rms(), c.cgc.valid,
        100 * c.cgc.order_fraction(), c.cgc.rms());
    EXPECT_EQ(c.cgc.order, 0u) << k.name;
    EXPECT_NEAR(c.cgc.rms(), c.plain.rms(), 0.1 * c.plain.rms()) << k.name;
  }
}

}  // namespace
}  // namespace inspect3d
