// The simulated IR camera and the whole simulation: fiducials where they project, NETD noise of
// the stated sigma, determinism across threads, and the analysis chain finding a simulated hole.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "inspect3d/thermo/analyze.hpp"
#include "inspect3d/thermo/sim_thermogram.hpp"

using namespace inspect3d::thermo;

namespace {

Plate test_plate() {
  Plate p = make_plate(thermal_material("pmma"), 60.0, 45.0, 3.0);
  p.holes.push_back({40.0, 22.0, 8.0, 0.8});
  p.fiducials.push_back({14.0, 14.0});
  return p;
}

ThermalSimParams test_params(double netd, int threads) {
  ThermalSimParams s;
  s.grid.dx_mm = 0.5;
  s.camera.width = 120;
  s.camera.height = 96;
  s.camera.frame_rate_hz = 5.0;
  s.camera.frames = 100;
  s.camera.netd_k = netd;
  s.threads = threads;
  return s;
}

const ThermalSimResult& clean() {
  static const ThermalSimResult r = simulate_thermogram(test_plate(), test_params(0.0, 0));
  return r;
}

}  // namespace

TEST(SimCamera, ThermogramIsValidAndKeepsTheEnergy) {
  const ThermalSimResult& r = clean();
  EXPECT_NO_THROW(validate(r.thermogram, "simulated"));
  EXPECT_EQ(r.thermogram.width, 120);
  EXPECT_EQ(r.thermogram.frames(), 100);
  EXPECT_DOUBLE_EQ(r.thermogram.times_s.front(), 0.2);
  EXPECT_NEAR(r.stored_energy_j / r.absorbed_energy_j, 1.0, 1e-9);  // adiabatic faces
  // Default pose: the image shows the plate less 1 mm on the limiting side (43 mm over 96 px).
  EXPECT_NEAR(r.thermogram.pixel_mm, 43.0 / 96, 1e-6);
}

TEST(SimCamera, FiducialRingsShowDarkAroundTheirProjectedCentre) {
  const ThermalSimResult& r = clean();
  ASSERT_EQ(r.fiducials.size(), 1u);
  ASSERT_TRUE(r.fiducials[0].in_image);
  const Eigen::Vector2d c = r.fiducials[0].centre_px;
  const Thermogram& t = r.thermogram;
  const int k = 10;
  const Eigen::Vector2d s = *r.camera.project_world(Eigen::Vector3d(5.0, 38.0, 0.0));  // sound
  const double sound = t.at(static_cast<int>(s.x()), static_cast<int>(s.y()), k) - 293.15;
  ASSERT_GT(sound, 1.0);
  // Darkness-weighted centroid over a window centred on the rounded truth: a misplaced ring
  // (pose, y flip, half-pixel offset) moves it.
  const int half = static_cast<int>(std::ceil(7.0 / t.pixel_mm));
  double sw = 0.0, sx = 0.0, sy = 0.0;
  for (int y = static_cast<int>(c.y()) - half; y <= static_cast<int>(c.y()) + half + 1; ++y)
    for (int x = static_cast<int>(c.x()) - half; x <= static_cast<int>(c.x()) + half + 1; ++x) {
      const double dark = std::max(0.0, sound - (t.at(x, y, k) - 293.15));
      sw += dark, sx += dark * x, sy += dark * y;
    }
  ASSERT_GT(sw, 0.0);
  std::printf("[ figure ] fiducial darkness centroid off by (%.3f, %.3f) px\n", sx / sw - c.x(),
              sy / sw - c.y());
  // The rings are 1.8 px wide, sampled 3 x 3 per pixel: their centroid is symmetric to ~0.1 px.
  EXPECT_NEAR(sx / sw, c.x(), 0.15);
  EXPECT_NEAR(sy / sw, c.y(), 0.15);
  // On a ring the camera reads emissivity 0.1 / 0.95 of the rise (and the foil absorbs less).
  const double on_ring = t.at(static_cast<int>(std::lround(c.x() + 6.0 / t.pixel_mm)),
                              static_cast<int>(std::lround(c.y())), k) -
                         293.15;
  EXPECT_LT(on_ring, 0.3 * sound);
}

TEST(SimCamera, NoiseHasTheNetdSigmaAndDoesNotDependOnThreads) {
  const ThermalSimResult a = simulate_thermogram(test_plate(), test_params(0.05, 1));
  const ThermalSimResult b = simulate_thermogram(test_plate(), test_params(0.05, 2));
  ASSERT_EQ(a.thermogram.values.size(), clean().thermogram.values.size());
  EXPECT_EQ(a.thermogram.values, b.thermogram.values);  // bit for bit
  double sum = 0.0, sum2 = 0.0;
  const size_t n = a.thermogram.values.size();
  for (size_t i = 0; i < n; ++i) {
    const double d = a.thermogram.values[i] - clean().thermogram.values[i];
    sum += d, sum2 += d * d;
  }
  const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
  // 1.15 M samples: the sample sigma is within 0.2 % (3 standard errors) of 0.05; float
  // rounding of ~300 K values adds 1e-5 K.
  EXPECT_NEAR(sigma, 0.05, 0.05 * 0.003);
  EXPECT_NEAR(mean, 0.0, 3 * 0.05 / std::sqrt(n));
}

