// gray_phase boundary rule (src/sl/decode_gray_phase.cpp): a pixel within a fraction of a pixel
// of a Gray word boundary, whose phase noise puts it on the other side of the phase cut there,
// must not be moved by a whole period (before the rule, every camera-projector scan had a few
// such points 5-7 mm off the surface: experiment vdi2634's all-points flatness of 15 mm).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "inspect3d/sim/renderer.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect3d/sl/decode.hpp"
#include "inspect3d/sl/gray_code.hpp"
#include "inspect3d/sl/reconstruct.hpp"
#include "sl/reconstruct_fixture.hpp"
#include "sl/rendered_capture.hpp"
#include "synthetic_capture.hpp"

using namespace inspect3d;

TEST(GrayBoundary, TheWeakerSeparatingBitNamesTheBoundary) {
  // One pixel, 3 bits (LSB first) with complements: |d_b| = 100, 100, 100 except as set.
  float pos[3][1], neg[3][1];
  sl::GrayRows rows;
  rows.bits = 3;
  auto set = [&](int b, float d) {
    pos[b][0] = 100.0f + d / 2;
    neg[b][0] = 100.0f - d / 2;
    rows.pos[b] = pos[b];
    rows.neg[b] = neg[b];
  };
  for (int b = 0; b < 3; ++b) set(b, 100.0f);
  // Word 2: lower boundary 1|2 is bit ctz(2) = 1, upper 2|3 is bit ctz(3) = 0.
  set(0, 52.0f);  // the upper bit half mixed (the pixel a quarter pixel before that edge)
  EXPECT_EQ(sl::nearer_gray_boundary(2, 8, rows, 0, 100.0f, 10.0f), 1);
  set(0, 100.0f);
  set(1, -40.0f);  // the lower bit mixed (its sign does not matter, only |d|)
  EXPECT_EQ(sl::nearer_gray_boundary(2, 8, rows, 0, 100.0f, 10.0f), -1);
  set(1, 95.0f);  // a 5 DN difference is within the 10 DN margin: the bits cannot tell
  EXPECT_EQ(sl::nearer_gray_boundary(2, 8, rows, 0, 100.0f, 10.0f), 0);
  // Word 0 has no lower boundary in the code: it counts as max_diff, as strong as the strongest.
  set(0, 100.0f);
  set(1, 30.0f);  // bit 1 separates 1|2, not a boundary of word 0
  EXPECT_EQ(sl::nearer_gray_boundary(0, 8, rows, 0, 100.0f, 10.0f), 0);
  set(0, 30.0f);  // bit 0 separates 0|1, word 0's upper boundary
  EXPECT_EQ(sl::nearer_gray_boundary(0, 8, rows, 0, 100.0f, 10.0f), 1);
}

namespace {

size_t order_errors(const SequenceSpec& spec, const test::Synthetic& s, size_t* valid) {
  const sl::ProjectorMap m = sl::decode(test::synthesize(spec, s), spec);
  size_t wrong = 0;
  *valid = 0;
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      if (!m.valid(x, y)) continue;
      ++*valid;
      wrong += std::abs(m.up(x, y) - s.up(x, y)) > spec.periods_px[0] / 2;
    }
  return wrong;
}

}  // namespace

TEST(GrayBoundary, LowContrastNoisyCaptureHasNoOrderErrors) {
  // Low fringe contrast (B = 30 DN) and 2 DN noise: sigma_u ~ 0.24 px, so near every Gray edge
  // (which is half a pixel from the phase wrap) the phase often lands on the other side of the
  // cut while the Gray word is read right; the sharp (1 px ramp) edges leave the separating bit
  // only partly weak there. Before the boundary rule: hundreds of pixels a period off.
  for (unsigned seed : {7u, 8u}) {
    SequenceSpec spec = test::spec_for("gray_phase");
    spec.periods_px = {16.0};
    test::Synthetic s;
    s.gain = 60.0;
    s.noise_dn = 2.0;
    s.projector_bits = 8;
    s.seed = seed;
    size_t valid = 0;
    const size_t wrong = order_errors(spec, s, &valid);
    std::printf("seed %u: %zu valid, %zu order errors\n", seed, valid, wrong);
    EXPECT_EQ(wrong, 0u) << "seed " << seed;
    // Pixels the rule leaves undecoded (both boundary bits equally strong within 3 sigma of a
    // cut) are few: all but 2 % of the image decodes.
    EXPECT_GT(valid, 0.98 * s.width * s.height) << "seed " << seed;
  }
}

