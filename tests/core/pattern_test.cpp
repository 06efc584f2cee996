// Pattern formulas, family frame lists, JSON round trips and same_formula.
#include "inspect3d/core/pattern.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>

#include "inspect3d/core/error.hpp"

using namespace inspect3d;

namespace {

SequenceSpec spec_of(const std::string& family) {
  SequenceSpec s;
  s.family = family;
  s.projector_width = 200;
  s.projector_height = 120;
  if (family == "multi_frequency") s.periods_px = {16, 64, 256};
  return s;
}

const char* kFamilies[] = {"phase_shift", "multi_frequency", "gray_code",   "gray_phase",
                           "strip_edge",  "line_shift",      "stereo_phase"};

}  // namespace

TEST(PatternFormula, ValuesMatchTheDocumentedFormulas) {
  FrameSpec f;
  f.kind = FrameSpec::Kind::Sinusoid;
  f.period_px = 32;
  f.phase_rad = M_PI / 2;
  EXPECT_NEAR(f.value(8.0), 1.0, 1e-12);  // cos(2 pi 8/32 - pi/2) = 1
  EXPECT_NEAR(f.value(0.0), 0.5, 1e-12);
  f.inverted = true;
  EXPECT_NEAR(f.value(8.0), 0.0, 1e-12);

  FrameSpec g;
  g.kind = FrameSpec::Kind::GrayBit;
  g.stripe_px = 4;
  // Word 5 (u in [20, 24)) has Gray code 5 ^ 2 = 7: bits 0, 1, 2 set, bit 3 clear.
  for (int b = 0; b < 4; ++b) {
    g.bit = b;
    EXPECT_EQ(g.value(21.0), b < 3 ? 1.0 : 0.0) << "bit " << b;
  }
  g.bit = 1;
  EXPECT_EQ(g.value(-1.0), 0.0);  // negative coordinates are dark

  FrameSpec s;
  s.kind = FrameSpec::Kind::BinaryStrips;
  s.width_px = 8;
  s.shift_px = 3;
  EXPECT_EQ(s.value(3.0), 1.0);   // floor(0 / 8) = 0, even
  EXPECT_EQ(s.value(10.0), 1.0);  // floor(7 / 8) = 0
  EXPECT_EQ(s.value(11.0), 0.0);  // floor(8 / 8) = 1
  EXPECT_EQ(s.value(2.0), 0.0);   // floor(-1 / 8) = -1, odd

  FrameSpec l;
  l.kind = FrameSpec::Kind::Lines;
  l.period_px = 6;
  l.width_px = 1;
  l.shift_px = 2;
  EXPECT_EQ(l.value(2.0), 1.0);
  EXPECT_EQ(l.value(8.0), 1.0);
  EXPECT_EQ(l.value(3.0), 0.0);
  EXPECT_EQ(l.value(-4.0), 1.0);  // (-4 - 2) mod 6 = 0
}

TEST(PatternFormula, RenderFrameQuantizesAndFollowsTheAxis) {
  FrameSpec f;
  f.kind = FrameSpec::Kind::Sinusoid;
  f.axis = Axis::Y;
  f.period_px = 10;
  const ImageF img = render_frame(f, 7, 20, 8);
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 7; ++x) {
      const double exact = f.value(y);
      EXPECT_NEAR(img(x, y), std::round(exact * 255) / 255, 1e-6);
    }
}

TEST(PatternFamilies, FrameCountsPerFamily) {
  // gray bits: 200 px at stripe 1 -> 8; at 32 px per word -> 7 words -> 3; strips of 8 -> 25
  // words -> 5; line period 6 -> 34 words -> 6. References add white and black.
  const std::pair<const char*, size_t> expected[] = {{"phase_shift", 4},
                                                     {"multi_frequency", 3 * 4},
                                                     {"gray_code", 2 + 2 * 8},
                                                     {"gray_phase", 2 + 2 * 3 + 4},
                                                     {"strip_edge", 2 + 2 * 5 + 2 * 8},
                                                     {"line_shift", 2 + 2 * 6 + 6},
                                                     {"stereo_phase", 4}};
  for (const auto& [family, count] : expected) {
    SequenceSpec s = spec_of(family);
    EXPECT_EQ(make_frames(s).size(), count) << family;
    s.axes = {Axis::X, Axis::Y};
    // y: 120 px -> gray_code 7 bits, gray_phase 2 bits, strips 4 bits, lines 5 bits.
    const size_t y_frames = std::string(family) == "gray_code"         ? 2 * 7
                            : std::string(family) == "gray_phase"      ? 2 * 2 + 4
                            : std::string(family) == "strip_edge"      ? 2 * 4 + 2 * 8
                            : std::string(family) == "line_shift"      ? 2 * 5 + 6
                            : std::string(family) == "multi_frequency" ? 12
                                                                       : 4;
    EXPECT_EQ(make_frames(s).size(), count + y_frames) << family;
  }
}

