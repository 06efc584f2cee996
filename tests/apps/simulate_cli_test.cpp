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

// A scene no camera sees renders without error, but the capture is useless: exit 1 with one
// warning (per-camera warnings only when another camera sees the scene), and the capture still
// written (it is what was asked for).
TEST(SimulateCli, SceneOutsideTheViewWarnsAndExitsOne) {
  TempDir tmp;
  write_small_rig(tmp.path);
  std::ofstream(tmp.path / "far.json")
      << R"({"objects": [{"type": "sphere", "centre": [5000, 0, 150], "radius": 10}]})";
  const CliRun r = run_cli(
      "simulate --scene far.json --rig small_rig.json --sequence phase_shift --rays-per-pixel 1 "
      "-o out",
      tmp.path);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  const size_t warning = r.err.find("warning: the simulation lit no pixel in any camera");
  EXPECT_NE(warning, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("warning", warning + 1), std::string::npos) << "one warning: " << r.err;
  EXPECT_TRUE(fs::exists(tmp.path / "out" / "manifest.json"));
  // The same rig on a scene it sees: no warning.
  const CliRun ok = run_cli(
      "simulate --scene plane --rig small_rig.json --sequence phase_shift --rays-per-pixel 1 "
      "-o out2",
      tmp.path);
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(ok.err.find("warning"), std::string::npos) << ok.err;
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

TEST(DemoCli, RunsTheWholeChainAndFindsTheTwoDefects) {
  TempDir tmp;
  const CliRun r = run_cli("demo", tmp.path);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path report = tmp.path / "inspect3d-demo" / "report";
  for (const char* f : {"report.html", "summary.json", "defects.json", "deviation.ply"})
    EXPECT_TRUE(fs::exists(report / f)) << f;
  EXPECT_TRUE(fs::exists(tmp.path / "inspect3d-demo" / "library" / "library.json"));
  // The demo part carries a 0.1 mm pasted patch at (12.6, 0, 0) and a 0.1 mm dent at
  // (-12.6, 0, 0) (scenes.hpp); with a 0.05 mm tolerance it must not conform, and both must be
  // found where they are (0.3 mm, the issue's centroid goal) with nothing else.
  EXPECT_NE(r.out.find("verdict: does_not_conform"), std::string::npos) << r.out;
  const auto defects = nlohmann::json::parse(inspect3d::test::slurp(report / "defects.json"));
  bool patch = false, dent = false;
  for (const auto& d : defects["defects"]) {
    const double x = d["centroid_mm"][0], y = d["centroid_mm"][1];
    patch = patch || (d["kind"] == "bump" && std::hypot(x - 12.6, y) < 0.3);
    dent = dent || (d["kind"] == "dent" && std::hypot(x + 12.6, y) < 0.3);
  }
  EXPECT_TRUE(patch && dent) << defects.dump(1);
  EXPECT_EQ(defects["defects"].size(), 2u) << defects.dump(1);
}
