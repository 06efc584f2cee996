// Binocular phase matching (sl/phase_match.hpp) on the virtual scanner: a two-camera rig renders
// a sphere under a one-axis (x) 12-step gray_phase sequence; the pair is matched without the
// projector's calibration and compared with the camera-projector reconstruction of the same
// capture and with the renderer's ground truth.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <numbers>

#include "inspect3d/sim/renderer.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect3d/sl/code_match.hpp"
#include "inspect3d/sl/decode.hpp"
#include "inspect3d/sl/phase_match.hpp"
#include "inspect3d/sl/reconstruct.hpp"
#include "sl/reconstruct_fixture.hpp"
#include "sl/rendered_capture.hpp"

using namespace inspect3d;

namespace {

// default_rig() at 640x480 plus a second camera 40.5 deg to the right of the axis (136 mm
// baseline, as tests/sl/code_match_test.cpp), both with a little barrel distortion (~1 px at the
// corners) so the epipolar curves are curved in the images.
Rig sphere_rig() {
  Rig rig = test::two_camera_rig_640x480();
  rig.cameras[0].device.model.distortion = {-0.08, 0.0, 0.0, 0.0, 0.0};
  rig.cameras[1].device.model.distortion = {-0.05, 0.02, 0.0, 0.0, 0.0};
  return rig;
}

SequenceSpec x_phase_sequence() {
  SequenceSpec seq;  // gray_phase: Gray code + phase shift, axes {X}, period 32 px
  seq.steps = 12;
  seq.projector_width = 640;
  seq.projector_height = 480;
  return seq;
}

struct SphereCapture {
  Capture capture;
  sim::GroundTruthImages truth_a, truth_b;  ///< cam0, cam1
  sim::SphereParams sphere;
};

SphereCapture render_sphere(const SequenceSpec& sequence) {
  SphereCapture out;
  const sim::Scene scene = sim::make_sphere_scene(out.sphere);
  CaptureManifest& m = out.capture.manifest;
  m.rig = sphere_rig();
  m.sequence = sequence;
  m.frames = make_frames(m.sequence);
  sim::RenderSettings rs;  // noise, blur, 4 rays per pixel
  rs.seed = 11;
  const std::vector<sim::GroundTruthImages> truth = test::render_into(out.capture, scene, rs);
  out.truth_a = truth.at(0);
  out.truth_b = truth.at(1);
  return out;
}

const SphereCapture& sphere_capture() {
  static const SphereCapture c = render_sphere(x_phase_sequence());
  return c;
}

struct SphereFit {
  Eigen::Vector3d centre;
  double radius = 0, rms = 0;
};

// Algebraic fit |p|^2 = 2 c.p + k (linear), then Gauss-Newton on |p - c| - r (as
// apps/inspect3d/experiments/exp_common_fit.cpp, without the trimming).
SphereFit fit_sphere(const std::vector<Eigen::Vector3d>& pts) {
  Eigen::Matrix4d AtA = Eigen::Matrix4d::Zero();
  Eigen::Vector4d Atb = Eigen::Vector4d::Zero();
  for (const Eigen::Vector3d& p : pts) {
    const Eigen::Vector4d a(2 * p.x(), 2 * p.y(), 2 * p.z(), 1.0);
    AtA += a * a.transpose();
    Atb += a * p.squaredNorm();
  }
  const Eigen::Vector4d x = AtA.ldlt().solve(Atb);
  SphereFit f{x.head<3>(), std::sqrt(x(3) + x.head<3>().squaredNorm()), 0.0};
  for (int it = 0; it < 10; ++it) {
    Eigen::Matrix4d JtJ = Eigen::Matrix4d::Zero();
    Eigen::Vector4d Jte = Eigen::Vector4d::Zero();
    for (const Eigen::Vector3d& p : pts) {
      const Eigen::Vector3d d = p - f.centre;
      Eigen::Vector4d j;
      j << -d / d.norm(), -1.0;
      JtJ += j * j.transpose();
      Jte += j * (d.norm() - f.radius);
    }
    const Eigen::Vector4d step = -JtJ.ldlt().solve(Jte);
    f.centre += step.head<3>();
    f.radius += step(3);
  }
  double sum2 = 0;
  for (const Eigen::Vector3d& p : pts) sum2 += std::pow((p - f.centre).norm() - f.radius, 2);
  f.rms = std::sqrt(sum2 / static_cast<double>(pts.size()));
  return f;
}

Eigen::Vector3d truth_xyz(const sim::GroundTruthImages& t, size_t i) {
  return {t.xyz[3 * i], t.xyz[3 * i + 1], t.xyz[3 * i + 2]};
}

struct CloudFigures {
  size_t points = 0;
  SphereFit fit;
  double radius_error_um = 0;
  size_t interior = 0;      ///< points whose 3x3 neighbours are valid and lit (for the ratio)
  double error_rms_mm = 0;  ///< along camera A's ray against the ground truth, interior
  double sigma_rms_mm = 0;  ///< predicted "uncertainty", same points
  /// The fit's residuals against the uncertainty projected on the sphere normal, same points.
  double fit_residual_rms_mm = 0, sigma_normal_rms_mm = 0;
  [[nodiscard]] double ratio() const { return error_rms_mm / sigma_rms_mm; }
  [[nodiscard]] double fit_ratio() const { return fit_residual_rms_mm / sigma_normal_rms_mm; }
};

bool interior(const PointCloud& c, const sim::GroundTruthImages& t, int x, int y) {
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int xx = x + dx, yy = y + dy;
      if (xx < 0 || yy < 0 || xx >= c.width || yy >= c.height) return false;
      const size_t j = static_cast<size_t>(yy) * c.width + xx;
      if (!c.is_valid(j) || t.mask.pixels[j] != 255) return false;
    }
  return true;
}