TEST(PatternFamilies, StripShiftsPutOneEdgeAtEveryColumnBoundary) {
  SequenceSpec s = spec_of("strip_edge");
  s.strip_width_px = 6;
  std::vector<FrameSpec> strips;
  for (const auto& f : make_frames(s))
    if (f.kind == FrameSpec::Kind::BinaryStrips && !f.inverted) strips.push_back(f);
  ASSERT_EQ(strips.size(), 6u);
  for (int k = 1; k < s.projector_width; ++k) {
    int changes = 0;
    for (const auto& f : strips) changes += f.value(k - 1) != f.value(k);
    EXPECT_EQ(changes, 1) << "boundary " << k;
  }
  // The Gray code has one word per strip: its stripe is the strip width.
  for (const auto& f : make_frames(s)) {
    if (f.kind == FrameSpec::Kind::GrayBit) {
      EXPECT_EQ(f.stripe_px, 6.0);
    }
  }
}

TEST(PatternFamilies, LineShiftsLightEveryColumnOnce) {
  const SequenceSpec s = spec_of("line_shift");
  std::vector<FrameSpec> lines;
  for (const auto& f : make_frames(s))
    if (f.kind == FrameSpec::Kind::Lines) lines.push_back(f);
  ASSERT_EQ(lines.size(), 6u);
  for (int u = 0; u < s.projector_width; ++u) {
    int lit = 0;
    for (const auto& f : lines) lit += f.value(u) > 0.5;
    EXPECT_EQ(lit, 1);
  }
}

TEST(PatternFamilies, BadEdgeFamilyParametersAreInputErrors) {
  SequenceSpec s = spec_of("strip_edge");
  s.strip_width_px = 1;
  EXPECT_THROW((void)make_frames(s), InputError);
  SequenceSpec l = spec_of("line_shift");
  l.line_width_px = 4;  // > period / 2
  EXPECT_THROW((void)make_frames(l), InputError);
  l.line_width_px = 1;
  l.line_period_px = 1;
  EXPECT_THROW((void)make_frames(l), InputError);
}

TEST(PatternJson, SequenceAndFramesRoundTrip) {
  for (const char* family : kFamilies) {
    SequenceSpec s = spec_of(family);
    s.axes = {Axis::Y, Axis::X};
    s.complements = std::string(family) != "gray_code";
    s.strip_width_px = 5;
    s.line_period_px = 8;
    s.line_width_px = 2;
    const SequenceSpec r =
        sequence_from_json(nlohmann::json::parse(sequence_to_json(s).dump()), "t");
    EXPECT_EQ(sequence_to_json(r), sequence_to_json(s)) << family;
    const auto a = make_frames(s), b = make_frames(r);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
      const FrameSpec back =
          frame_from_json(nlohmann::json::parse(frame_to_json(a[i]).dump()), "t");
      EXPECT_TRUE(same_formula(a[i], back)) << family << " frame " << i;
      EXPECT_EQ(back.role, a[i].role);
      EXPECT_TRUE(same_formula(a[i], b[i]));
    }
  }
}

// Other systems write phases as they like: 2 pi / 3 as 2.0944, or shifted by whole turns.
TEST(PatternJson, SinusoidPhasesCompareModuloTwoPiWithinTheTolerance) {
  FrameSpec a;
  a.kind = FrameSpec::Kind::Sinusoid;
  a.period_px = 16;
  a.phase_rad = 2.0 * std::numbers::pi / 3.0;
  FrameSpec b = a;
  for (const double phase : {2.0944, a.phase_rad + 2.0 * std::numbers::pi,
                             a.phase_rad - 4.0 * std::numbers::pi, a.phase_rad + 0.9e-4}) {
    b.phase_rad = phase;
    EXPECT_TRUE(same_formula(a, b)) << phase;
  }
  for (const double phase :
       {a.phase_rad + 1.1e-4, a.phase_rad + std::numbers::pi / 32.0, -a.phase_rad}) {
    b.phase_rad = phase;
    EXPECT_FALSE(same_formula(a, b)) << phase;
  }
}

TEST(PatternJson, SameFormulaComparesEveryField) {
  FrameSpec a;
  a.kind = FrameSpec::Kind::BinaryStrips;
  a.width_px = 8;
  a.shift_px = 2;
  a.role = "x";
  FrameSpec b = a;
  b.role = "something else";  // roles are descriptive only
  EXPECT_TRUE(same_formula(a, b));
  b.shift_px = 3;
  EXPECT_FALSE(same_formula(a, b));
  b = a;
  b.inverted = true;
  EXPECT_FALSE(same_formula(a, b));
  b = a;
  b.axis = Axis::Y;
  EXPECT_FALSE(same_formula(a, b));
  b = a;
  b.kind = FrameSpec::Kind::Lines;
  EXPECT_FALSE(same_formula(a, b));
  FrameSpec c1, c2;
  c2.level = 0.0;
  EXPECT_FALSE(same_formula(c1, c2));
  c2.axis = Axis::Y;  // a constant frame has no axis
  c2.level = 1.0;
  EXPECT_TRUE(same_formula(c1, c2));
}

TEST(PatternJson, FramesOfEachFamilyAreDistinct) {
  // A capture's frames are matched by formula; duplicates would make the matching ambiguous.
  for (const char* family : kFamilies) {
    const auto frames = make_frames(spec_of(family));
    for (size_t i = 0; i < frames.size(); ++i)
      for (size_t j = i + 1; j < frames.size(); ++j)
        EXPECT_FALSE(same_formula(frames[i], frames[j])) << family << " " << i << " " << j;
  }
}
