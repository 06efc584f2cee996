// Camera-camera reconstruction by matching decoded projector cells (sl/code_match.hpp), on an
// analytically rendered two-camera Gray-code capture of a plane (tests/sl/reconstruct_fixture.hpp
// sampling, one more camera) with the projector marked uncalibrated.
#include "inspect3d/sl/code_match.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "inspect3d/core/error.hpp"
#include "inspect3d/sl/reconstruct.hpp"
#include "sl/reconstruct_fixture.hpp"

using namespace inspect3d;

namespace {

// default_rig() at 640x480 (0.08 mm per camera px at 150 mm; projector 0.1 mm per px) plus a
// second camera 40.5 deg off axis on the projector's side: a 136 mm camera-camera baseline.
Rig two_camera_rig() {
  Rig rig = test::two_camera_rig_640x480();
  rig.projector.calibrated = false;
  return rig;
}

// The fixture's renderer for every camera of `rig` (box-filtered supersamples, 8-bit rounding).
Capture render_stereo_capture(const test::SyntheticCaptureOptions& o, const Rig& rig) {
  Capture cap;
  CaptureManifest& m = cap.manifest;
  m.rig = rig;
  m.sequence.family = "gray_code";
  m.sequence.axes = {Axis::X, Axis::Y};
  m.sequence.projector_width = rig.projector.device.model.width;
  m.sequence.projector_height = rig.projector.device.model.height;
  m.frames = make_frames(m.sequence);
  for (const RigCamera& rc : rig.cameras) {
    CameraFrames cf;
    cf.camera = rc.name;
    cf.files.resize(m.frames.size());
    m.cameras.push_back(cf);
    const PosedDevice& cam = rc.device;
    const int w = cam.model.width, h = cam.model.height;
    std::vector<ImageF> frames(m.frames.size(), ImageF(w, h, 0.0f));
    tbb::parallel_for(0, h, [&](int y) {
      std::vector<double> acc(m.frames.size());
      for (int x = 0; x < w; ++x) {
        std::fill(acc.begin(), acc.end(), 0.0);
        for (int sy = 0; sy < o.supersample; ++sy)
          for (int sx = 0; sx < o.supersample; ++sx)
            test::add_sample(
                o, m, cam, rig.projector.device,
                {x - 0.5 + (sx + 0.5) / o.supersample, y - 0.5 + (sy + 0.5) / o.supersample}, acc);
        for (size_t k = 0; k < m.frames.size(); ++k) {
          const double v = acc[k] / (o.supersample * o.supersample);
          frames[k](x, y) = static_cast<float>(std::round(o.dark_dn + o.span_dn * v));
        }
      }
    });
    cap.frames.push_back(std::move(frames));
  }
  return cap;
}

test::SyntheticCaptureOptions plane_options() {
  test::SyntheticCaptureOptions o;
  o.family = "gray_code";
  o.supersample = 3;  // mixed pixels at code edges, as a real camera sees them
  return o;
}

}  // namespace

// Error budget: cells of 2x2 projector px (0.2 mm) hold ~6 pixels of camera 0 (2.5 px footprint)
// and ~3 of the oblique camera 1. Each centroid differs from the image of the cell centre by the
// sampling of the cell's boundary, ~0.2-0.3 px rms for so few pixels; along the epipolar line
// that moves the point by z^2 / (f b) = 150^2 / (1838 * 136) = 0.09 mm per px, so rms < 0.04 mm
// (0.45 px combined). Cells cut by the image border or the decode mask keep only part of their
// pixels in one camera (up to half a footprint, ~1.2 px): max < 0.15 mm (1.7 px). A systematic
// one-cell error would be 0.2 mm on the surface. Measured: rms 0.027 mm, max 0.117 mm.
TEST(CodeMatch, TwoCameraGrayCaptureOfAPlaneGivesThePlane) {
  const test::SyntheticCaptureOptions o = plane_options();
  const Capture cap = render_stereo_capture(o, two_camera_rig());
  sl::ReconstructParams p;
  p.code_match.cell_px = 2.0;
  const sl::ReconstructResult r = sl::reconstruct(cap, p);
  ASSERT_TRUE(r.ok()) << r.status;
  ASSERT_EQ(r.cameras.size(), 1u);  // one pair: cam0 (reference) + cam1
  const sl::CameraCloud& c = r.cameras[0];
  EXPECT_EQ(c.camera, "cam0");
  EXPECT_EQ(c.partner, "cam1");
  EXPECT_FALSE(c.cloud.organized());
  // The projector's 320 x 240 cells cover ~64 x 48 mm, more than camera 0's ~52 x 39 mm field
  // (~80 % of them seen by both cameras would be > 40000).
  EXPECT_GT(c.matching.matched, 30000u);
  EXPECT_EQ(c.matching.rejected_epipolar, 0u);  // exact calibration: residuals ~0.1 px
  EXPECT_LT(c.matching.residual_p90_px, 1.0);
  double sum2 = 0, max_err = 0;
  const ScalarField* unc = c.cloud.scalar("uncertainty");
  ASSERT_TRUE(unc && c.cloud.scalar("texture") && c.cloud.scalar("epipolar_px"));
  for (size_t i = 0; i < c.cloud.size(); ++i) {
    const double d = std::abs(test::plane_distance(o, c.cloud.positions[i].cast<double>()));
    sum2 += d * d;
    max_err = std::max(max_err, d);
    ASSERT_TRUE(c.cloud.is_valid(i));
    // >= the 0.41 px floor times ~0.09 mm/px.
    ASSERT_TRUE(unc->values[i] > 0.02f && unc->values[i] < 1.0f) << unc->values[i];
  }
  const double rms = std::sqrt(sum2 / static_cast<double>(c.cloud.size()));
  EXPECT_LT(rms, 0.04);
  EXPECT_LT(max_err, 0.15);
  std::printf("plane: %zu points, rms %.4f mm, max %.4f mm, residual median %.3f p90 %.3f px\n",
              c.cloud.size(), rms, max_err, c.matching.residual_median_px,
              c.matching.residual_p90_px);
}

