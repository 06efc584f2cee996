// The ray caster on every Embree instruction set this CPU supports (sse4.2, avx, avx2, avx512):
// geometry and occlusion against analytic answers, and rendered frames bit for bit against the
// widest ISA. Below AVX-512, Embree splits 16-ray packets into narrower ones and reads every lane
// (Debian's build asserts on them), so an AVX-512 CI machine would never exercise those paths
// unless they are forced here; on an AVX2 machine the avx512 case is skipped.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/pattern.hpp"
#include "inspect3d/sim/raycaster.hpp"
#include "inspect3d/sim/renderer.hpp"
#include "sim/sim_test_util.hpp"

using namespace inspect3d;
using namespace simtest;

namespace {

// A plane mesh at z = 0 (the triangle path that aborted on AVX2) and a ball above it.
const Eigen::Vector3d kBall(3.0, -2.0, 20.0);
constexpr double kRadius = 8.0;

sim::Scene plane_and_ball() {
  sim::Scene s = flat_plane_scene(matte(0.8));
  s.spheres.push_back({"ball", kBall, kRadius, matte(0.8)});
  return s;
}

// Nearest analytic hit of the ray o + t d (unit d, pointing down) with the ball or the plane.
double analytic_t(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const Eigen::Vector3d oc = o - kBall;
  const double b = oc.dot(d), disc = b * b - (oc.squaredNorm() - kRadius * kRadius);
  if (disc >= 0.0 && -b - std::sqrt(disc) > 0.0) return -b - std::sqrt(disc);
  return -o.z() / d.z();
}

// True when the segment p -> p + t d, t in (0, tfar), crosses the ball.
bool analytic_blocked(const Eigen::Vector3d& p, const Eigen::Vector3d& d, double tfar) {
  const double t = std::clamp((kBall - p).dot(d), 0.0, tfar);
  return (p + t * d - kBall).norm() < kRadius;
}

// Pseudo-random but reproducible numbers in [-1, 1).
double jitter(int i, int k) { return std::sin(12.9898 * i + 78.233 * k) * 0.999; }

sim::RenderSettings settings(const std::string& isa) {
  sim::RenderSettings s;
  s.rays_per_pixel = 4;
  s.embree_isa = isa;
  return s;
}

}  // namespace

class EmbreeIsa : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    const auto supported = sim::embree_isas_supported();
    if (std::find(supported.begin(), supported.end(), GetParam()) == supported.end())
      GTEST_SKIP() << "this CPU lacks " << GetParam();
  }
};

// Packets of every fill level 1..16 (so inactive lanes come in every position), rays spread over
// the ball and the plane. The hit is refined in double, so 1e-6 mm is far above the refinement's
// error and far below a wrong primitive or a lost ray.
TEST_P(EmbreeIsa, PacketHitsMatchTheAnalyticIntersection) {
  const sim::Scene scene = plane_and_ball();
  const sim::Raycaster rc(scene, {GetParam()});
  int ball_hits = 0, plane_hits = 0;
  for (int count = 1; count <= sim::kPacketSize; ++count) {
    for (int rep = 0; rep < 20; ++rep) {
      Eigen::Vector3d o[sim::kPacketSize], d[sim::kPacketSize];
      sim::SurfaceHit hits[sim::kPacketSize];
      for (int i = 0; i < count; ++i) {
        const int n = 100 * count + 16 * rep + i;
        o[i] = Eigen::Vector3d(20 * jitter(n, 1), 20 * jitter(n, 2), 100.0);
        d[i] = Eigen::Vector3d(0.1 * jitter(n, 3), 0.1 * jitter(n, 4), -1.0).normalized();
      }
      rc.intersect_packet(count, o, d, hits, rep % 2 == 0);
      for (int i = 0; i < count; ++i) {
        ASSERT_TRUE(hits[i].hit()) << "count " << count << " lane " << i;
        EXPECT_NEAR(hits[i].t, analytic_t(o[i], d[i]), 1e-6) << "count " << count << " lane " << i;
        (hits[i].object == 0 ? plane_hits : ball_hits)++;
      }
    }
  }
  EXPECT_GT(ball_hits, 200);  // the ball covers ~1/3 of the 40 x 40 mm spread
  EXPECT_GT(plane_hits, 200);
}

