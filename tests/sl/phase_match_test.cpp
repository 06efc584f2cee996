// Binocular phase matching (sl/phase_match.hpp): analytic phase maps on a plane (exact answer),
// Monte Carlo noise against the first-order uncertainty, bad input; the simulator's two-camera
// sphere capture lives in tests/sl/phase_match_sim_test.cpp.
#include "inspect3d/sl/phase_match.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "inspect3d/core/error.hpp"
#include "sl/reconstruct_fixture.hpp"

using namespace inspect3d;

namespace {

// default_rig()'s camera at 640x480 (f = 1838 px, 150 mm away, 13.5 deg left of the axis) and a
// second one 40.5 deg to the right: a 136 mm baseline along x (as tests/sl/code_match_test.cpp).
// Both with Brown-Conrady distortion (~3 px at the corners), so the epipolar curves are curved.
Rig two_camera_rig(bool distortion = true) {
  Rig rig = test::two_camera_rig_640x480();
  if (distortion) {
    rig.cameras[0].device.model.distortion = {-0.25, 0.1, 0.001, -0.0005, 0.0};
    rig.cameras[1].device.model.distortion = {0.2, -0.1, -0.0008, 0.001, 0.0};
  }
  rig.projector.calibrated = false;
  return rig;
}

// The plane n . X = d of the scene, and the analytic code on it: projector coordinates that are
// linear functions of the 3D point (a projector at infinity; any smooth code would do).
const Eigen::Vector3d kNormal = Eigen::Vector3d(0.1, -0.05, 1.0).normalized();
constexpr double kOffset = 2.0;
double code_up(const Eigen::Vector3d& X) { return 320.0 + 10.0 * X.x() + 1.5 * X.y() + 2 * X.z(); }
double code_vp(const Eigen::Vector3d& X) { return 240.0 + 10.0 * X.y() - 0.5 * X.x(); }

Eigen::Vector3d plane_hit(const PosedDevice& cam, const Eigen::Vector2d& uv) {
  Eigen::Vector3d o, d;
  cam.ray_world(uv, o, d);
  return o + (kOffset - kNormal.dot(o)) / kNormal.dot(d) * d;
}

struct MapOptions {
  bool vp = false;
  double sigma = 0.0;    ///< Gaussian noise added to the codes, projector px (also sigma_up)
  double min_x = -22.0;  ///< coded region on the plane (world x, mm)
  double max_x = 22.0;
  unsigned seed = 1;
};

sl::ProjectorMap analytic_map(const PosedDevice& cam, const MapOptions& o) {
  sl::ProjectorMap m;
  const int w = cam.model.width, h = cam.model.height;
  m.width = w;
  m.height = h;
  m.has_up = true;
  m.has_vp = o.vp;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  m.up = m.sigma_up = ImageF(w, h, nan);
  if (o.vp) m.vp = m.sigma_vp = ImageF(w, h, nan);
  m.valid = ImageU8(w, h, 0);
  m.texture = ImageF(w, h, 100.0f);
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Eigen::Vector3d X = plane_hit(cam, {x, y});
      if (X.x() < o.min_x || X.x() > o.max_x || std::abs(X.y()) > 16.0) continue;
      m.valid(x, y) = 1;
      m.up(x, y) = static_cast<float>(code_up(X) + o.sigma * noise(rng));
      m.sigma_up(x, y) = static_cast<float>(o.sigma);
      if (!o.vp) continue;
      m.vp(x, y) = static_cast<float>(code_vp(X) + o.sigma * noise(rng));
      m.sigma_vp(x, y) = static_cast<float>(o.sigma);
    }
  return m;
}

struct PlaneErrors {
  size_t points = 0;
  double max_mm = 0, rms_mm = 0;
  double rms_sigma_mm = 0;  ///< RMS of the predicted uncertainty
};

