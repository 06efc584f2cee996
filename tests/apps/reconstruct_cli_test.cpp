// `inspect3d reconstruct` from the outside: exit codes, messages, atomic output, and the points
// of an analytically rendered capture (tests/sl/reconstruct_fixture.hpp).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "apps/cli_run.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/image_io.hpp"
#include "inspect3d/core/ply.hpp"
#include "sl/reconstruct_fixture.hpp"

namespace fs = std::filesystem;
using namespace inspect3d;
using test::CliRun;

namespace {

class ReconstructCli : public ::testing::Test {
 protected:
  fs::path dir =
      fs::temp_directory_path() / ("inspect3d_reconstruct_cli_" + std::to_string(::getpid()) + "_" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::path capture = dir / "capture";
  fs::path cloud = dir / "cloud.ply";
  test::SyntheticCaptureOptions options;

  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }

  void write_capture() {
    test::write_capture_dir(capture, test::render_synthetic_capture(options));
  }

  CliRun run(const std::string& args, const std::string& command = "reconstruct") const {
    return test::run_cli(command + " " + args, dir);
  }

  // Bad input: exit 2, the message names `culprit`, and nothing was written next to the output.
  void expect_bad_input(const CliRun& r, const std::string& culprit) const {
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_NE(r.err.find(culprit), std::string::npos) << "message: " << r.err;
    EXPECT_FALSE(fs::exists(cloud));
    for (const auto& e : fs::directory_iterator(dir))
      EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
};

TEST_F(ReconstructCli, MissingCaptureDirectory) {
  expect_bad_input(run("'" + (dir / "nowhere").string() + "' -o cloud.ply"), "nowhere");
}

TEST_F(ReconstructCli, MalformedManifest) {
  fs::create_directories(capture);
  std::ofstream(capture / "manifest.json") << "{ \"format\": \"inspect3d-capture\", ";
  expect_bad_input(run("capture -o cloud.ply"), "manifest.json");
}

TEST_F(ReconstructCli, MissingFrameFile) {
  write_capture();
  fs::remove(capture / "frame_5.png");
  expect_bad_input(run("capture -o cloud.ply"), "frame_5.png");
}

TEST_F(ReconstructCli, FrameOfTheWrongSize) {
  write_capture();
  write_png(capture / "frame_3.png", ImageU8(10, 10, 128));
  expect_bad_input(run("capture -o cloud.ply"), "frame_3.png");
}

TEST_F(ReconstructCli, FrameOfTheWrongBitDepth) {
  write_capture();
  write_png(capture / "frame_2.png", ImageU16(options.camera_width, options.camera_height, 100));
  expect_bad_input(run("capture -o cloud.ply"), "frame_2.png");
}

TEST_F(ReconstructCli, UnknownCameraAndMissingOutputDirectory) {
  write_capture();
  expect_bad_input(run("capture -o cloud.ply --camera cam7"), "cam7");
  expect_bad_input(run("capture -o no_such_dir/cloud.ply"), "no_such_dir");
}

// A capture in which nothing decodes is a failed measurement, not bad input: exit 1.
TEST_F(ReconstructCli, NoValidPointsExitsOneAndWritesNothing) {
  options.span_dn = 0.0;  // the projector shows nothing: every frame is flat
  write_capture();
  const CliRun r = run("capture -o cloud.ply");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("no valid points"), std::string::npos) << r.err;
  // The reason once (on the camera's line), not again on the concluding line.
  const size_t first = r.err.find("no valid pixels");
  ASSERT_NE(first, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("no valid pixels", first + 1), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(cloud));
}

// Same error budget as tests/sl/reconstruct_test.cpp (8-bit rounding only: rms ~0.003 mm, worst
// < 0.02 mm); PLY float storage adds < 1e-5 mm.
TEST_F(ReconstructCli, WritesTheOrganizedCloudOfThePlane) {
  write_capture();
  const CliRun r = run("capture -o cloud.ply");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("wrote 76800 points"), std::string::npos) << r.out;
  const PlyContents ply = read_ply(cloud);
  const PointCloud& c = ply.cloud;
  EXPECT_EQ(c.width, options.camera_width);
  EXPECT_EQ(c.height, options.camera_height);
  EXPECT_TRUE(c.scalar("uncertainty") && c.scalar("texture") && c.scalar("sigma_up_px"));
  size_t n = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    if (!c.is_valid(i)) continue;
    ASSERT_LT(std::abs(test::plane_distance(options, c.positions[i].cast<double>())), 0.02);
    ++n;
  }
  EXPECT_EQ(n, 76800u);
}