// Sphere fit on every valid point; error along A's ray against the true surface point of A's
// pixel centre (the renderer's xyz) on interior points: silhouette pixels mix sphere and
// background, a bias the noise model does not describe.
CloudFigures figures(const PointCloud& c, const PosedDevice& a, const SphereCapture& sc) {
  CloudFigures f;
  std::vector<Eigen::Vector3d> pts;
  const ScalarField* unc = c.scalar("uncertainty");
  double e2 = 0, s2 = 0;
  std::vector<std::pair<size_t, Eigen::Vector3d>> inner;  // index, ray direction
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      const size_t i = static_cast<size_t>(y) * c.width + x;
      if (!c.is_valid(i)) continue;
      const Eigen::Vector3d p = c.positions[i].cast<double>();
      pts.push_back(p);
      if (!interior(c, sc.truth_a, x, y)) continue;
      const Eigen::Vector3d truth = truth_xyz(sc.truth_a, i);
      Eigen::Vector3d o, d;
      a.ray_world({x, y}, o, d);
      e2 += std::pow((p - truth).dot(d), 2);
      s2 += std::pow(unc->values[i], 2);
      ++f.interior;
      inner.emplace_back(i, d);
    }
  f.points = pts.size();
  if (pts.size() < 10 || f.interior == 0) return f;
  f.fit = fit_sphere(pts);
  f.radius_error_um = (f.fit.radius - sc.sphere.radius) * 1e3;
  f.error_rms_mm = std::sqrt(e2 / static_cast<double>(f.interior));
  f.sigma_rms_mm = std::sqrt(s2 / static_cast<double>(f.interior));
  double r2 = 0, n2 = 0;
  for (const auto& [i, d] : inner) {
    const Eigen::Vector3d off = c.positions[i].cast<double>() - f.fit.centre;
    r2 += std::pow(off.norm() - f.fit.radius, 2);
    n2 += std::pow(unc->values[i] * d.dot(off.normalized()), 2);
  }
  f.fit_residual_rms_mm = std::sqrt(r2 / static_cast<double>(inner.size()));
  f.sigma_normal_rms_mm = std::sqrt(n2 / static_cast<double>(inner.size()));
  return f;
}

void print(const char* name, const CloudFigures& f) {
  std::printf(
      "%s: %zu points, radius error %.2f um, fit rms %.2f um, interior %zu: error rms "
      "%.2f um, predicted %.2f um, ratio %.3f; fit residual %.2f um, predicted along the normal "
      "%.2f um, ratio %.3f\n",
      name, f.points, f.radius_error_um, f.fit.rms * 1e3, f.interior, f.error_rms_mm * 1e3,
      f.sigma_rms_mm * 1e3, f.ratio(), f.fit_residual_rms_mm * 1e3, f.sigma_normal_rms_mm * 1e3,
      f.fit_ratio());
}