// Shadow rays from plane points to a light, with every other ray switched off, short segments
// that end before the ball, and a non-finite ray that must be ignored rather than traced.
TEST_P(EmbreeIsa, OcclusionMatchesTheAnalyticSegmentTest) {
  const sim::Scene scene = plane_and_ball();
  const sim::Raycaster rc(scene, {GetParam()});
  const Eigen::Vector3d light(10.0, 5.0, 120.0);
  int blocked = 0, free = 0;
  for (int rep = 0; rep < 200; ++rep) {
    const int count = 1 + rep % sim::kPacketSize;
    Eigen::Vector3d o[sim::kPacketSize], d[sim::kPacketSize];
    double tfar[sim::kPacketSize];
    bool active[sim::kPacketSize], occluded[sim::kPacketSize];
    for (int i = 0; i < count; ++i) {
      const int n = 16 * rep + i;
      o[i] = Eigen::Vector3d(25 * jitter(n, 5), 25 * jitter(n, 6), 1e-3);
      d[i] = (light - o[i]).normalized();
      tfar[i] = (light - o[i]).norm() * (i % 3 == 0 ? 0.05 : 1.0);  // 0.05: ends below the ball
      active[i] = (i + rep) % 2 == 0;
    }
    if (count > 2) o[2].x() = std::numeric_limits<double>::quiet_NaN();
    rc.occluded_packet(count, o, d, tfar, active, occluded);
    for (int i = 0; i < count; ++i) {
      const bool expected =
          active[i] && std::isfinite(o[i].x()) && analytic_blocked(o[i], d[i], tfar[i]);
      EXPECT_EQ(occluded[i], expected) << "rep " << rep << " lane " << i;
      (expected ? blocked : free)++;
    }
  }
  EXPECT_GT(blocked, 50);
  EXPECT_GT(free, 500);
}

// Frames rendered with this ISA equal, bit for bit, those of the default (widest) ISA: sub-pixel
// jitter, lighting, shadows, defocus-free shading and noise all follow from the refined hits, so
// an ISA may change speed, never the capture. The radiometry itself is checked analytically in
// radiometry_test.cpp on the default ISA.
TEST_P(EmbreeIsa, FramesAreIdenticalToTheWidestIsa) {
  const sim::Scene scene = plane_and_ball();
  const Rig rig = small_rig({60, 0, 140});
  SequenceSpec seq;
  seq.projector_width = rig.projector.device.model.width;
  seq.projector_height = rig.projector.device.model.height;
  const std::vector<FrameSpec> frames = make_frames(seq);
  const auto widest = sim::embree_isas_supported().back();
  const sim::RenderResult ref = sim::render_capture(scene, rig, frames, settings(widest));
  const sim::RenderResult got = sim::render_capture(scene, rig, frames, settings(GetParam()));
  ASSERT_EQ(got.cameras[0].frames.size(), frames.size());
  for (size_t f = 0; f < frames.size(); ++f)
    EXPECT_TRUE(got.cameras[0].frames[f].pixels == ref.cameras[0].frames[f].pixels)
        << "frame " << f;
  EXPECT_TRUE(got.cameras[0].ground_truth.mask.pixels == ref.cameras[0].ground_truth.mask.pixels);
  EXPECT_EQ(got.shadow_rays, ref.shadow_rays);
}

INSTANTIATE_TEST_SUITE_P(Isas, EmbreeIsa, ::testing::ValuesIn(sim::embree_isa_names()),
                         [](const auto& info) {
                           std::string n = info.param;
                           std::replace(n.begin(), n.end(), '.', '_');
                           return n;
                         });

TEST(EmbreeIsaOptions, UnknownOrUnsupportedIsaIsRefusedByName) {
  try {
    (void)sim::embree_device_config({"avx9000"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("avx9000"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("avx2"), std::string::npos) << e.what();  // the list
  }
  EXPECT_EQ(sim::embree_device_config({"sse4.2"}), "max_isa=sse4.2");
  if (sim::embree_isas_supported().back() != "avx512") {
    EXPECT_THROW((void)sim::embree_device_config({"avx512"}), InputError);
  }
}

TEST(EmbreeIsaOptions, EnvironmentVariableAppliesOnlyWhenNoIsaIsGiven) {
  const char* old = std::getenv(sim::kEmbreeIsaEnv);
  const std::string saved = old ? old : "";
  ::setenv(sim::kEmbreeIsaEnv, "avx", 1);
  EXPECT_EQ(sim::embree_device_config({}), "max_isa=avx");
  EXPECT_EQ(sim::embree_device_config({"sse4.2"}), "max_isa=sse4.2");
  ::setenv(sim::kEmbreeIsaEnv, "bogus", 1);
  try {
    (void)sim::embree_device_config({});
    ADD_FAILURE() << "bogus ISA accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(sim::kEmbreeIsaEnv), std::string::npos) << e.what();
  }
  if (old)
    ::setenv(sim::kEmbreeIsaEnv, saved.c_str(), 1);
  else
    ::unsetenv(sim::kEmbreeIsaEnv);
  if (!old) {
    EXPECT_EQ(sim::embree_device_config({}), "");
  }
}
