// The capture -> cloud pipeline (decode + triangulate) on analytically rendered captures.
#include "inspect3d/sl/reconstruct.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "inspect3d/core/error.hpp"
#include "sl/reconstruct_fixture.hpp"

using namespace inspect3d;

namespace {

struct PlaneErrors {
  size_t points = 0;
  double max_mm = 0, rms_mm = 0;
};

PlaneErrors plane_errors(const PointCloud& c, const test::SyntheticCaptureOptions& o) {
  PlaneErrors e;
  double sum2 = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    if (!c.is_valid(i)) continue;
    const double d = std::abs(test::plane_distance(o, c.positions[i].cast<double>()));
    e.max_mm = std::max(e.max_mm, d);
    sum2 += d * d;
    ++e.points;
  }
  e.rms_mm = e.points ? std::sqrt(sum2 / e.points) : 0.0;
  return e;
}

size_t lit_pixels(const Capture& cap) {  // pixels brighter than dark in the white reference
  const ImageF& white = cap.frames[0][0];
  return static_cast<size_t>(
      std::count_if(white.pixels.begin(), white.pixels.end(), [](float v) { return v > 100.0f; }));
}

}  // namespace

// Error budget: 8-bit rounding is the only error, sigma_I = 1/sqrt(12) DN (told to the decoder,
// whose own estimate from a 4-step residual is exactly 0 here: round(a) + round(240 - a) = 240)
// on a 100 DN fringe amplitude, so sigma_phase = sqrt(2/4) * 0.29 / 100 = 0.002 rad and
// sigma_up = 32 px / 2 pi * 0.002 = 0.01 px, i.e. ~0.003 mm along the ray at ~4 px/mm of fringe
// sensitivity. Rounding errors are bounded (|e| <= 0.5 DN), so no pixel strays beyond ~5 sigma:
// 0.02 mm; an order (fringe period) error would be ~7 mm.
TEST(Reconstruct, GrayPhaseCaptureOfAPlaneGivesThePlane) {
  const test::SyntheticCaptureOptions o;
  const Capture cap = test::render_synthetic_capture(o);
  sl::ReconstructParams p;
  p.decode.noise_sigma_dn = 1.0 / std::sqrt(12.0);
  const sl::ReconstructResult r = sl::reconstruct(cap, p);
  ASSERT_TRUE(r.ok()) << r.status;
  ASSERT_EQ(r.cameras.size(), 1u);
  const sl::CameraCloud& c = r.cameras[0];
  EXPECT_EQ(c.camera, "cam0");
  EXPECT_TRUE(c.cloud.organized());
  const PlaneErrors e = plane_errors(c.cloud, o);
  EXPECT_GT(e.points, lit_pixels(cap) * 95 / 100);
  EXPECT_LT(e.rms_mm, 0.005);
  EXPECT_LT(e.max_mm, 0.02);
  EXPECT_EQ(r.point_count(), e.points);
  // The propagated uncertainty predicts the error: rms of (distance along the ray / sigma) ~ 1.
  // Distance to the plane along the ray = plane distance / |cos(normal, ray)|, >= the plane
  // distance; with the ~15 deg incidence here the two differ by < 4 %, inside the [0.5, 2] band
  // that allows for rounding errors not being exactly Gaussian.
  const ScalarField* unc = c.cloud.scalar("uncertainty");
  ASSERT_TRUE(unc);
  double z2 = 0;
  for (size_t i = 0; i < c.cloud.size(); ++i) {
    if (!c.cloud.is_valid(i)) continue;
    const double d = test::plane_distance(o, c.cloud.positions[i].cast<double>());
    z2 += (d / unc->values[i]) * (d / unc->values[i]);
  }
  const double z_rms = std::sqrt(z2 / e.points);
  EXPECT_GT(z_rms, 0.5);
  EXPECT_LT(z_rms, 2.0);
}