// cam0's lit pixels whose surface point cam1 sees lit at the nearest pixel (same point within
// 0.1 mm, i.e. not occluded): what a perfect matcher could match.
size_t covisible(const SphereCapture& sc, const PosedDevice& b) {
  size_t n = 0;
  const sim::GroundTruthImages &ta = sc.truth_a, &tb = sc.truth_b;
  for (size_t i = 0; i < ta.mask.pixels.size(); ++i) {
    if (ta.mask.pixels[i] != 255) continue;
    const Eigen::Vector3d X = truth_xyz(ta, i);
    const auto uv = b.project_world(X);
    if (!uv) continue;
    const long x = std::lround(uv->x()), y = std::lround(uv->y());
    if (x < 0 || y < 0 || x >= tb.width || y >= tb.height) continue;
    const size_t j = static_cast<size_t>(y) * tb.width + x;
    n += tb.mask.pixels[j] == 255 && (truth_xyz(tb, j) - X).norm() < 0.1;
  }
  return n;
}

sl::ProjectorMap decode_camera(const Capture& cap, size_t c) {
  return sl::decode(cap.frames[c], cap.manifest.sequence,
                    sl::decode_params_for(cap, c, sl::ReconstructParams{}));
}

}  // namespace

// The camera-projector result of the same capture is the reference. Binocular: two noisy codes
// enter each match (x sqrt(2) in code noise), but the camera-camera angle is 54 deg against 27
// deg camera-projector (about half the depth change per code px), so the fit RMS must come out
// below the camera-projector one (measured, seed 11: 4.3 um against 10.0 um). Radius: the fit's
// statistical error is ~rms / sqrt(N) ~ 0.02 um, so what is left is systematic (rendering:
// defocus, pixel integration; camera-projector 3.0 um, binocular 1.2 um measured); 5 um fails a
// sub-pixel bias of ~0.05 px along the epipolar lines. Uncertainty: the issue asks for 20 %.
// Measured ratio 1.18: noise-free, the same capture has 4.2 um RMS error (camera-projector
// 8.2 um) from the renderer's deterministic effects, and sqrt(6.2^2 + 4.2^2) = 7.5 um is the
// observed 7.3 um: the noise part is predicted right, the excess is not noise.
TEST(PhaseMatchSim, OneAxisSphereMatchesTheCameraProjectorResult) {
  const SphereCapture& sc = sphere_capture();
  const Capture& cap = sc.capture;
  const PosedDevice& a = cap.manifest.rig.cameras[0].device;
  const PosedDevice& b = cap.manifest.rig.cameras[1].device;
  sl::ReconstructParams rp;
  rp.cameras = {"cam0"};
  const sl::ReconstructResult cp = sl::reconstruct(cap, rp);
  ASSERT_TRUE(cp.ok()) << cp.status;
  const CloudFigures ref = figures(cp.cameras[0].cloud, a, sc);
  print("camera-projector", ref);

  sl::PhaseMatchParams p;  // no projector calibration is used below
  p.min_range_mm = 100.0;
  p.max_range_mm = 200.0;
  const sl::PhaseMatchResult r =
      sl::match_phase(decode_camera(cap, 0), decode_camera(cap, 1), a, b, p);
  ASSERT_TRUE(r.ok()) << r.status;
  const CloudFigures bi = figures(r.cloud, a, sc);
  print("binocular", bi);
  std::printf(
      "binocular stats: valid %zu, matched %zu, no crossing %zu, ambiguous %zu, jump %zu, "
      "left-right %zu (median %.3f px, p90 %.3f px), geometry %zu\n",
      r.stats.valid_a, r.stats.matched, r.stats.no_crossing, r.stats.ambiguous,
      r.stats.rejected_jump, r.stats.rejected_consistency, r.stats.consistency_median_px,
      r.stats.consistency_p90_px, r.stats.rejected_geometry);
  const size_t both = covisible(sc, b);
  std::printf("co-visible pixels of cam0: %zu\n", both);
  // Lost beyond what cam1 cannot see: the sphere's rim in either camera (stencils leave the
  // valid region; 1-2 px wide rings) and left-right rejects: measured 1-2 %.
  EXPECT_GT(static_cast<double>(bi.points), 0.95 * static_cast<double>(both));
  EXPECT_LE(bi.points, both);
  EXPECT_LT(std::abs(bi.radius_error_um), 5.0);
  EXPECT_LT(bi.fit.rms, ref.fit.rms);
  // The first-order uncertainty predicts the scatter within 20 % (issue 10).
  EXPECT_GT(bi.ratio(), 0.8);
  EXPECT_LT(bi.ratio(), 1.25);
  // The same against the fit's residuals, the uncertainty projected on the sphere normal
  // (measured 1.11; camera-projector 1.02): the fit absorbs part of the rendering bias.
  EXPECT_GT(bi.fit_ratio(), 0.8);
  EXPECT_LT(bi.fit_ratio(), 1.25);
}

