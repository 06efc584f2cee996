// `inspect3d reconstruct -o FILE`: the format follows the extension (.ply, .pcd, .xyz, .csv),
// invalid pixels of organized clouds are NaN (Open3D 0.16 loads no point at the origin), an
// unknown extension is bad input, and --json prints one summary object (issue 11, "Outputs").
//
// The capture is the analytic plane of tests/sl/reconstruct_fixture.hpp (every pixel decodes)
// with an 80x60 block of every frame overwritten by one flat value: no modulation there, so
// exactly 76800 - 4800 = 72000 pixels are valid.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "apps/cli_run.hpp"
#include "inspect3d/core/cloud_io.hpp"
#include "sl/reconstruct_fixture.hpp"

namespace fs = std::filesystem;
using namespace inspect3d;
using test::CliRun;

namespace {

constexpr size_t kPixels = 320 * 240, kHole = 80 * 60, kValid = kPixels - kHole;

class ReconstructFormats : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() /
                 ("inspect3d_reconstruct_formats_" + std::to_string(::getpid()) + "_" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
  test::SyntheticCaptureOptions options;

  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }

  void write_capture_with_hole() {
    Capture cap = test::render_synthetic_capture(options);
    for (ImageF& frame : cap.frames[0])
      for (int y = 0; y < 60; ++y)
        for (int x = 0; x < 80; ++x) frame(x, y) = 100.0f;
    test::write_capture_dir(dir / "capture", cap);
  }

  CliRun run(const std::string& args) const { return test::run_cli("reconstruct " + args, dir); }

  [[nodiscard]] bool starts_with(const std::string& file, const std::string& prefix) const {
    return test::slurp(dir / file).starts_with(prefix);
  }
};

// Text formats hold the grid's valid points in grid order, so they equal the PLY's exactly.
void expect_valid_points_of(const PointCloud& grid, const PointCloud& text) {
  ASSERT_EQ(text.size(), kValid);
  size_t k = 0;
  for (size_t i = 0; i < grid.size(); ++i) {
    if (grid.is_valid(i)) {
      ASSERT_EQ(text.positions[k++], grid.positions[i]) << i;
    }
  }
}

}  // namespace

TEST_F(ReconstructFormats, EachExtensionWritesItsFormat) {
  write_capture_with_hole();
  for (const char* f : {"c.ply", "c.pcd", "c.xyz", "c.csv", "a.ply --ascii", "a.pcd --ascii"}) {
    const CliRun r = run("capture -o " + std::string(f));
    ASSERT_EQ(r.exit_code, 0) << f << r.out << r.err;
  }
  EXPECT_TRUE(starts_with("c.ply", "ply\nformat binary_little_endian 1.0\n"));
  EXPECT_TRUE(starts_with("a.ply", "ply\nformat ascii 1.0\n"));
  EXPECT_NE(test::slurp(dir / "c.pcd").find("\nDATA binary\n"), std::string::npos);
  EXPECT_NE(test::slurp(dir / "a.pcd").find("\nDATA ascii\n"), std::string::npos);
  EXPECT_TRUE(starts_with("c.csv", "x,y,z,nx,ny,nz,red,green,blue,uncertainty,"));
  const PointCloud grid = read_cloud(dir / "c.ply");
  for (const char* f : {"c.ply", "c.pcd", "a.ply", "a.pcd"}) {
    SCOPED_TRACE(f);
    const PointCloud c = read_cloud(dir / f);
    ASSERT_EQ(c.width, 320);
    ASSERT_EQ(c.height, 240);
    EXPECT_EQ(c.count_valid(), kValid);
    EXPECT_TRUE(c.has_normals() && c.scalar("uncertainty"));
    for (size_t i = 0; i < c.size(); ++i) {
      ASSERT_EQ(c.is_valid(i), c.positions[i].allFinite()) << i;  // invalid = NaN, not 0
      if (!c.is_valid(i)) continue;
      ASSERT_EQ(c.positions[i], grid.positions[i]) << i;
      // The fixture's error budget (reconstruct_cli_test.cpp): 8-bit rounding, < 0.02 mm.
      ASSERT_LT(std::abs(test::plane_distance(options, c.positions[i].cast<double>())), 0.02);
    }
  }
  expect_valid_points_of(grid, read_cloud(dir / "c.xyz"));
  expect_valid_points_of(grid, read_cloud(dir / "c.csv"));
}

// Normals from the grid: the plane's normal, turned towards the camera. 8-bit rounding moves the
// points by ~0.003 mm rms (reconstruct_cli_test.cpp) over a 5x5 window a few mm wide: a tilt of a
// few 1e-3 rad. Measured: median 0.13 deg, p99 0.38 deg, worst 1.06 deg on the image border and
// the hole's edge (one-sided windows, half the neighbours). Bounds: median 0.25 deg, every point
// 2 deg; a normal turned away from the camera or a NaN one (pixels by the hole) fails.
TEST_F(ReconstructFormats, NormalsAreThePlanesTowardsTheCamera) {
  write_capture_with_hole();
  ASSERT_EQ(run("capture -o c.ply").exit_code, 0);
  const PointCloud c = read_cloud(dir / "c.ply");
  ASSERT_TRUE(c.has_normals());
  const Eigen::Vector3d centre = test::scaled_rig(options.camera_width, options.camera_height)
                                     .cameras[0]
                                     .device.dev_from_world.inverse()
                                     .translation();
  std::vector<double> angles_deg;
  for (size_t i = 0; i < c.size(); ++i) {
    if (!c.is_valid(i)) continue;
    const Eigen::Vector3d p = c.positions[i].cast<double>();
    const Eigen::Vector3d towards = options.plane_normal.dot(centre - p) > 0
                                        ? options.plane_normal
                                        : Eigen::Vector3d(-options.plane_normal);
    const double cosine = c.normals[i].cast<double>().dot(towards);
    ASSERT_GT(cosine, std::cos(2.0 * M_PI / 180.0)) << i;  // false for NaN too
    angles_deg.push_back(std::acos(std::min(1.0, cosine)) * 180.0 / M_PI);
  }
  ASSERT_EQ(angles_deg.size(), kValid);
  std::nth_element(angles_deg.begin(), angles_deg.begin() + kValid / 2, angles_deg.end());
  EXPECT_LT(angles_deg[kValid / 2], 0.25);
}