// Error of every point along A's ray against the exact ray-plane intersection.
PlaneErrors plane_errors(const sl::PhaseMatchResult& r, const PosedDevice& a) {
  PlaneErrors e;
  const ScalarField* unc = r.cloud.scalar("uncertainty");
  double sum2 = 0, sum_s2 = 0;
  for (int y = 0; y < r.cloud.height; ++y)
    for (int x = 0; x < r.cloud.width; ++x) {
      const size_t i = static_cast<size_t>(y) * r.cloud.width + x;
      if (!r.cloud.is_valid(i)) continue;
      const double d = (r.cloud.positions[i].cast<double>() - plane_hit(a, {x, y})).norm();
      ++e.points;
      sum2 += d * d;
      sum_s2 += double(unc->values[i]) * unc->values[i];
      e.max_mm = std::max(e.max_mm, d);
    }
  if (e.points == 0) return e;
  e.rms_mm = std::sqrt(sum2 / static_cast<double>(e.points));
  e.rms_sigma_mm = std::sqrt(sum_s2 / static_cast<double>(e.points));
  return e;
}

// A's valid pixels whose true point B sees inside its coded region, 2 px from B's border: the
// pixels the matcher should find (its 4-sample stencil needs valid neighbours).
size_t expected_matches(const sl::ProjectorMap& ma, const sl::ProjectorMap& mb, const Rig& rig) {
  size_t n = 0;
  const PosedDevice& a = rig.cameras[0].device;
  const PosedDevice& b = rig.cameras[1].device;
  for (int y = 0; y < ma.height; ++y)
    for (int x = 0; x < ma.width; ++x) {
      if (!ma.valid(x, y)) continue;
      const auto uv = b.project_world(plane_hit(a, {x, y}));
      if (!uv || uv->x() < 2 || uv->y() < 2 || uv->x() > mb.width - 3 || uv->y() > mb.height - 3)
        continue;
      const int bx = static_cast<int>(std::lround(uv->x())),
                by = static_cast<int>(std::lround(uv->y()));
      n += mb.valid(bx - 2, by) && mb.valid(bx + 2, by) && mb.valid(bx, by - 2) &&
           mb.valid(bx, by + 2);
    }
  return n;
}

}  // namespace

// Noise-free codes: the only errors are float storage of the codes (float32 at ~640 px:
// 3e-5 projector px) and the bilinear interpolation of a code that is not linear in B's pixels
// (perspective and distortion: its second difference is < 0.01 projector px per px^2 here, so
// the bilinear error is < 0.01 / 8 ~ 1e-3 projector px, ~1e-3 B px at ~1.3 projector px per B px).
// One B px along the epipolar line moves the point by z^2 / (f b) ~ 150^2 / (1838 * 136) =
// 0.09 mm, so the error bound is ~1e-4 mm; 5e-4 mm leaves margin, and a match off by 0.01 px
// (a wrong interpolation or an undistortion error) would fail it.
TEST(PhaseMatch, AnalyticOneAxisCodeOnAPlaneGivesTheExactPoints) {
  const Rig rig = two_camera_rig();
  const PosedDevice& a = rig.cameras[0].device;
  const PosedDevice& b = rig.cameras[1].device;
  const sl::ProjectorMap ma = analytic_map(a, {}), mb = analytic_map(b, {});
  const sl::PhaseMatchResult r = sl::match_phase(ma, mb, a, b, {});
  ASSERT_TRUE(r.ok()) << r.status;
  EXPECT_EQ(r.stats.axis, Axis::X);
  EXPECT_TRUE(r.cloud.organized());
  EXPECT_EQ(r.cloud.width, 640);
  EXPECT_EQ(r.cloud.height, 480);
  const PlaneErrors e = plane_errors(r, a);
  const size_t expected = expected_matches(ma, mb, rig);
  std::printf(
      "analytic plane: %zu points (expected %zu), rms %.2e mm, max %.2e mm, roundtrip "
      "median %.4f px\n",
      e.points, expected, e.rms_mm, e.max_mm, r.stats.consistency_median_px);
  EXPECT_EQ(e.points, r.stats.matched);
  // Nearly every pixel B can see is matched: losses only where B's 4-pixel stencil or the
  // neighbouring samples leave the coded region (within 2 px of its border).
  EXPECT_GT(static_cast<double>(e.points), 0.99 * static_cast<double>(expected));
  EXPECT_LT(e.max_mm, 5e-4);
  EXPECT_LT(r.stats.consistency_p90_px, 0.01);  // exact codes: the round trip is exact too
}