namespace {

struct Scan {
  Capture capture;
  sim::GroundTruthImages truth;
};

// The CLI's gray_phase sequence (4 steps, 32 px, Gray code with complements and references) on
// default_rig() at 640 x 480, as experiment vdi2634 --quick: noise, defocus, 1 ray per pixel.
Scan render_scan(const sim::Scene& scene, std::uint64_t seed) {
  Scan out;
  CaptureManifest& m = out.capture.manifest;
  m.rig = test::scaled_rig(640, 480);
  m.sequence.projector_width = m.rig.projector.device.model.width;
  m.sequence.projector_height = m.rig.projector.device.model.height;
  m.frames = make_frames(m.sequence);
  sim::RenderSettings rs;
  rs.seed = seed;
  rs.rays_per_pixel = 1;
  out.truth = test::render_into(out.capture, scene, rs).at(0);
  return out;
}

struct ScanErrors {
  size_t lit = 0, points = 0, far = 0, order = 0;
  double worst_mm = 0;
};

// Distances of the reconstructed points to the analytic surface (signed_distance), and decoded
// up against the renderer's true up at pixel centres that see the lit surface.
template <class Distance>
ScanErrors scan_errors(const Scan& s, Distance&& signed_distance) {
  sl::ReconstructParams p;
  p.colors = false;
  p.keep_maps = true;
  const sl::ReconstructResult r = sl::reconstruct(s.capture, p);
  EXPECT_TRUE(r.ok()) << r.status;
  ScanErrors e;
  if (!r.ok()) return e;
  const PointCloud& c = r.cameras[0].cloud;
  const sl::ProjectorMap& map = r.cameras[0].map;
  for (size_t i = 0; i < c.size(); ++i) {
    const bool lit = s.truth.mask.pixels[i] == 255;
    e.lit += lit;
    if (!c.is_valid(i)) continue;
    ++e.points;
    const double d = std::abs(signed_distance(c.origin + c.positions[i].cast<double>()));
    e.worst_mm = std::max(e.worst_mm, d);
    // 0.5 mm: 20x the noise (sigma ~ 0.02 mm) and 1/10 of what one period (32 px) moves a
    // point on this rig (~6.5 mm).
    e.far += d > 0.5;
    if (lit) e.order += std::abs(map.up.pixels[i] - s.truth.proj_uv[2 * i]) > 16.0;
  }
  return e;
}

}  // namespace

TEST(GrayBoundary, VirtualScansOfAPlaneAndASphereHaveNoPointOffTheSurface) {
  // Before the boundary rule these two scans had 2 and 8 points 4-7 mm off the surface (one
  // period), at pixels a quarter pixel from a Gray edge whose phase noise crossed the cut.
  const sim::PlaneParams plane;  // z = 0, 48 x 36 mm
  const sim::SphereParams sphere;
  const ScanErrors ep = scan_errors(render_scan(sim::make_plane_scene(plane), 100),
                                    [](const Eigen::Vector3d& q) { return q.z(); });
  const ScanErrors es = scan_errors(
      render_scan(sim::make_sphere_scene(sphere), 100),
      [&](const Eigen::Vector3d& q) { return (q - sphere.centre).norm() - sphere.radius; });
  for (const ScanErrors* e : {&ep, &es}) {
    std::printf("%s: %zu lit, %zu points, %zu > 0.5 mm, %zu order errors, worst %.3f mm\n",
                e == &ep ? "plane" : "sphere", e->lit, e->points, e->far, e->order, e->worst_mm);
    EXPECT_EQ(e->far, 0u);
    EXPECT_EQ(e->order, 0u);
    EXPECT_LT(e->worst_mm, 0.5);
    // Few lit pixels are left without a point: the rule leaves ~1e-4 of them undecoded; the
    // sphere's grazing rim (modulation below min_modulation_dn) costs it 3.6 %.
    EXPECT_GT(e->points, 0.95 * e->lit);
  }
}