TEST(SimCamera, AnalysisChainFindsTheSimulatedHole) {
  const ThermalSimResult r = simulate_thermogram(test_plate(), test_params(0.02, 0));
  AnalyzeParams p;
  p.diffusivity_mm2_s = thermal_material("pmma").diffusivity_z_mm2_s();
  p.background.margin_px = 4;
  const Analysis a = analyze(r.thermogram, p);
  const Eigen::Vector2d hole = r.hole_px[0];
  bool found = false;
  for (const FlawReport& f : a.flaws)
    if (std::hypot(f.flaw.centroid_x - hole.x(), f.flaw.centroid_y - hole.y()) < 2.0) {
      found = true;
      std::printf("[ figure ] hole found at %.2f px from truth, %d px, depth %.2f mm (0.8)\n",
                  std::hypot(f.flaw.centroid_x - hole.x(), f.flaw.centroid_y - hole.y()),
                  f.flaw.area_px, f.depth_mm);
    }
  EXPECT_TRUE(found) << a.flaws.size() << " flaws, " << a.segmentation.reason;
}

namespace {

/// Image centroid of the rings' area seen by `cam` (brute force: 0.02 mm samples on the
/// plate, each weighted by its image area, |det| of the projection's Jacobian).
Eigen::Vector2d ring_image_centroid(const inspect3d::PosedDevice& cam, const Fiducial& f) {
  const double h = 0.02, reach = f.outer_radius_mm + f.ring_width_mm;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double area = 0.0;
  const auto uv = [&](double x, double y) { return *cam.project_world({x, y, 0.0}); };
  for (double y = f.y_mm - reach; y <= f.y_mm + reach; y += h)
    for (double x = f.x_mm - reach; x <= f.x_mm + reach; x += h) {
      if (!f.covers(x, y)) continue;
      const Eigen::Vector2d p = uv(x, y), px = uv(x + h, y) - p, py = uv(x, y + h) - p;
      const double a = std::abs(px.x() * py.y() - px.y() * py.x());
      sum += a * p, area += a;
    }
  return sum / area;
}

}  // namespace

TEST(SimCamera, TiltedDistortedCameraSeesTheFiducialWhereItProjects) {
  Plate plate = test_plate();
  plate.fiducials[0].x_mm = plate.fiducials[0].y_mm = 8.0;  // near a corner of the view
  ThermalSimParams s = test_params(0.0, 0);
  s.camera.frames = 12;
  s.camera.use_device = true;
  inspect3d::PosedDevice& cam = s.camera.device;
  cam.model.width = 120;
  cam.model.height = 96;
  cam.model.K << 250, 0, 61.3, 0, 250, 46.8, 0, 0, 1;  // a wide lens: 0.55 mm/px at 140 mm
  cam.model.distortion = {-0.6, 0.2, 0.001, -0.0005, 0.0};
  // 20 degrees off the normal, 140 mm from the plate centre.
  const Eigen::Vector3d target(30.0, 22.5, 0.0);
  const Eigen::Vector3d from =
      target + 140.0 * Eigen::Vector3d(-std::sin(0.35), 0.0, -std::cos(0.35));
  cam.dev_from_world = inspect3d::look_at(from, target, Eigen::Vector3d(0, 1, 0));
  const ThermalSimResult r = simulate_thermogram(plate, s);
  ASSERT_TRUE(r.fiducials[0].in_image);
  const Eigen::Vector2d c = r.fiducials[0].centre_px;
  EXPECT_NEAR((c - *cam.project_world(Eigen::Vector3d(8.0, 8.0, 0.0))).norm(), 0.0, 1e-9);
  // Darkness-weighted centroid within 13 px of the centre (the outer ring's edge is at 6.5 mm,
  // the plate's at 8 mm) at frame 10.
  const Thermogram& t = r.thermogram;
  const Eigen::Vector2d sp = *cam.project_world(Eigen::Vector3d(28.0, 30.0, 0.0));  // sound
  const double sound = t.at(static_cast<int>(sp.x()), static_cast<int>(sp.y()), 10) - 293.15;
  double sw = 0.0, sx = 0.0, sy = 0.0;
  for (int y = 0; y < t.height; ++y)
    for (int x = 0; x < t.width; ++x) {
      if (std::hypot(x - c.x(), y - c.y()) > 13.0) continue;
      const double dark = std::max(0.0, sound - (t.at(x, y, 10) - 293.15));
      sw += dark, sx += dark * x, sy += dark * y;
    }
  ASSERT_GT(sw, 0.0);
  // Under this much barrel distortion the rings' image centroid is not the projected centre
  // (the far side of the rings is squeezed more); compare with the brute-force centroid of the
  // rings' image instead, and check that ignoring the lens would be caught.
  const Eigen::Vector2d want = ring_image_centroid(cam, plate.fiducials[0]);
  inspect3d::PosedDevice pinhole = cam;
  pinhole.model.distortion = {};
  const Eigen::Vector2d no_lens = ring_image_centroid(pinhole, plate.fiducials[0]);
  std::printf(
      "[ figure ] tilted lens: ring centroid off %.3f px from the brute-force image "
      "centroid, %.3f px from the projected centre; without the lens model: %.2f px\n",
      std::hypot(sx / sw - want.x(), sy / sw - want.y()),
      std::hypot(sx / sw - c.x(), sy / sw - c.y()), (want - no_lens).norm());
  ASSERT_GT((want - no_lens).norm(), 1.0);
  // Pixels integrate 3 x 3 samples of a bilinear 0.5 mm grid: a ring 1.8 px wide keeps its
  // centroid to ~0.1 px; the darkness is near uniform over the ring.
  EXPECT_NEAR(sx / sw, want.x(), 0.15);
  EXPECT_NEAR(sy / sw, want.y(), 0.15);
}