// Two coded axes: x changes ~10x faster along the (near-horizontal) epipolar lines than y, so x
// is searched and y checked; the same exact points come out.
TEST(PhaseMatch, TwoAxisCodeSearchesTheAxisAcrossTheEpipolarLines) {
  const Rig rig = two_camera_rig();
  const PosedDevice& a = rig.cameras[0].device;
  const PosedDevice& b = rig.cameras[1].device;
  MapOptions o;
  o.vp = true;
  const sl::PhaseMatchResult r = sl::match_phase(analytic_map(a, o), analytic_map(b, o), a, b, {});
  ASSERT_TRUE(r.ok()) << r.status;
  EXPECT_EQ(r.stats.axis, Axis::X);
  EXPECT_EQ(r.stats.rejected_other_axis, 0u);
  EXPECT_LT(plane_errors(r, a).max_mm, 5e-4);
  // Forcing the y axis: vp barely changes along the lines (~0.4 projector px per B px at most),
  // so fewer crossings pass, but those that do are still right.
  sl::PhaseMatchParams p;
  p.axis = sl::SearchAxis::Y;
  const sl::PhaseMatchResult ry = sl::match_phase(analytic_map(a, o), analytic_map(b, o), a, b, p);
  EXPECT_EQ(ry.stats.axis, Axis::Y);
  EXPECT_LT(plane_errors(ry, a).max_mm, 0.05);
}

// Gaussian noise of known sigma on both maps: the observed error along A's ray must match the
// first-order prediction. With ~150000 points the RMS ratio's sampling error is ~0.2 %; the
// first-order model neglects the noise of the slope estimate (relative ~0.04 / 1.3 = 3 %, which
// enters squared) and the rejection of noisy crossings, so [0.93, 1.07] is the tolerance; a
// missing term (A's sigma or B's bilinear weights: a factor sqrt(2) or ~0.75) fails it.
TEST(PhaseMatch, PredictedUncertaintyMatchesMonteCarloScatter) {
  const Rig rig = two_camera_rig();
  const PosedDevice& a = rig.cameras[0].device;
  const PosedDevice& b = rig.cameras[1].device;
  MapOptions o;
  o.sigma = 0.05;
  const sl::ProjectorMap ma = analytic_map(a, o);
  o.seed = 2;
  const sl::ProjectorMap mb = analytic_map(b, o);
  const sl::PhaseMatchResult r = sl::match_phase(ma, mb, a, b, {});
  ASSERT_TRUE(r.ok()) << r.status;
  const PlaneErrors e = plane_errors(r, a);
  const double ratio = e.rms_mm / e.rms_sigma_mm;
  std::printf("noisy plane: %zu points, rms error %.5f mm, rms predicted %.5f mm, ratio %.3f\n",
              e.points, e.rms_mm, e.rms_sigma_mm, ratio);
  EXPECT_GT(static_cast<double>(e.points),
            0.97 * static_cast<double>(expected_matches(ma, mb, rig)));
  EXPECT_GT(ratio, 0.93);
  EXPECT_LT(ratio, 1.07);
}

TEST(PhaseMatch, MapSizeMismatchIsAnInputErrorNamingTheMap) {
  const Rig rig = two_camera_rig();
  const PosedDevice& a = rig.cameras[0].device;
  const PosedDevice& b = rig.cameras[1].device;
  const sl::ProjectorMap ma = analytic_map(a, {});
  Rig small = test::scaled_rig(320, 240);
  const sl::ProjectorMap wrong = analytic_map(small.cameras[0].device, {});
  try {
    (void)sl::match_phase(ma, wrong, a, b, {});
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("map_b is 320x240 but its camera is 640x480"),
              std::string::npos)
        << e.what();
  }
  sl::PhaseMatchParams p;
  p.axis = sl::SearchAxis::Y;  // the maps code x only
  EXPECT_THROW((void)sl::match_phase(ma, ma, a, b, p), InputError);
}