TEST_F(ReconstructFormats, UnknownExtensionIsBadInputAndWritesNothing) {
  write_capture_with_hole();
  for (const char* out : {"cloud.las", "cloud"}) {
    const CliRun r = run("capture -o " + std::string(out));
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_NE(r.err.find("unknown point cloud format '" + fs::path(out).extension().string() + "'"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir / out));
  }
  for (const auto& e : fs::directory_iterator(dir))  // only the capture and the run's logs
    EXPECT_TRUE(e.path().filename() == "capture" || e.path().extension() == ".txt") << e.path();
}

TEST_F(ReconstructFormats, JsonPrintsOneSummaryObject) {
  write_capture_with_hole();
  const CliRun r = run("capture -o c.pcd --json");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);  // the whole of stdout: one object
  EXPECT_EQ(j.at("status"), "ok");
  EXPECT_EQ(j.at("output"), "c.pcd");
  EXPECT_EQ(j.at("format"), "pcd");
  EXPECT_EQ(j.at("points").get<size_t>(), kValid);
  EXPECT_EQ(j.at("valid_fraction").get<double>(), static_cast<double>(kValid) / kPixels);
  EXPECT_EQ(j.at("grid"), nlohmann::json({320, 240}));
  const auto& t = j.at("timings_ms");
  for (const char* stage : {"load", "reconstruct", "normals", "write"}) {
    EXPECT_GE(t.at(stage).get<double>(), 0.0) << stage;
    EXPECT_LE(t.at(stage).get<double>(), t.at("total").get<double>()) << stage;
  }
  EXPECT_EQ(read_cloud(dir / "c.pcd").count_valid(), kValid);
  // Text formats hold the valid points only: no grid in the summary either.
  const CliRun csv = run("capture -o c.csv --json");
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  const nlohmann::json jc = nlohmann::json::parse(csv.out);
  EXPECT_EQ(jc.at("format"), "csv");
  EXPECT_FALSE(jc.at("organized").get<bool>());
  EXPECT_FALSE(jc.contains("grid"));
  EXPECT_EQ(jc.at("points").get<size_t>(), kValid);
}

TEST_F(ReconstructFormats, JsonOfAFailedMeasurementHasTheReasonAndNoOutput) {
  options.span_dn = 0.0;  // nothing decodes
  write_capture_with_hole();
  const CliRun r = run("capture -o c.ply --json");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("status").get<std::string>().rfind("no valid points", 0), 0u) << j;
  EXPECT_TRUE(j.at("output").is_null());
  EXPECT_EQ(j.at("points"), 0);
  EXPECT_FALSE(fs::exists(dir / "c.ply"));
}

// Debian's Open3D 0.16 (python3-open3d) reads what reconstruct writes: every grid point (it keeps
// NaN points unless asked to drop them), exactly the valid ones finite, none at the origin, with
// normals, and the same coordinates as our reader (mean of the finite points, float sums:
// < 1e-3 mm for |x| < 300 mm).
TEST_F(ReconstructFormats, Open3dLoadsPlyAndPcdWithNoPointAtTheOrigin) {
  if (std::system("/usr/bin/python3 -c 'import open3d' > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 with open3d (python3-open3d) not installed";
  write_capture_with_hole();
  const std::vector<std::string> files{"c.ply", "c.pcd", "a.ply", "a.pcd"};
  for (const auto& f : files)
    ASSERT_EQ(run("capture -o " + f + (f[0] == 'a' ? " --ascii" : "")).exit_code, 0) << f;
  std::ofstream(dir / "peer.py") << R"(import json, sys
import numpy as np
import open3d as o3d
out = {}
for f in sys.argv[1:]:
    pc = o3d.io.read_point_cloud(f)
    p = np.asarray(pc.points)
    finite = np.isfinite(p).all(axis=1)
    out[f] = {"n": int(len(p)), "finite": int(finite.sum()),
              "at_origin": int((np.abs(p[finite]).max(axis=1) == 0).sum()),
              "normals": bool(pc.has_normals()), "mean": p[finite].mean(axis=0).tolist()}
print(json.dumps(out))
)";
  std::string args;
  for (const auto& f : files) args += " " + f;
  const std::string cmd = "cd '" + dir.string() + "' && /usr/bin/python3 peer.py" + args +
                          " > peer.json 2> peer_err.txt";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << test::slurp(dir / "peer_err.txt");
  const nlohmann::json peer = nlohmann::json::parse(test::slurp(dir / "peer.json"));
  const PointCloud ours = read_cloud(dir / "c.ply");
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < ours.size(); ++i)
    if (ours.is_valid(i)) mean += ours.positions[i].cast<double>() / kValid;
  for (const auto& f : files) {
    SCOPED_TRACE(f);
    const auto& p = peer.at(f);
    EXPECT_EQ(p.at("n").get<size_t>(), kPixels);
    EXPECT_EQ(p.at("finite").get<size_t>(), kValid);
    EXPECT_EQ(p.at("at_origin"), 0);
    EXPECT_TRUE(p.at("normals").get<bool>());
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(p.at("mean")[k].get<double>(), mean[k], 1e-3);
  }
}