TEST(Reconstruct, ColorsComeFromTheTexture) {
  const test::SyntheticCaptureOptions o;
  const sl::ReconstructResult r = sl::reconstruct(test::render_synthetic_capture(o), {});
  const PointCloud& c = r.cameras.at(0).cloud;
  ASSERT_TRUE(c.has_colors());
  const ScalarField* tex = c.scalar("texture");
  for (size_t i = 0; i < c.size(); ++i) {
    if (!c.is_valid(i)) continue;
    ASSERT_EQ(c.colors[i][0], static_cast<int>(std::lround(tex->values[i])));  // 8-bit: DN = gray
    ASSERT_EQ(c.colors[i][0], c.colors[i][2]);
  }
}

TEST(Reconstruct, BlackCaptureReportsNoValidPoints) {
  Capture cap = test::render_synthetic_capture({});
  for (ImageF& f : cap.frames[0]) std::fill(f.pixels.begin(), f.pixels.end(), 3.0f);
  const sl::ReconstructResult r = sl::reconstruct(cap, {});
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.point_count(), 0u);
  EXPECT_NE(r.status.find("cam0: no valid pixels"), std::string::npos) << r.status;
}

TEST(Reconstruct, UnknownCameraIsBadInput) {
  const Capture cap = test::render_synthetic_capture({});
  sl::ReconstructParams p;
  p.cameras = {"cam7"};
  try {
    (void)sl::reconstruct(cap, p);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("\"cam7\""), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cam0"), std::string::npos) << e.what();
  }
}

// One camera and an uncalibrated projector: neither camera-projector triangulation nor
// camera-camera matching (tests/sl/code_match_test.cpp) is possible.
TEST(Reconstruct, UncalibratedProjectorIsRefusedByName) {
  Capture cap = test::render_synthetic_capture({});
  cap.manifest.rig.projector.calibrated = false;  // as the statue set's manifest says
  try {
    (void)sl::reconstruct(cap, {});
    FAIL() << "no exception";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("projector is not calibrated"), std::string::npos) << what;
    EXPECT_NE(what.find("needs at least 2 cameras (selected: 1)"), std::string::npos) << what;
  }
}

TEST(Reconstruct, ThresholdsScaleToTheBitDepth) {
  Capture cap = test::render_synthetic_capture({});
  cap.manifest.cameras[0].bit_depth = 12;
  sl::ReconstructParams p;
  p.decode.min_modulation_dn = 6.0;
  const sl::DecodeParams d = sl::decode_params_for(cap, 0, p);
  EXPECT_EQ(d.bit_depth, 12);
  EXPECT_DOUBLE_EQ(d.min_modulation_dn, 6.0 * 4095.0 / 255.0);
  p.thresholds_for_8bit = false;
  EXPECT_DOUBLE_EQ(sl::decode_params_for(cap, 0, p).min_modulation_dn, 6.0);
  ASSERT_TRUE(sl::decode_params_for(cap, 0, p).sensor);  // the default: the rig's sensor
  p.noise_from_rig_sensor = false;
  EXPECT_FALSE(sl::decode_params_for(cap, 0, p).sensor);
  p.noise_from_rig_sensor = true;
  p.decode.noise_sigma_dn = 0.3;  // an explicit noise level wins
  EXPECT_FALSE(sl::decode_params_for(cap, 0, p).sensor);
}

TEST(Reconstruct, RayCacheIsReusedAndGivesTheSameCloud) {
  const Capture cap = test::render_synthetic_capture({});
  sl::RayCache cache;
  const auto a = sl::reconstruct(cap, {}, cache);
  ASSERT_EQ(cache.cameras.size(), 1u);
  const double* rays_before = cache.cameras[0].dx.data();
  const auto b = sl::reconstruct(cap, {}, cache);
  EXPECT_EQ(cache.cameras[0].dx.data(), rays_before);  // not rebuilt
  EXPECT_EQ(a.cameras[0].cloud.positions, b.cameras[0].cloud.positions);
}