// B codes only the right part of the plane, A only the left: their codes never meet.
TEST(PhaseMatch, NoCommonViewIsAStatus) {
  const Rig rig = two_camera_rig();
  const PosedDevice& a = rig.cameras[0].device;
  const PosedDevice& b = rig.cameras[1].device;
  MapOptions left, right;
  left.max_x = -5.0;
  right.min_x = 5.0;
  const sl::PhaseMatchResult r =
      sl::match_phase(analytic_map(a, left), analytic_map(b, right), a, b, {});
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.status.find("no pixel of map_a finds its code"), std::string::npos) << r.status;
  EXPECT_EQ(r.cloud.count_valid(), 0u);
  sl::ProjectorMap empty = analytic_map(b, right);
  std::fill(empty.valid.pixels.begin(), empty.valid.pixels.end(), std::uint8_t{0});
  const sl::PhaseMatchResult r2 = sl::match_phase(analytic_map(a, left), empty, a, b, {});
  EXPECT_NE(r2.status.find("no valid pixels in map_b"), std::string::npos) << r2.status;
}

// Camera poses swapped (A's map with B's pose and vice versa). With a one-axis code no matching
// check can see it: epipolar geometry is symmetric (q on l(p) <=> p on l'(q)), so a wrong but
// valid geometry round-trips and its rays meet (measured: 92 % of the pixels give a point, all
// off the plane). With two axes the other axis disagrees at the wrong match, and the pair fails.
TEST(PhaseMatch, SwappedCamerasFailTheOtherAxisCheck) {
  const Rig rig = two_camera_rig();
  const PosedDevice& a = rig.cameras[0].device;
  const PosedDevice& b = rig.cameras[1].device;
  MapOptions o;
  o.vp = true;
  const sl::ProjectorMap ma = analytic_map(a, o), mb = analytic_map(b, o);
  const sl::PhaseMatchResult r = sl::match_phase(ma, mb, b, a, {});
  std::printf(
      "swapped: matched %zu of %zu, no crossing %zu, other axis %zu, left-right %zu, "
      "geometry %zu: %s\n",
      r.stats.matched, r.stats.valid_a, r.stats.no_crossing, r.stats.rejected_other_axis,
      r.stats.rejected_consistency, r.stats.rejected_geometry, r.status.c_str());
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.status.find("swapped camera poses"), std::string::npos) << r.status;
  EXPECT_GT(r.stats.rejected_other_axis, r.stats.valid_a / 2);
  EXPECT_EQ(r.cloud.count_valid(), 0u);
  // One axis: points come out, but not on the plane (documents the limit, see above).
  const sl::PhaseMatchResult one =
      sl::match_phase(analytic_map(a, {}), analytic_map(b, {}), b, a, {});
  EXPECT_GT(plane_errors(one, a).rms_mm, 1.0);
}

// Rows are independent (the depth hint runs along a row), so the cloud does not depend on the
// thread count.
TEST(PhaseMatch, SameCloudWithOneOrTwoThreads) {
  const Rig rig = two_camera_rig();
  const PosedDevice& a = rig.cameras[0].device;
  const PosedDevice& b = rig.cameras[1].device;
  MapOptions o;
  o.sigma = 0.05;
  const sl::ProjectorMap ma = analytic_map(a, o), mb = analytic_map(b, o);
  sl::PhaseMatchParams p;
  p.threads = 1;
  const sl::PhaseMatchResult r1 = sl::match_phase(ma, mb, a, b, p);
  p.threads = 2;
  const sl::PhaseMatchResult r2 = sl::match_phase(ma, mb, a, b, p);
  ASSERT_EQ(r1.cloud.valid, r2.cloud.valid);
  ASSERT_EQ(r1.cloud.positions, r2.cloud.positions);
  EXPECT_EQ(r1.cloud.scalar("uncertainty")->values, r2.cloud.scalar("uncertainty")->values);
}
