// The command-line reproducers of issue 7 that concern the readers and parameters
// (../shared/repros/, copied to tests/data/repros/): each exits 2 with one line naming the file
// and the field, instead of a signal or std::bad_alloc after gigabytes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>

#include "apps/cli_run.hpp"
#include "scratch_dir.hpp"

namespace fs = std::filesystem;
using inspect3d::test::CliRun;
using inspect3d::test::run_cli;
using inspect3d::test::ScratchDir;

namespace {

const fs::path kRepros = fs::path(INSPECT3D_SOURCE_DIR) / "tests" / "data" / "repros";

/// Exit 2 and exactly one line on stderr, "inspect3d: error: ..." containing every needle.
void expect_one_line_error(const CliRun& r, std::initializer_list<std::string> needles) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("inspect3d: error: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  for (const std::string& n : needles) EXPECT_NE(r.err.find(n), std::string::npos) << r.err;
}

}  // namespace

TEST(ReprosCli, SimulateSceneWithPropertylessPlyElementExits2) {
  // Was SIGFPE in the release CLI: mesh.ply has `element extra 0` without properties.
  // Same layout as the reproducer: run inside the folder, the rig one level up.
  ScratchDir tmp("repros_cli_sigfpe");
  fs::copy(kRepros / "cli-simulate-sigfpe", tmp.path / "cli-simulate-sigfpe");
  fs::copy_file(kRepros / "cli-small_rig.json", tmp.path / "cli-small_rig.json");
  const CliRun r =
      run_cli("simulate --scene scene.json --rig ../cli-small_rig.json --rays-per-pixel 1 -o out",
              tmp.path, tmp.path / "cli-simulate-sigfpe");
  expect_one_line_error(r, {"mesh.ply", "element 'extra' (count 0) has no properties"});
  EXPECT_FALSE(fs::exists(tmp.path / "cli-simulate-sigfpe" / "out"));
}

TEST(ReprosCli, PatternsOfAHugeProjectorExit2NamingTheField) {
  // `--width 200000 --height 200000` used to allocate until std::bad_alloc.
  ScratchDir tmp("repros_cli_patterns");
  const CliRun r = run_cli("patterns --width 200000 --height 200000 -o pat", tmp.path);
  expect_one_line_error(r, {"sequence.projector_width", "200000"});
  EXPECT_FALSE(fs::exists(tmp.path / "pat"));
}

TEST(ReprosCli, SimulateWithAHugeCameraExits2NamingTheField) {
  // A 100000^2 camera used to render until std::bad_alloc.
  ScratchDir tmp("repros_cli_camera");
  const std::string rig = inspect3d::test::slurp(kRepros / "cli-small_rig.json");
  std::string big = rig;
  big.replace(big.find("\"width\": 160"), 12, "\"width\": 100000");
  big.replace(big.find("\"height\": 120"), 13, "\"height\": 100000");
  std::ofstream(tmp.path / "rig.json") << big;
  const CliRun r = run_cli("simulate --scene plane --rig rig.json -o out", tmp.path);
  expect_one_line_error(r, {"rig.json", "cameras[0].width/height", "100000 x 100000"});
}
