// write_capture writes what load_capture reads back, with ground truth equal to the renderer's.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "inspect3d/core/capture.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/image_io.hpp"
#include "inspect3d/core/ply.hpp"
#include "inspect3d/sim/renderer.hpp"
#include "sim/sim_test_util.hpp"

using namespace inspect3d;
using namespace simtest;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path =
      fs::temp_directory_path() / ("inspect3d_capture_writer_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

// Two cameras, 8 and 12 bits (8- and 16-bit PNGs).
Rig two_camera_rig() {
  Rig rig = small_rig();
  RigCamera second = rig.cameras[0];
  second.name = "cam1";
  second.device.dev_from_world = look_at({-30, 5, 148}, {0, 0, 0}, {0, -1, 0});
  second.sensor.bits = 12;
  rig.cameras.push_back(second);
  return rig;
}

sim::Scene test_scene() {
  sim::Scene scene = flat_plane_scene(matte());
  scene.spheres.push_back({"ball", {2, 1, 4}, 5.0, matte(0.5)});
  scene.truth_json = R"({"ball_radius_mm": 5})";
  return scene;
}

SequenceSpec test_sequence() {
  SequenceSpec seq;  // gray_phase
  seq.projector_width = 256;
  seq.projector_height = 192;
  return seq;
}

}  // namespace

TEST(CaptureWriter, WritesWhatLoadCaptureReadsBack) {
  TempDir tmp;
  const Rig rig = two_camera_rig();
  const sim::Scene scene = test_scene();
  const SequenceSpec seq = test_sequence();
  sim::RenderSettings s;
  s.rays_per_pixel = 2;
  s.seed = 3;
  const fs::path dir = tmp.path / "capture";
  sim::write_capture(dir, scene, rig, seq, s);

  const Capture cap = load_capture(dir);
  const std::vector<FrameSpec> frames = make_frames(seq);
  const sim::RenderResult expected = sim::render_capture(scene, rig, frames, s);
  ASSERT_EQ(cap.frames.size(), 2u);
  for (size_t c = 0; c < 2; ++c) {
    ASSERT_EQ(cap.frames[c].size(), frames.size());
    EXPECT_EQ(cap.manifest.cameras[c].bit_depth, rig.cameras[c].sensor.bits);
    for (size_t f = 0; f < frames.size(); ++f)
      for (size_t i = 0; i < cap.frames[c][f].size(); i += 97)  // a sparse sweep is enough
        ASSERT_EQ(cap.frames[c][f].pixels[i], expected.cameras[c].frames[f].pixels[i]);
    const auto& gt_files = cap.manifest.cameras[c].ground_truth;
    const auto& gt = expected.cameras[c].ground_truth;
    const NpyArray depth = read_npy(dir / gt_files.depth);
    const NpyArray xyz = read_npy(dir / gt_files.xyz);
    const NpyArray uv = read_npy(dir / gt_files.proj_uv);
    EXPECT_EQ(depth.shape, (std::vector<size_t>{150, 200}));
    EXPECT_EQ(xyz.shape, (std::vector<size_t>{150, 200, 3}));
    EXPECT_EQ(uv.shape, (std::vector<size_t>{150, 200, 2}));
    for (size_t i = 0; i < depth.data.size(); ++i) {
      if (std::isnan(gt.depth[i])) {
        ASSERT_TRUE(std::isnan(depth.data[i]));
        continue;
      }
      ASSERT_EQ(depth.data[i], static_cast<float>(gt.depth[i]));
      ASSERT_EQ(xyz.data[3 * i + 2], static_cast<float>(gt.xyz[3 * i + 2]));
      ASSERT_EQ(uv.data[2 * i], static_cast<float>(gt.proj_uv[2 * i]));
    }
    const GrayImageFile mask = read_gray_image(dir / gt_files.mask);
    for (size_t i = 0; i < mask.values.size(); ++i)
      ASSERT_EQ(mask.values.pixels[i], gt.mask.pixels[i]);
  }
  const PlyContents ply = read_ply(dir / cap.manifest.scene_mesh);
  EXPECT_EQ(ply.triangles.size(), scene.merged_mesh().triangles.size());
  const auto& info = cap.manifest.extra;
  EXPECT_EQ(info["simulator"]["settings"]["rays_per_pixel"], 2);
  EXPECT_EQ(info["scene"]["truth"]["ball_radius_mm"], 5);
  EXPECT_EQ(info["scene"]["name"], "test_plane");
}

TEST(CaptureWriter, RejectsASequenceForAnotherProjectorAndLeavesNothing) {
  TempDir tmp;
  SequenceSpec seq = test_sequence();
  seq.projector_width = 640;
  const fs::path dir = tmp.path / "capture";
  EXPECT_THROW(sim::write_capture(dir, test_scene(), small_rig(), seq, {}), InputError);
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_TRUE(fs::is_empty(tmp.path));
}

TEST(CaptureWriter, RejectsBadRenderSettings) {
  sim::RenderSettings s;
  s.rays_per_pixel = 0;
  EXPECT_THROW((void)sim::render_capture(test_scene(), small_rig(), {}, s), InputError);
  Rig rig = small_rig();
  rig.cameras.clear();
  EXPECT_THROW((void)sim::render_capture(test_scene(), rig, {}, {}), InputError);
}

// A rig whose projector is not calibrated has placeholder K, R, t (core/rig.hpp): rendering
// with them gave black frames. The simulator needs the projector's real pose, so it says so.
TEST(CaptureWriter, RefusesAnUncalibratedProjectorNamingTheField) {
  Rig rig = small_rig();
  rig.projector.calibrated = false;
  try {
    (void)sim::render_capture(test_scene(), rig, {}, {});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("projector.calibrated"), std::string::npos) << e.what();
  }
}