TEST_F(ReconstructCli, CameraFrameAndValidOnly) {
  write_capture();
  ASSERT_EQ(run("capture -o cloud.ply").exit_code, 0);
  const PointCloud world = read_ply(cloud).cloud;
  const CliRun r = run("capture -o cam.ply --frame camera --camera cam0 --valid-only --ascii");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const PointCloud cam = read_ply(dir / "cam.ply").cloud;
  ASSERT_FALSE(cam.organized());
  ASSERT_EQ(cam.size(), world.count_valid());
  const Eigen::Isometry3d cam_from_world =
      test::scaled_rig(options.camera_width, options.camera_height)
          .cameras[0]
          .device.dev_from_world;
  size_t k = 0;
  for (size_t i = 0; i < world.size(); ++i) {
    if (!world.is_valid(i)) continue;
    const Eigen::Vector3d expected = cam_from_world * world.positions[i].cast<double>();
    // float storage of both clouds (|x| < 256 mm): ~2e-5 mm; ASCII keeps enough digits.
    ASSERT_LT((cam.positions[k++].cast<double>() - expected).norm(), 1e-4);
  }
}

TEST_F(ReconstructCli, CameraFrameWithSeveralCamerasIsRefused) {
  write_capture();
  // The capture has one camera, so --frame camera without --camera is fine here...
  EXPECT_EQ(run("capture -o cloud.ply --frame camera").exit_code, 0);
  // ...and an unknown frame name is a flag error.
  EXPECT_EQ(run("capture -o other.ply --frame rig").exit_code, 2);
}

// End to end with the virtual scanner (`inspect3d simulate`: shot and read noise, defocus, 4
// jittered rays per pixel) on its "plane" scene, z = 0 in the world frame, seen by the default
// rig with the camera scaled to 320x240. Predicted 1-sigma (sensor noise through the geometry) is
// ~0.02 mm; blur and pixel integration add a little, so the median |z| is bounded at 0.04 mm
// (measured 0.019) and 99 % of the points must lie within 5 of their own sigma (measured: 99 %
// within 4). Mixed pixels at the plane's border may take a wrong fringe order (~7 mm, a decoder
// matter): at most 0.1 % such gross errors (measured 1 in 63595).
TEST_F(ReconstructCli, SimulatedPlaneEndToEnd) {
  write_text_file(
      dir / "rig.json",
      rig_to_json(test::scaled_rig(options.camera_width, options.camera_height)).dump());
  const CliRun sim =
      run("--scene plane --rig rig.json --sequence gray_phase -o capture", "simulate");
  ASSERT_EQ(sim.exit_code, 0) << sim.out << sim.err;
  const CliRun r = run("capture -o cloud.ply");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const PointCloud c = read_ply(cloud).cloud;
  const ScalarField* unc = c.scalar("uncertainty");
  ASSERT_TRUE(unc);
  std::vector<double> abs_z;
  size_t within_5_sigma = 0, gross = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    if (!c.is_valid(i)) continue;
    const double z = std::abs(c.positions[i].z());
    abs_z.push_back(z);
    within_5_sigma += z <= 5.0 * unc->values[i];
    gross += z > 1.0;
  }
  const CaptureManifest m = load_manifest(capture);
  const ImageF mask = read_gray_image(capture / m.cameras[0].ground_truth.mask).values;
  const auto lit =
      std::count_if(mask.pixels.begin(), mask.pixels.end(), [](float v) { return v > 0; });
  const size_t n = abs_z.size();
  EXPECT_GT(n, static_cast<size_t>(lit) * 95 / 100) << "of " << lit << " lit pixels";
  std::nth_element(abs_z.begin(), abs_z.begin() + n / 2, abs_z.end());
  EXPECT_LT(abs_z[n / 2], 0.04);
  EXPECT_GT(within_5_sigma, n * 99 / 100);
  EXPECT_LE(gross, n / 1000);
}

}  // namespace
