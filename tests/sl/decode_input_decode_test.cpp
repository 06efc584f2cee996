// decode() on bad or empty input, and the sensor noise helper.
#include "inspect3d/sl/decode.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "inspect3d/core/error.hpp"
#include "synthetic_capture.hpp"

using namespace inspect3d;

namespace {

std::string message_of(const std::vector<ImageF>& frames, const SequenceSpec& spec) {
  try {
    (void)sl::decode(frames, spec);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kFamilies[] = {"phase_shift", "multi_frequency", "gray_code",   "gray_phase",
                           "strip_edge",  "line_shift",      "stereo_phase"};

SequenceSpec decodable_spec(const std::string& family) {
  SequenceSpec spec = test::spec_for(family);
  if (family == "phase_shift") spec.periods_px = {256};
  if (family == "multi_frequency") spec.periods_px = {16, 64, 256};
  return spec;
}

}  // namespace

TEST(DecodeInput, WrongFrameCountNamesBothCounts) {
  SequenceSpec spec = test::spec_for("gray_phase");
  auto frames = test::synthesize(spec, test::Synthetic{});
  const size_t n = frames.size();
  frames.pop_back();
  const std::string msg = message_of(frames, spec);
  EXPECT_NE(msg.find(std::to_string(n) + " frames"), std::string::npos) << msg;
  EXPECT_NE(msg.find(std::to_string(n - 1)), std::string::npos) << msg;
  EXPECT_NE(msg.find("gray_phase"), std::string::npos) << msg;
}

TEST(DecodeInput, FramesOfDifferentSizesAreRejected) {
  for (const char* fam : kFamilies) {
    SequenceSpec spec = decodable_spec(fam);
    auto frames = test::synthesize(spec, test::Synthetic{});
    frames[2] = ImageF(100, 80);
    const std::string msg = message_of(frames, spec);
    EXPECT_NE(msg.find("frame 2"), std::string::npos) << fam << ": " << msg;
    EXPECT_NE(msg.find("100x80"), std::string::npos) << fam << ": " << msg;
    EXPECT_NE(msg.find("320x240"), std::string::npos) << fam << ": " << msg;
  }
}

TEST(DecodeInput, AllDarkCaptureReportsNoValidPixels) {
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.8f);
  for (const char* fam : kFamilies) {
    if (std::string(fam) == "stereo_phase") continue;  // has its own status
    SequenceSpec spec = decodable_spec(fam);
    std::vector<ImageF> frames(make_frames(spec).size(), ImageF(320, 240));
    for (auto& f : frames)
      for (float& v : f.pixels) v = std::max(0.0f, 3.0f + noise(rng));  // dark + sensor noise
    sl::ProjectorMap m;
    ASSERT_NO_THROW(m = sl::decode(frames, spec)) << fam;
    EXPECT_EQ(m.count_valid(), 0u) << fam;
    EXPECT_EQ(m.status.rfind("no valid pixels", 0), 0u) << fam << ": " << m.status;
    EXPECT_EQ(m.width, 320);
    EXPECT_EQ(m.height, 240);
  }
}

TEST(DecodeInput, GrayWithoutComplementsOrReferencesIsRejected) {
  SequenceSpec spec = test::spec_for("gray_code");
  spec.complements = false;
  spec.references = false;
  const auto frames = test::synthesize(spec, test::Synthetic{});
  EXPECT_NE(message_of(frames, spec).find("complements or white/black references"),
            std::string::npos);
}

TEST(DecodeInput, ThreadCountDoesNotChangeTheResult) {
  SequenceSpec spec = test::spec_for("gray_phase");
  test::Synthetic s;
  s.noise_dn = 2;
  const auto frames = test::synthesize(spec, s);
  sl::DecodeParams one;
  one.threads = 1;
  sl::DecodeParams two;
  two.threads = 2;
  const sl::ProjectorMap a = sl::decode(frames, spec, one), b = sl::decode(frames, spec, two);
  EXPECT_EQ(a.valid.pixels, b.valid.pixels);
  for (size_t i = 0; i < a.up.pixels.size(); ++i) {
    if (a.valid.pixels[i]) {
      ASSERT_EQ(a.up.pixels[i], b.up.pixels[i]);
    }
  }
}

TEST(SensorSigma, MatchesTheDocumentedModel) {
  SensorModel s;  // 8 bit, full well 10000 e-, gain 1, read noise 5 e-, shot noise on
  // 100 DN linear = 100 * 10000 / 255 = 3921.6 e-; sigma_e = sqrt(3921.6 + 25) = 62.82 e-,
  // in DN: * 255 / 10000 = 1.602; plus quantization 1/12 DN^2.
  const double e = 100.0 * 10000 / 255;
  const double expect = std::sqrt(std::pow(std::sqrt(e + 25) * 255 / 10000, 2) + 1.0 / 12);
  EXPECT_NEAR(sl::sensor_sigma_dn(s, 100.0), expect, 1e-9);
  s.shot_noise = false;
  EXPECT_NEAR(sl::sensor_sigma_dn(s, 100.0), std::sqrt(std::pow(5 * 0.0255, 2) + 1.0 / 12), 1e-9);
}

TEST(SensorSigma, GammaFollowsTheCurveSlope) {
  // Brute force: simulate the documented chain with many electrons samples and compare the
  // spread of the output DN (before rounding) with the helper (minus its quantization term).
  SensorModel s;
  s.bits = 12;
  s.gamma = 2.2;
  s.black_level_dn = 40;
  const double dn_max = s.dn_max();
  const double lin = 1500.0;
  const double out = dn_max * std::pow(lin / dn_max, 1 / s.gamma);
  std::mt19937_64 rng(1);
  const double k = s.gain * dn_max / s.full_well_e;
  std::poisson_distribution<long long> shot((lin - s.black_level_dn) / k);
  std::normal_distribution<double> read(0, s.read_noise_e * k);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double v = k * shot(rng) + s.black_level_dn + read(rng);
    const double o = dn_max * std::pow(std::clamp(v / dn_max, 0.0, 1.0), 1 / s.gamma);
    sum += o;
    sum2 += o * o;
  }
  const double sd = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  const double helper = std::sqrt(std::pow(sl::sensor_sigma_dn(s, out), 2) - 1.0 / 12);
  EXPECT_NEAR(helper, sd, 0.01 * sd);  // 2e5 samples: the sample sd is known to 0.3%
}

