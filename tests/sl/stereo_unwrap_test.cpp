// Stereo phase unwrapping (include/inspect3d/sl/stereo_unwrap.hpp) against simulator ground truth
// and against analytic phase maps.
#include "inspect3d/sl/stereo_unwrap.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "inspect3d/core/error.hpp"
#include "inspect3d/sim/renderer.hpp"
#include "inspect3d/sim/scenes.hpp"

namespace inspect3d::sl {
namespace {

constexpr double kTwoPi = 6.283185307179586476925;

/// Renders the SPU sequence on `scene` and decodes every camera's wrapped phase.
struct Rendered {
  std::vector<WrappedPhase> phases;
  sim::GroundTruthImages truth;  ///< cam0
};

Rendered render(const sim::Scene& scene, const Rig& rig, bool noise) {
  sim::RenderSettings rs;
  rs.noise = noise;
  rs.blur = noise;
  rs.rays_per_pixel = noise ? 2 : 1;
  rs.seed = 7;
  const SequenceSpec seq = spu_sequence();
  const sim::RenderResult rr = sim::render_capture(scene, rig, make_frames(seq), rs);
  Rendered out;
  for (size_t c = 0; c < rr.cameras.size(); ++c) {
    const std::vector<ImageF> frames = to_float_frames(rr.cameras[c].frames);
    DecodeParams dp;
    dp.sensor = rig.cameras[c].sensor;
    out.phases.push_back(decode_wrapped_phase(frames, seq, dp));
  }
  out.truth = rr.cameras[0].ground_truth;
  return out;
}

struct OrderCounts {
  size_t considered = 0, unwrapped = 0, correct = 0;
};

/// Unwrapped cam0 pixels whose absolute up is within p / 2 of the true up (order right).
OrderCounts count_orders(const StereoUnwrapResult& r, const Rendered& data, double p) {
  OrderCounts c;
  for (size_t i = 0; i < r.map.valid.pixels.size(); ++i) {
    const double up_true = data.truth.proj_uv[2 * i];
    if (!data.phases[0].valid.pixels[i] || !std::isfinite(up_true)) continue;
    ++c.considered;
    if (!r.map.valid.pixels[i]) continue;
    ++c.unwrapped;
    c.correct += std::abs(r.map.up.pixels[i] - up_true) < 0.5 * p;
  }
  return c;
}

TEST(StereoUnwrap, NoiseFreeSphereEveryUnwrappedPixelHasTheTrueOrder) {
  const Rig rig = spu_rig();
  const Rendered data = render(sim::make_sphere_scene({}), rig, false);
  const StereoUnwrapResult r = stereo_unwrap(data.phases, rig, spu_unwrap_params());
  ASSERT_TRUE(r.ok()) << r.status;
  const OrderCounts c = count_orders(r, data, spu_sequence().periods_px[0]);
  // Without noise the phase error is 8-bit quantization only (~0.01 rad), far inside the 0.5 rad
  // tolerance, so a wrong order can only win by aliasing in two cameras at once, which the
  // ratio test and ADC must prevent: no wrong order at all.
  EXPECT_EQ(c.correct, c.unwrapped);
  // Pixels lost: sphere rim (a checking camera sees past the silhouette) and occlusion-free
  // misses; the sphere faces every camera, so nearly all pixels must unwrap.
  EXPECT_GT(static_cast<double>(c.unwrapped) / c.considered, 0.97);
}

TEST(StereoUnwrap, NoisyPlaneHasAHighCorrectOrderFraction) {
  const Rig rig = spu_rig();
  sim::PlaneParams pp;
  pp.normal = Eigen::Vector3d(0.15, -0.1, 1.0).normalized();  // tilted, not facing any device
  pp.size = {60.0, 50.0};
  const Rendered data = render(sim::make_plane_scene(pp), rig, true);
  const StereoUnwrapResult r = stereo_unwrap(data.phases, rig, spu_unwrap_params());
  ASSERT_TRUE(r.ok()) << r.status;
  const OrderCounts c = count_orders(r, data, spu_sequence().periods_px[0]);
  // Shot + read noise give ~0.02-0.05 rad of phase noise on the matte plane, 10x below the
  // tolerance: wrong orders can only come from rare aliasing; the goal of the method is 99.5 %.
  EXPECT_GT(static_cast<double>(c.correct) / c.unwrapped, 0.995);
  EXPECT_GT(static_cast<double>(c.unwrapped) / c.considered, 0.95);
  // The map triangulates to the true surface (the accuracy itself is the experiment's job).
  const TriangulationResult t = triangulate(r.map, rig.cameras[0].device, rig.projector.device, {});
  EXPECT_TRUE(t.ok()) << t.status;
}

// ---- ADC on analytic phase maps --------------------------------------------------------------

/// A 2-camera rig whose checking camera sits at the projector's centre: every candidate on a
/// cam0 ray then lands on a surface point of the same projector column, so its phase agrees
/// exactly and the consistency check cannot tell candidates apart. Only the depth constraint can.
Rig blind_checker_rig() {
  Rig rig = spu_rig();
  rig.cameras.resize(2);
  for (RigCamera& c : rig.cameras) {  // 160 x 120 px over the same field: a fast test
    c.device.model.width = 160;
    c.device.model.height = 120;
    c.device.model.K << 625, 0, 79.5, 0, 625, 59.5, 0, 0, 1;
  }
  rig.cameras[1].device.dev_from_world = rig.projector.device.dev_from_world;
  rig.cameras[1].device.model.K(0, 0) = rig.cameras[1].device.model.K(1, 1) = 450;  // sees all
  return rig;
}

/// Exact wrapped phase of camera `cam` looking at the plane n . X = offset (world).
WrappedPhase analytic_phase(const Rig& rig, size_t cam, const Eigen::Vector3d& n, double offset,
                            ImageF* up_true = nullptr) {
  const PosedDevice& dev = rig.cameras[cam].device;
  const int w = dev.model.width, h = dev.model.height;
  const double p = spu_sequence().periods_px[0];
  WrappedPhase wp{w,
                  h,
                  Axis::X,
                  p,
                  ImageF(w, h, NAN),
                  ImageF(w, h, 60.0f),
                  ImageF(w, h, 100.0f),
                  ImageF(w, h, 0.01f),
                  ImageU8(w, h, 0),
                  ""};
  if (up_true) *up_true = ImageF(w, h, NAN);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      Eigen::Vector3d o, d;
      dev.ray_world({double(x), double(y)}, o, d);
      const Eigen::Vector3d X = o + (offset - n.dot(o)) / n.dot(d) * d;
      const auto uv = rig.projector.device.project_world(X);
      if (!uv || uv->x() < 0 || uv->x() > rig.projector.device.model.width - 0.5) continue;
      wp.phase(x, y) = static_cast<float>(std::fmod(kTwoPi * uv->x() / p, kTwoPi));
      wp.valid(x, y) = 1;
      if (up_true) (*up_true)(x, y) = static_cast<float>(uv->x());
    }
  }
  return wp;
}

