// Outputs never destroy what the user had (issue 7, item 2; ../shared/repros/cli-output-*.sh):
// the CLI as a user runs it, in a fresh folder holding files that must survive every refusal.
#include "apps/output_safety.hpp"

#include <nlohmann/json.hpp>

#include "apps/small_rig.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/rig.hpp"

namespace inspect3d::test {
namespace {

namespace fs = std::filesystem;

const std::string kPatterns = "patterns --width 64 --height 48 ";

class OutputSafetyCli : public OutputSafetyFixture {
 protected:
  // A 160x120 camera / 128x96 projector rig beside work_ (not in it), so that a simulation that
  // is wrongly let through finishes in well under a second.
  std::string small_rig() const {
    const fs::path p = write_small_rig(root_);
    return "simulate --scene plane --rays-per-pixel 1 --rig " + shell_quoted(p);
  }
};

// cli-output-dot-deletes-cwd.sh: `patterns -o .` deleted everything in the working directory.
TEST_F(OutputSafetyCli, PatternsIntoTheWorkingDirectoryIsRefused) {
  expect_refused(run(kPatterns + "-o ."), ".", "is the working directory");
}

TEST_F(OutputSafetyCli, SimulateIntoTheWorkingDirectoryIsRefused) {
  expect_refused(run(small_rig() + "-o ."), ".", "is the working directory");
}

TEST_F(OutputSafetyCli, DotDotFormsAndParentsAreRefused) {
  expect_refused(run(kPatterns + "-o sub/.."), "sub/..", "is the working directory");
  expect_refused(run(kPatterns + "-o ./sub/../"), "./sub/../", "is the working directory");
  expect_refused(run(kPatterns + "-o ..", work_ / "sub"), "..", "parent of the working directory");
  expect_refused(run(small_rig() + "-o ..", work_ / "sub"), "..", "parent of the working");
}

TEST_F(OutputSafetyCli, ALinkToTheWorkingDirectoryIsRefused) {
  fs::create_directory_symlink(".", work_ / "here");
  remember();
  expect_refused(run(kPatterns + "-o here"), "here", "is the working directory");
}

// cli-output-existing-file-replaced.sh: `-o FILE` replaced the file by a directory (exit 0).
TEST_F(OutputSafetyCli, AnExistingFileIsNotReplacedByADirectory) {
  expect_refused(run(kPatterns + "-o keep.txt"), "keep.txt", "is an existing file");
  expect_refused(run(small_rig() + "-o keep.txt"), "keep.txt", "is an existing file");
}

TEST_F(OutputSafetyCli, AForeignNonEmptyDirectoryIsLeftAlone) {
  expect_refused(run(kPatterns + "-o sub"), "sub", "inspect3d did not write");
  expect_refused(run(small_rig() + "-o sub"), "sub", "inspect3d did not write");
}

TEST_F(OutputSafetyCli, ItsOwnOutputIsReplacedAndAnEmptyDirectoryFilled) {
  ASSERT_EQ(run("patterns --width 64 --height 48 -o pat").exit_code, 0);
  EXPECT_TRUE(fs::is_regular_file(work_ / "pat" / kOutputMarker));
  const CliRun again = run("patterns --width 32 --height 24 -o pat");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const auto index = nlohmann::json::parse(read_text_file(work_ / "pat" / "sequence.json"));
  EXPECT_EQ(index["sequence"]["projector_width"], 32);
  fs::create_directory(work_ / "empty");
  EXPECT_EQ(run(kPatterns + "-o empty").exit_code, 0);
  EXPECT_TRUE(fs::is_regular_file(work_ / "empty" / "sequence.json"));
  const DirSnapshot now = snapshot(work_);
  for (const auto& [path, what] : before_) EXPECT_EQ(now.at(path), what) << path;
}

// `reconstruct capture -o ...`: never the capture, its manifest, or a folder holding them. The
// checks come before the manifest is read (this one is not even valid).
TEST_F(OutputSafetyCli, ReconstructNeverWritesOverItsInput) {
  fs::create_directory(work_ / "capture");
  put(work_ / "capture" / "manifest.json", "{}");
  remember();
  expect_refused(run("reconstruct capture -o capture/.."), "capture/..", "working directory");
  expect_refused(run("reconstruct work/capture -o work", root_), "work", "contains the input");
  expect_refused(run("reconstruct capture -o capture"), "capture", "is the input");
  expect_refused(run("reconstruct capture -o capture/manifest.json"), "capture/manifest.json",
                 "is the input");
  expect_refused(run("reconstruct capture -o sub"), "sub", "is an existing directory");
}

TEST_F(OutputSafetyCli, SymbolicLinkLoopsGiveACleanMessage) {
  fs::create_symlink("loop", work_ / "loop");
  remember();
  expect_refused(run(kPatterns + "-o loop/x"), "loop/x", "Too many levels of symbolic links");
  expect_refused(run(small_rig() + "-o loop"), "loop", "Too many levels of symbolic links");
}

// The output path is checked before the scene, the rig and the sequence (so before the render):
// with a bad --sequence as well, the error is the output's.
TEST_F(OutputSafetyCli, SimulateChecksTheOutputBeforeAnythingElse) {
  const CliRun r = run(small_rig() + "--sequence no_such_family -o nonexistent/parent/out");
  expect_refused(r, "nonexistent/parent/out", "does not exist");
  EXPECT_EQ(r.err.find("no_such_family"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
  const CliRun s = run("simulate --scene no_such_scene -o nonexistent/parent/out");
  expect_refused(s, "nonexistent/parent/out", "does not exist");
}

// ./inspect3d-demo of the user's own is not inspect3d's to replace; the refusal comes first.
TEST_F(OutputSafetyCli, DemoLeavesAForeignInspect3dDemoFolderAlone) {
  fs::create_directory(work_ / "inspect3d-demo");
  put(work_ / "inspect3d-demo" / "notes.txt", "mine");
  remember();
  const CliRun r = run("demo");
  expect_refused(r, "inspect3d-demo", "inspect3d did not write");
  EXPECT_EQ(r.out, "");
}

// Flag checks print their bound readably, not DBL_MAX as a 309-digit number.
TEST_F(OutputSafetyCli, NonNegativeFlagMessagesAreShort) {
  const CliRun r = run("reconstruct capture -o c.ply --min-modulation -1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("must be >= 0"), std::string::npos) << r.err;
  const CliRun w = run("patterns --width 0");
  EXPECT_EQ(w.exit_code, 2);
  EXPECT_NE(w.err.find("must be > 0"), std::string::npos) << w.err;
  for (const CliRun* c : {&r, &w}) EXPECT_LT(c->err.size(), 200u) << c->err;
}

}  // namespace
}  // namespace inspect3d::test
