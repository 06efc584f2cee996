// inspect3d register and model build as a user runs them: exit 0 for a trustworthy result, 1 for
// an untrustworthy one (the status says why), 2 with one clear line for bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "apps/cli_run.hpp"
#include "inspect3d/core/json_util.hpp"
#include "inspect3d/core/ply.hpp"

namespace inspect3d::test {
namespace {

namespace fs = std::filesystem;

// A bumpy 40 x 40 mm surface: curved in every direction, so ICP is well conditioned on it.
PointCloud bumpy(double step, double dx = 0.0, double dy = 0.0) {
  PointCloud c;
  for (double y = -20.0 + dy; y <= 20.0; y += step)
    for (double x = -20.0 + dx; x <= 20.0; x += step)
      c.positions.emplace_back(x, y, 3.0 * std::sin(0.3 * x) * std::cos(0.23 * y) + 0.02 * x * y);
  c.width = static_cast<int>(c.positions.size());
  return c;
}

PointCloud moved(PointCloud c, const Eigen::Isometry3d& T) {
  for (auto& p : c.positions) p = (T * p.cast<double>()).cast<float>();
  return c;
}

class RegisterCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("inspect3d_register_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    truth_ = Eigen::Translation3d(0.3, -0.2, 0.1) *
             Eigen::AngleAxisd(0.01, Eigen::Vector3d(1, 2, 3).normalized());
    write_ply(dir_ / "target.ply", bumpy(0.2));
    // The source: another sampling of the same surface (other step, shifted grid), moved by
    // truth^-1, so no source point coincides with a target point.
    write_ply(dir_ / "source.ply", moved(bumpy(0.25, 0.07, 0.05), truth_.inverse()));
  }
  void TearDown() override { fs::remove_all(dir_); }
  CliRun run(const std::string& args) { return run_cli(args, dir_); }
  fs::path dir_;
  Eigen::Isometry3d truth_;
};

TEST_F(RegisterCli, TrustworthyResultExitsZeroAndWritesTheTransform) {
  const CliRun r = run("register source.ply target.ply --coarse none -o result.json");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const auto j = nlohmann::json::parse(slurp(dir_ / "result.json"));
  EXPECT_EQ(j["status"], "ok");
  const Eigen::Isometry3d T = json_util::rigid_transform(j["target_from_source"], "result", "T");
  // The source samples a 0.07/0.05 mm shifted grid of the same surface: the pose is exact up to
  // the interpolation error of point-to-plane on a 0.2 mm grid (a few um).
  EXPECT_LT((T.translation() - truth_.translation()).norm(), 0.01);
  EXPECT_LT(Eigen::AngleAxisd(T.linear() * truth_.linear().transpose()).angle(), 2e-4);
  for (const char* key :
       {"fitness", "inlier_rmse_mm", "information", "condition_ratio", "iterations"})
    EXPECT_TRUE(j.contains(key)) << key;
  // --coarse none: no geometric search, so no revolution axis of the target was estimated.
  ASSERT_TRUE(j.contains("target_revolution_axis"));
  EXPECT_TRUE(j["target_revolution_axis"].is_null());
  // Nor a texture pose for the photometric step to refine: it says so.
  ASSERT_TRUE(j.contains("photometric"));
  EXPECT_FALSE(j["photometric"]["applied"].get<bool>());
  EXPECT_NE(j["photometric"]["reason"].get<std::string>().find("texture"), std::string::npos);
}

TEST_F(RegisterCli, NoOverlapIsUntrustworthyExitOne) {
  write_ply(dir_ / "far.ply",
            moved(bumpy(0.25), Eigen::Isometry3d(Eigen::Translation3d(200, 0, 0))));
  const CliRun r = run("register far.ply target.ply --coarse none -o result.json");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  const auto j = nlohmann::json::parse(slurp(dir_ / "result.json"));
  EXPECT_NE(j["status"], "ok");
  EXPECT_FALSE(j["trustworthy"].get<bool>());
}

TEST_F(RegisterCli, APlaneIsReportedIllConditioned) {
  PointCloud plane;
  for (double y = -20; y <= 20; y += 0.5)
    for (double x = -20; x <= 20; x += 0.5) plane.positions.emplace_back(x, y, 0.0);
  plane.width = static_cast<int>(plane.positions.size());
  write_ply(dir_ / "plane_a.ply", plane);
  write_ply(dir_ / "plane_b.ply",
            moved(plane, Eigen::Isometry3d(Eigen::Translation3d(0.03, 0.02, 0.01))));
  const CliRun r = run("register plane_b.ply plane_a.ply --coarse none -o result.json");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "result.json"))["status"], "ill_conditioned");
}

TEST_F(RegisterCli, BadInputExitsTwoWithOneLineAndNoOutput) {
  PointCloud one;
  one.positions.emplace_back(1, 2, 3);
  one.width = 1;
  write_ply(dir_ / "one.ply", one);
  PointCloud nan_cloud = bumpy(1.0);
  for (auto& p : nan_cloud.positions) p.x() = NAN;
  write_ply(dir_ / "nan.ply", nan_cloud);
  PointCloud empty;
  write_ply(dir_ / "empty.ply", empty);
  PointCloud tiny = bumpy(0.25);
  for (auto& p : tiny.positions) p /= 1000.0f;  // the same part in metres
  write_ply(dir_ / "metres.ply", tiny);
  std::ofstream(dir_ / "bad.xyz") << "1 2 3\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"missing.ply target.ply", "missing.ply"},
      {"bad.xyz target.ply", "bad.xyz"},
      {"empty.ply target.ply", "empty.ply"},
      {"nan.ply target.ply", "nan.ply"},
      {"one.ply target.ply", "one"},
      {"metres.ply target.ply", "metres"},
  };
  for (const auto& [args, needle] : cases) {
    const CliRun r = run("register " + args + " --coarse none -o result.json");
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.out << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "result.json")) << args;
  }
}

TEST_F(RegisterCli, ModelBuildNeedsTwoViews) {
  const CliRun r = run("model build target.ply -o model");
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "model"));
}

}  // namespace
}  // namespace inspect3d::test