// The same capture with the projector marked uncalibrated goes through sl::reconstruct's
// camera-camera path: a phase code is matched per pixel (organized cloud, the same points as the
// direct call), not per projector cell (which would refuse a one-axis code).
TEST(PhaseMatchSim, ReconstructMatchesPhaseCodesPerPixel) {
  const SphereCapture& sc = sphere_capture();
  Capture cap = sc.capture;
  cap.manifest.rig.projector.calibrated = false;
  sl::ReconstructParams rp;
  rp.phase_match.min_range_mm = 100.0;
  rp.phase_match.max_range_mm = 200.0;
  const sl::ReconstructResult r = sl::reconstruct(cap, rp);
  ASSERT_TRUE(r.ok()) << r.status;
  ASSERT_EQ(r.cameras.size(), 1u);
  const sl::CameraCloud& c = r.cameras[0];
  EXPECT_EQ(c.partner, "cam1");
  EXPECT_TRUE(c.phase_matched);
  EXPECT_TRUE(c.cloud.organized());
  EXPECT_EQ(c.cloud.width, 640);
  const sl::PhaseMatchResult direct = sl::match_phase(
      decode_camera(cap, 0), decode_camera(cap, 1), cap.manifest.rig.cameras[0].device,
      cap.manifest.rig.cameras[1].device, rp.phase_match);
  EXPECT_EQ(c.cloud.count_valid(), direct.stats.matched);
  EXPECT_EQ(c.stats.triangulated, direct.stats.matched);
  EXPECT_TRUE(c.cloud.has_colors());
  EXPECT_NE(c.cloud.scalar("uncertainty"), nullptr);
}

// Both axes coded (the only phase capture the cell-centroid matcher accepts): per-pixel matching
// against sl::match_codes on the same maps. The centroid of a cell's pixels is exact only to the
// sampling of the cell's border (sl/code_match.hpp), the per-pixel match to the phase noise, so
// the per-pixel cloud must be both denser and less noisy: this is why reconstruct uses it for
// phase codes. Measured (seed 11): per pixel 67441 points, fit rms 4.3 um; cells of 1 px 45307
// points, 19.8 um; cells of 2 px 15080 points, 14.8 um. (The x frames and their noise are those
// of the one-axis capture, and y agrees at every match, so the per-pixel cloud is the one-axis
// one.)
TEST(PhaseMatchSim, TwoAxisPhasePerPixelBeatsCellCentroids) {
  SequenceSpec seq = x_phase_sequence();
  seq.axes = {Axis::X, Axis::Y};
  const SphereCapture sc = render_sphere(seq);
  const Capture& cap = sc.capture;
  const PosedDevice& a = cap.manifest.rig.cameras[0].device;
  const PosedDevice& b = cap.manifest.rig.cameras[1].device;
  const sl::ProjectorMap ma = decode_camera(cap, 0), mb = decode_camera(cap, 1);
  sl::PhaseMatchParams p;
  p.min_range_mm = 100.0;
  p.max_range_mm = 200.0;
  const sl::PhaseMatchResult pixel = sl::match_phase(ma, mb, a, b, p);
  ASSERT_TRUE(pixel.ok()) << pixel.status;
  EXPECT_EQ(pixel.stats.axis, Axis::X);  // x changes faster along the near-horizontal lines
  const CloudFigures fp = figures(pixel.cloud, a, sc);
  print("two-axis per pixel", fp);
  for (double cell : {1.0, 2.0}) {
    sl::CodeMatchParams cp;
    cp.cell_px = cell;
    const sl::CodeMatchResult cells = sl::match_codes(ma, mb, a, b, cp);
    ASSERT_TRUE(cells.ok()) << cells.status;
    const std::vector<Eigen::Vector3d> pts = [&] {
      std::vector<Eigen::Vector3d> v;
      for (const sl::CodeMatch& m : cells.matches) v.push_back(m.point);
      return v;
    }();
    const SphereFit fc = fit_sphere(pts);
    std::printf("two-axis cells of %.0f px: %zu points, radius error %.2f um, fit rms %.2f um\n",
                cell, pts.size(), (fc.radius - sc.sphere.radius) * 1e3, fc.rms * 1e3);
    EXPECT_GT(fp.points, pts.size());
    EXPECT_LT(fp.fit.rms, fc.rms);
  }
}