TEST(StereoUnwrap, AdaptiveDepthConstraintResolvesCandidatesTheGlobalRangeAdmits) {
  const Rig rig = blind_checker_rig();
  const PosedDevice& cam0 = rig.cameras[0].device;
  // A plane perpendicular to cam0's axis at depth 250 mm: true depth 250 at every pixel.
  const Eigen::Vector3d n = cam0.dev_from_world.linear().row(2).transpose();
  const double offset = n.dot(cam0.centre_in_world()) + 250.0;
  ImageF up_true;
  const std::vector<WrappedPhase> phases = {analytic_phase(rig, 0, n, offset, &up_true),
                                            analytic_phase(rig, 1, n, offset)};
  // Depth of the next order's candidate (up + p) per pixel: ~4-5 mm farther, varying across the
  // field. The global range [249, median of those] admits it on about half the pixels.
  const double p = spu_sequence().periods_px[0];
  const Eigen::Isometry3d proj_from_cam =
      rig.projector.device.dev_from_world * cam0.dev_from_world.inverse();
  std::vector<double> next;
  for (int y = 0; y < 120; y += 4) {
    for (int x = 0; x < 160; x += 4) {
      if (!phases[0].valid(x, y)) continue;
      const Eigen::Vector3d d = cam0.model.ray({double(x), double(y)}).normalized();
      ProjectorObservation obs;
      obs.up = up_true(x, y) + p;
      const RaySolution s = solve_ray(proj_from_cam.translation(), proj_from_cam.linear() * d,
                                      rig.projector.device.model, obs, {});
      ASSERT_TRUE(s.valid());
      next.push_back(s.t * d.z());
    }
  }
  std::nth_element(next.begin(), next.begin() + next.size() / 2, next.end());
  StereoUnwrapParams params;
  params.z_min_mm = 249.0;
  params.z_max_mm = next[next.size() / 2];
  params.adc.neighbour_blocks = 20;  // one flat plane: every pixel may use the whole image
  params.adc.margin_mm = 1.5;        // < the ~4 mm order step: excludes the next order
  const StereoUnwrapResult r = stereo_unwrap(phases, rig, params);
  ASSERT_EQ(r.passes.size(), 2u);
  const StereoUnwrapStats& global = r.passes[0];
  const StereoUnwrapStats& adc = r.passes[1];
  // Global pass: two exactly consistent candidates on roughly half the pixels -> ambiguous.
  EXPECT_GT(global.ambiguous, global.phase_valid / 4);
  EXPECT_EQ(global.unwrapped + global.ambiguous, global.phase_valid);
  // ADC: the range [250 - 1.5, 250 + 1.5] from the unambiguous half leaves one candidate.
  EXPECT_EQ(adc.ambiguous, 0u);
  EXPECT_EQ(adc.unwrapped, adc.phase_valid);
  size_t wrong = 0;
  for (size_t i = 0; i < up_true.pixels.size(); ++i)
    if (r.map.valid.pixels[i]) wrong += !(std::abs(r.map.up.pixels[i] - up_true.pixels[i]) < 1e-3);
  EXPECT_EQ(wrong, 0u);
  // And with ADC off the global pass is the answer.
  params.adc.enabled = false;
  const StereoUnwrapResult off = stereo_unwrap(phases, rig, params);
  EXPECT_EQ(off.passes.size(), 1u);
  EXPECT_EQ(off.map.count_valid(), global.unwrapped);
}