TEST(DecodeInput, DecodeIntoReusesAMapFromAnotherCapture) {
  SequenceSpec xy = test::spec_for("gray_code");
  xy.axes = {Axis::X, Axis::Y};
  SequenceSpec gp = test::spec_for("gray_phase");
  test::Synthetic s;
  s.noise_dn = 1;
  sl::ProjectorMap reused;
  sl::decode_into(test::synthesize(xy, s), xy, {}, reused);
  ASSERT_TRUE(reused.has_vp);
  const auto frames = test::synthesize(gp, s);
  sl::decode_into(frames, gp, {}, reused);
  const sl::ProjectorMap fresh = sl::decode(frames, gp);
  EXPECT_FALSE(reused.has_vp);
  EXPECT_TRUE(reused.vp.empty());  // an uncoded axis is left empty
  EXPECT_EQ(reused.valid.pixels, fresh.valid.pixels);
  for (size_t i = 0; i < fresh.up.pixels.size(); ++i) {
    const float a = reused.up.pixels[i], b = fresh.up.pixels[i];
    ASSERT_TRUE(a == b || (std::isnan(a) && std::isnan(b))) << i;
    ASSERT_EQ(reused.texture.pixels[i], fresh.texture.pixels[i]);
  }
}

TEST(DecodeInput, ParamsForBitDepthScaleTheThresholds) {
  const sl::DecodeParams p = sl::DecodeParams::for_bit_depth(12);
  EXPECT_EQ(p.saturation(), 4095.0);
  EXPECT_NEAR(p.min_modulation_dn, 5.0 * 4095 / 255, 1e-9);
  EXPECT_NEAR(p.gray_min_diff_dn, 5.0 * 4095 / 255, 1e-9);
}
