// `inspect3d simulate` from the outside: exit codes, messages and atomic output.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/cli_run.hpp"
#include "apps/small_rig.hpp"
#include "inspect3d/core/capture.hpp"
#include "inspect3d/core/ply.hpp"
#include "inspect3d/core/rig.hpp"

namespace fs = std::filesystem;
using inspect3d::test::CliRun;
using inspect3d::test::run_cli;
using inspect3d::test::write_small_rig;

namespace {

struct TempDir {
  fs::path path =
      fs::temp_directory_path() / ("inspect3d_simulate_cli_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

}  // namespace

TEST(SimulateCli, UnknownSceneExits2NamingItAndWritesNothing) {
  TempDir tmp;
  const CliRun r = run_cli("simulate --scene no_such_scene -o out", tmp.path);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("no_such_scene"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp.path / "out"));
}

TEST(SimulateCli, MalformedRigJsonExits2NamingTheFile) {
  TempDir tmp;
  std::ofstream(tmp.path / "broken_rig.json") << "{\"cameras\": [ {\"name\": \"cam0\", ";
  const CliRun r = run_cli("simulate --scene plane --rig broken_rig.json -o out", tmp.path);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("broken_rig.json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp.path / "out"));
}

TEST(SimulateCli, BadSequenceExits2) {
  TempDir tmp;
  const CliRun r = run_cli("simulate --scene plane --sequence no_such_family -o out", tmp.path);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("no_such_family"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp.path / "out"));
}

TEST(SimulateCli, WritesALoadableCaptureWithTheRequestedSettings) {
  TempDir tmp;
  write_small_rig(tmp.path);
  const CliRun r = run_cli(
      "simulate --scene plane --rig small_rig.json --sequence phase_shift --rays-per-pixel 2 "
      "--seed 9 --no-noise -o out",
      tmp.path);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("out/manifest.json"), std::string::npos) << r.out;
  const inspect3d::Capture cap = inspect3d::load_capture(tmp.path / "out");
  EXPECT_EQ(cap.frames.at(0).size(), 4u);  // phase_shift default: 4 steps
  EXPECT_EQ(cap.frames[0][0].width, 160);
  const auto& settings = cap.manifest.extra["simulator"]["settings"];
  EXPECT_EQ(settings["rays_per_pixel"], 2);
  EXPECT_EQ(settings["seed"], 9);
  EXPECT_EQ(settings["noise"], false);
  EXPECT_EQ(settings["blur"], true);
  EXPECT_TRUE(fs::exists(tmp.path / "out" / "gt" / "scene.ply"));
}

TEST(SimulateCli, HelpDocumentsEveryDefault) {
  TempDir tmp;
  const CliRun r = run_cli("simulate --help", tmp.path);
  EXPECT_EQ(r.exit_code, 0);
  for (const char* s :
       {"--scene", "end_cover", "--rig", "default", "--sequence", "gray_phase", "--rays-per-pixel",
        "--seed", "--threads", "--no-noise", "--no-blur", "--no-gamma", "--output"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
}

TEST(DemoCli, ScansReconstructsAndChecksAgainstTheTruth) {
  TempDir tmp;
  const CliRun r = run_cli("demo", tmp.path);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const inspect3d::PointCloud cloud =
      inspect3d::read_ply(tmp.path / "inspect3d-demo/cloud.ply").cloud;
  // The end cover fills about 45 % of the 1280x960 view (540 k points when this was written).
  EXPECT_GT(cloud.count_valid(), 400000u);
  // Gray + 4-step phase on the paper rig: ~19 um point noise on a plane (docs/accuracy.md), so a
  // median error over 50 um is a pipeline failure, not noise.
  const size_t at = r.out.find("median error ");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_LT(std::stod(r.out.substr(at + 13)), 50.0) << r.out;
}
