// gray_phase variants in core/pattern: the Gray edge offset (box-filtered GrayBit frames), the
// complementary Gray code's extra bit, their JSON round trips and the checks naming the field.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/pattern.hpp"

using namespace inspect3d;

namespace {

FrameSpec gray_bit(int bit, double stripe, double offset) {
  FrameSpec f;
  f.kind = FrameSpec::Kind::GrayBit;
  f.bit = bit;
  f.stripe_px = stripe;
  f.offset_px = offset;
  return f;
}

/// Brute force: lit fraction of [u - 0.5, u + 0.5] sampled at 20000 points of the continuous
/// pattern whose word c covers [c w - 0.5 + o, (c + 1) w - 0.5 + o).
double box_by_sampling(int bit, double w, double o, double u) {
  constexpr int kSamples = 20000;
  double lit = 0;
  for (int i = 0; i < kSamples; ++i) {
    const double s = u - 0.5 + (i + 0.5) / kSamples;
    const double word = std::floor((s + 0.5 - o) / w);
    if (word < 0) continue;
    const auto c = static_cast<long long>(word);
    lit += static_cast<double>(((c ^ (c >> 1)) >> bit) & 1);
  }
  return lit / kSamples;
}

SequenceSpec gray_phase() {
  SequenceSpec s;
  s.family = "gray_phase";
  s.projector_width = 1920;
  s.projector_height = 1080;
  s.steps = 12;
  s.periods_px = {30.0};
  return s;
}

std::string message_of(const nlohmann::json& j) {
  try {
    (void)sequence_from_json(j, "seq.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(PatternGrayOffset, BoxFilteredEdgesAtTheDocumentedPlace) {
  // Edge of word 0 | 1 at 8 - 0.5 + o: pixel 8 straddles it for o = 0.5 (half lit) and 0.25
  // (three quarters lit, bit 0 of gray(1) = 1).
  EXPECT_DOUBLE_EQ(gray_bit(0, 8, 0.5).value(8.0), 0.5);
  EXPECT_DOUBLE_EQ(gray_bit(0, 8, 0.5).value(7.0), 0.0);
  EXPECT_DOUBLE_EQ(gray_bit(0, 8, 0.5).value(9.0), 1.0);
  EXPECT_DOUBLE_EQ(gray_bit(0, 8, 0.25).value(8.0), 0.75);
  for (int bit : {0, 1, 3})
    for (double w : {3.0, 7.5, 16.0})
      for (double o : {-3.7, -0.5, 0.3, 2.25})
        for (double u = 0; u < 40; u += 0.37)  // agreement to the sampling step 5e-5
          EXPECT_NEAR(gray_bit(bit, w, o).value(u), box_by_sampling(bit, w, o, u), 1e-4)
              << bit << " " << w << " " << o << " " << u;
}

TEST(PatternGrayOffset, ZeroOffsetKeepsTheSampledFormulaAndTheJson) {
  // Existing sequences must render and serialize as before: no offset key, same values.
  SequenceSpec s = gray_phase();
  for (const FrameSpec& f : make_frames(s)) {
    EXPECT_EQ(f.offset_px, 0.0);
    EXPECT_FALSE(frame_to_json(f).contains("offset_px"));
  }
  const nlohmann::json j = sequence_to_json(s);
  EXPECT_FALSE(j.contains("gray_offset_px"));
  EXPECT_FALSE(j.contains("complementary_gray"));
  // For an integer stripe the box filter at offset 0 would give the same values (edges on pixel
  // borders), so the two definitions agree where both apply.
  for (double u = 0; u < 100; u += 1.0)
    EXPECT_EQ(gray_bit(2, 8, 0).value(u), box_by_sampling(2, 8, 0, u)) << u;
}

TEST(PatternComplementaryGray, ExtraBitIsBitZeroOfTheHalfStripeCode) {
  SequenceSpec s = gray_phase();
  s.complementary_gray = true;
  s.gray_offset_px = 0.5;
  const std::vector<FrameSpec> frames = make_frames(s);
  SequenceSpec plain = gray_phase();
  plain.gray_offset_px = 0.5;
  // 1920 / 30 = 64 words: 6 bits + 1 extra, each with its inverse, then 12 phase steps.
  EXPECT_EQ(make_frames(plain).size(), 2u + 12u + 12u);
  ASSERT_EQ(frames.size(), 2u + 14u + 12u);
  const FrameSpec& extra = frames[2 + 12];
  EXPECT_EQ(extra.kind, FrameSpec::Kind::GrayBit);
  EXPECT_EQ(extra.bit, 0);
  EXPECT_EQ(extra.stripe_px, 15.0);
  EXPECT_EQ(extra.offset_px, 0.5);
  EXPECT_TRUE(frames[2 + 13].inverted);
  // The ordinary bits are bits 1..6 of the half-stripe code (gray(v) >> 1 = gray(v >> 1)), so
  // the 7 frames are the 7-bit Gray code of stripe p / 2 (Zhang2012).
  for (int b = 0; b < 6; ++b)
    for (double u = 0; u < 1920; u += 0.9)
      ASSERT_EQ(gray_bit(b, 30, 0.5).value(u), gray_bit(b + 1, 15, 0.5).value(u)) << b << " " << u;
  // The extra bit changes at the middles of the ordinary words: c p - 0.5 + o + p / 2.
  EXPECT_EQ(extra.value(10.0), 0.0);
  EXPECT_EQ(extra.value(15.0), 0.5);  // straddles the edge at 15
  EXPECT_EQ(extra.value(20.0), 1.0);
  EXPECT_EQ(extra.value(44.0), 1.0);
  EXPECT_EQ(extra.value(46.0), 0.0);
}

TEST(PatternGrayVariantsJson, RoundTripAndFormulaEquality) {
  SequenceSpec s = gray_phase();
  s.complementary_gray = true;
  s.gray_offset_px = -2.5;
  s.complements = false;
  s.references = false;
  const SequenceSpec back = sequence_from_json(sequence_to_json(s), "seq.json");
  EXPECT_EQ(back.gray_offset_px, -2.5);
  EXPECT_TRUE(back.complementary_gray);
  EXPECT_FALSE(back.complements);
  EXPECT_FALSE(back.references);
  const std::vector<FrameSpec> a = make_frames(s), b = make_frames(back);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    const FrameSpec f = frame_from_json(frame_to_json(a[i]), "frames");
    EXPECT_TRUE(same_formula(f, b[i])) << i;
    EXPECT_EQ(f.offset_px, a[i].offset_px);
  }
  FrameSpec shifted = a[0];
  shifted.offset_px += 0.1;
  EXPECT_FALSE(same_formula(shifted, a[0]));
}

TEST(PatternGrayVariantsJson, BadValuesNameTheField) {
  nlohmann::json j = sequence_to_json(gray_phase());
  j["gray_offset_px"] = 15.5;  // beyond p / 2
  EXPECT_NE(message_of(j).find("sequence.gray_offset_px"), std::string::npos) << message_of(j);
  j["gray_offset_px"] = "half";
  EXPECT_NE(message_of(j).find("gray_offset_px"), std::string::npos) << message_of(j);
  j["gray_offset_px"] = 0.5;
  j["complementary_gray"] = 1;
  EXPECT_NE(message_of(j).find("complementary_gray"), std::string::npos) << message_of(j);
  nlohmann::json gc = j;
  gc["complementary_gray"] = false;
  gc["family"] = "gray_code";
  EXPECT_NE(message_of(gc).find("sequence.gray_offset_px"), std::string::npos) << message_of(gc);
  gc["gray_offset_px"] = 0;
  gc["complementary_gray"] = true;
  EXPECT_NE(message_of(gc).find("sequence.complementary_gray"), std::string::npos)
      << message_of(gc);
  j["complementary_gray"] = true;
  EXPECT_EQ(message_of(j), "");
  nlohmann::json f = frame_to_json(make_frames(gray_phase())[2]);
  f["offset_px"] = "x";
  EXPECT_THROW((void)frame_from_json(f, "frames[2]"), InputError);
  try {
    (void)frame_from_json(f, "frames[2]");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("offset_px"), std::string::npos) << e.what();
  }
}
