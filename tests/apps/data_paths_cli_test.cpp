// Commands work from any working directory: the shared data folder comes from --data,
// INSPECT3D_DATA or, by default, the shared/data found above the executable (data_paths.hpp);
// when it is missing the message says what was looked for, where, and how to name the folder.
// The progress display (progress.hpp) appears only on a terminal and never with --quiet.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "apps/cli_run.hpp"
#include "scratch_dir.hpp"

namespace fs = std::filesystem;
using inspect3d::test::CliRun;
using inspect3d::test::ScratchDir;
using inspect3d::test::slurp;

namespace {

// `inspect3d ARGS` in `dir` with INSPECT3D_DATA removed from the environment, or set to
// `data_env` when given.
CliRun run_in(const fs::path& dir, const std::string& args, const std::string& data_env = "") {
  return inspect3d::test::run_cli(
      args, dir, dir,
      "env -u INSPECT3D_DATA " + (data_env.empty() ? "" : "INSPECT3D_DATA='" + data_env + "' "));
}

// The default lookup finds <checkout>/../shared/data from the executable in <checkout>/<build>.
bool shared_beside_checkout(const std::string& relative) {
  return fs::exists(fs::path(INSPECT3D_SOURCE_DIR) / ".." / "shared" / "data" / relative);
}

const char* kSmallBunny =
    "simulate --scene bunny --binning 8 --rays-per-pixel 1 --sequence phase_shift -o bunny";

}  // namespace

TEST(DataPathsCli, BunnyScenePicksTheSharedDataBesideTheCheckoutFromAnyDirectory) {
  if (!shared_beside_checkout("meshes/stanford-bunny.obj"))
    GTEST_SKIP() << "no shared/data beside the checkout";
  const ScratchDir dir("paths_bunny");
  const CliRun r = run_in(dir.path, kSmallBunny);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The capture records the mesh it read: the shared one, by an absolute path.
  const std::string manifest = slurp(dir.path / "bunny" / "manifest.json");
  EXPECT_NE(manifest.find("/shared/data/meshes/stanford-bunny.obj"), std::string::npos);
}

TEST(DataPathsCli, RealDataExperimentRunsFromOutsideTheRepository) {
  if (!shared_beside_checkout("structured-light/slstudio/skull_gray/pointCloud.mat"))
    GTEST_SKIP() << "no SLStudio data beside the checkout";
  const ScratchDir dir("paths_skull");
  const CliRun r = run_in(dir.path, "experiment slstudio_skull --quick --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"points\":93876"), std::string::npos) << r.out.substr(0, 400);
}

// INSPECT3D_DATA names a folder without the file: exit 2, one line naming the file looked for,
// the folder and where it came from, and the two ways to name the right one.
TEST(DataPathsCli, AnEmptyDataFolderIsNamedWithTheFileAndHowToSetIt) {
  const ScratchDir dir("paths_empty");
  fs::create_directories(dir.path / "empty");
  const std::string empty = (dir.path / "empty").string();
  const CliRun sim = run_in(dir.path, kSmallBunny, empty);
  EXPECT_EQ(sim.exit_code, 2) << sim.err;
  EXPECT_NE(sim.err.find(empty + "/meshes/stanford-bunny.obj' not found"), std::string::npos)
      << sim.err;
  EXPECT_NE(sim.err.find("from INSPECT3D_DATA"), std::string::npos) << sim.err;
  EXPECT_NE(sim.err.find("--data DIR"), std::string::npos) << sim.err;
  EXPECT_EQ(sim.err.find('\n'), sim.err.size() - 1) << "one line: " << sim.err;
  EXPECT_FALSE(fs::exists(dir.path / "bunny"));
  // --data wins over the variable, and is named as the source.
  const CliRun flag = run_in(dir.path, std::string(kSmallBunny) + " --data '" + empty + "'",
                             "/nonexistent/elsewhere");
  EXPECT_EQ(flag.exit_code, 2) << flag.err;
  EXPECT_NE(flag.err.find("'" + empty + "' from --data"), std::string::npos) << flag.err;
  // The experiments read the same lookup.
  const CliRun exp = run_in(dir.path, "experiment spu --quick --json", empty);
  EXPECT_EQ(exp.exit_code, 2) << exp.err;
  EXPECT_NE(exp.err.find(empty + "/meshes/stanford-bunny.obj' not found"), std::string::npos)
      << exp.err;
}

// Redirected stderr is no terminal: no '\r' progress line, with or without --quiet.
TEST(DataPathsCli, NoProgressDisplayWhenStderrIsNotATerminal) {
  const ScratchDir dir("paths_notty");
  const CliRun r = run_in(dir.path, "simulate --scene coin --binning 8 --rays-per-pixel 1 -o c");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
  // The time in the summary has the digits that matter (3 significant), not 0.0964014.
  const size_t in = r.out.find(") in "), s = r.out.find(" s\n", in);
  ASSERT_NE(s, std::string::npos) << r.out;
  const std::string secs = r.out.substr(in + 5, s - in - 5);
  size_t digits = 0;
  for (size_t i = secs.find_first_not_of("0."); i < secs.size() && secs[i] != 'e'; ++i)
    digits += std::isdigit(static_cast<unsigned char>(secs[i])) ? 1 : 0;
  EXPECT_LE(digits, 3u) << secs;
  const CliRun q = run_in(dir.path, "simulate --scene coin --binning 8 --rays-per-pixel 1 -q -o c");
  ASSERT_EQ(q.exit_code, 0) << q.err;
  EXPECT_EQ(q.err.find('\r'), std::string::npos) << q.err;
}

// On a terminal (a pseudo-terminal from util-linux `script`) the frames are counted on one
// rewritten line, and --quiet turns that off.
TEST(DataPathsCli, ProgressOnATerminalUnlessQuiet) {
  if (std::system("command -v script > /dev/null 2>&1") != 0) GTEST_SKIP() << "no `script`";
  const ScratchDir dir("paths_tty");
  auto on_tty = [&](const std::string& flags) {
    const std::string inner = "'" + std::string(INSPECT3D_CLI) +
                              "' simulate --scene coin --binning 8 --rays-per-pixel 1 "
                              "--sequence phase_shift -o c " +
                              flags + " > /dev/null";
    const std::string cmd =
        "cd '" + dir.path.string() + "' && script -qec \"" + inner + "\" /dev/null > tty.txt 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0);
    return slurp(dir.path / "tty.txt");
  };
  const std::string shown = on_tty("");
  EXPECT_NE(shown.find("\r  simulate: frame 1/4"), std::string::npos) << shown;
  EXPECT_NE(shown.find("frame 4/4"), std::string::npos) << shown;
  const std::string quiet = on_tty("--quiet");
  EXPECT_EQ(quiet.find("simulate: frame"), std::string::npos) << quiet;
}