// A wrong calibration: camera 1 believed 5 mm higher than it is. True matches then miss their
// epipolar lines by ~f * 5 / z = 1838 * 5 / 150 = 61 px (the statue's swapped cameras: 74 px),
// far beyond the 20 px default, so the pair is refused with the residual in the message.
TEST(CodeMatch, WrongCalibrationIsRejectedByTheEpipolarResidual) {
  const test::SyntheticCaptureOptions o = plane_options();
  Capture cap = render_stereo_capture(o, two_camera_rig());
  Eigen::Isometry3d& pose = cap.manifest.rig.cameras[1].device.dev_from_world;
  pose = pose * Eigen::Translation3d(0, -5.0, 0);  // centre moved to world y + 5 mm
  sl::ReconstructParams p;
  p.code_match.cell_px = 2.0;
  const sl::ReconstructResult r = sl::reconstruct(cap, p);
  EXPECT_FALSE(r.ok());
  ASSERT_EQ(r.cameras.size(), 1u);
  const sl::CameraCloud& c = r.cameras[0];
  EXPECT_EQ(c.cloud.count_valid(), 0u);
  EXPECT_GT(c.matching.residual_median_px, 40.0);
  EXPECT_LT(c.matching.residual_median_px, 90.0);
  EXPECT_NE(c.status.find("epipolar residual"), std::string::npos) << c.status;
}

// Distortion-free cameras: a pixel displaced by 5 px perpendicular to its epipolar line has
// residual 5 px, an exact projection ~0.
TEST(CodeMatch, EpipolarResidualIsThePointLineDistance) {
  Rig rig = two_camera_rig();
  const PosedDevice& a = rig.cameras[0].device;
  const PosedDevice& b = rig.cameras[1].device;
  const Eigen::Vector3d X(3.0, -2.0, 1.0);
  const Eigen::Vector2d ua = *a.project_world(X), ub = *b.project_world(X);
  EXPECT_LT(sl::epipolar_residual_px(a, ua, b, ub), 1e-6);
  const Eigen::Vector2d along = (*b.project_world(X + 10.0 * (X - a.centre_in_world())) - ub);
  const Eigen::Vector2d normal = Eigen::Vector2d(-along.y(), along.x()).normalized();
  EXPECT_NEAR(sl::epipolar_residual_px(a, ua, b, ub + 5.0 * normal), 5.0, 1e-6);
  EXPECT_NEAR(sl::epipolar_residual_px(a, ua, b, ub + 5.0 * along.normalized()), 0.0, 1e-6);
}

TEST(CodeMatch, OneCodedAxisCannotBeMatched) {
  sl::ProjectorMap m;
  m.width = 640;
  m.height = 480;
  m.has_up = true;
  const Rig rig = two_camera_rig();
  const sl::CodeMatchResult r =
      sl::match_codes(m, m, rig.cameras[0].device, rig.cameras[1].device, {});
  EXPECT_NE(r.status.find("both projector axes"), std::string::npos) << r.status;
}

TEST(CodeMatch, OneSelectedCameraIsRefusedByName) {
  Capture cap = render_stereo_capture(plane_options(), two_camera_rig());
  sl::ReconstructParams p;
  p.cameras = {"cam1"};
  try {
    (void)sl::reconstruct(cap, p);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at least 2 cameras (selected: 1)"), std::string::npos)
        << e.what();
  }
}