TEST(StereoUnwrap, RejectsBadInput) {
  const Rig rig = spu_rig();
  WrappedPhase a;
  a.width = 640;
  a.height = 480;
  a.period_px = 19.0;
  a.phase = ImageF(640, 480, 0.0f);
  a.valid = ImageU8(640, 480, 1);
  a.sigma_phase = ImageF(640, 480, 0.01f);
  const StereoUnwrapParams p = spu_unwrap_params();
  // One camera: no stereo.
  Rig one = rig;
  one.cameras.resize(1);
  EXPECT_THROW((void)stereo_unwrap({a}, one, p), InputError);
  // Cameras that saw different sequences (period / axis).
  WrappedPhase b = a;
  b.period_px = 32.0;
  EXPECT_THROW((void)stereo_unwrap({a, b, a, a}, rig, p), InputError);
  WrappedPhase c = a;
  c.axis = Axis::Y;
  EXPECT_THROW((void)stereo_unwrap({a, a, c, a}, rig, p), InputError);
  // Phase map size differs from the rig camera.
  WrappedPhase d = a;
  d.width = 320;
  EXPECT_THROW((void)stereo_unwrap({a, a, a, d}, rig, p), InputError);
  // No depth range.
  EXPECT_THROW((void)stereo_unwrap({a, a, a, a}, rig, StereoUnwrapParams{}), InputError);
  // Nothing valid: a status, not an exception.
  WrappedPhase e = a;
  e.valid = ImageU8(640, 480, 0);
  const StereoUnwrapResult r = stereo_unwrap({e, e, e, e}, rig, p);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.map.count_valid(), 0u);
}

}  // namespace
}  // namespace inspect3d::sl
