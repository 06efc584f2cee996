// The output-path policy and the atomic writers (include/inspect3d/core/atomic_file.hpp): an
// output never destroys what the user had. Every test runs inside its own fresh scratch directory,
// which is also the working directory, so a broken policy can only delete scratch files.
#include "inspect3d/core/atomic_file.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <fstream>

#include "core/dir_snapshot.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d {
namespace {

namespace fs = std::filesystem;

using test::snapshot;

void put(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// Throws InputError whose message names `path` (and gives `reason`); std::filesystem's own text
// never leaks.
template <class F>
void expect_refused(F&& f, const std::string& path, const std::string& reason = "") {
  try {
    f();
    ADD_FAILURE() << path << ": not refused";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path + ":", 0), 0u) << msg;
    EXPECT_NE(msg.find(reason), std::string::npos) << msg;
    EXPECT_EQ(msg.find("filesystem error"), std::string::npos) << msg;
  }
}

// Marks `dir` as written by inspect3d, so that only the rule under test can refuse it.
void mark(const fs::path& dir) { put(dir / kOutputMarker, ""); }

class OutputPolicy : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "inspect3d_output_policy_XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    root_ = fs::canonical(tmpl);
    old_cwd_ = fs::current_path();
    fs::current_path(root_);
    // What the user had: files, a hidden file, a sub-directory.
    put("keep.txt", "precious\n");
    put(".hidden", "h");
    fs::create_directory("sub");
    put("sub/inner.txt", "x");
    before_ = snapshot(root_);
  }
  void TearDown() override {
    fs::current_path(old_cwd_);
    fs::remove_all(root_);
  }
  // A writer that records that it ran: refusals must come before any work.
  OutputWriter recording_writer() {
    return [this](const fs::path& tmp) {
      ran_ = true;
      if (fs::is_directory(tmp))
        put(tmp / "new.txt", "new");
      else
        put(tmp, "new");
    };
  }
  // Nothing beside the outputs: no temporaries left in `dir`.
  static void expect_no_temporaries(const fs::path& dir) {
    for (const auto& e : fs::directory_iterator(dir))
      EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  }

  fs::path root_, old_cwd_;
  test::DirSnapshot before_;
  bool ran_ = false;
};

// Even when the working directory is one inspect3d wrote (the user cd'ed into an output).
TEST_F(OutputPolicy, RefusesTheWorkingDirectory) {
  mark(root_);
  mark("sub");
  before_ = snapshot(root_);
  for (const std::string& p :
       std::vector<std::string>{".", "./", "sub/..", "./sub/../", root_.string()}) {
    expect_refused([&] { write_directory_atomically(p, recording_writer()); }, p,
                   "is the working directory");
    expect_refused([&] { write_atomically(p, recording_writer()); }, p, "is the working directory");
  }
  EXPECT_FALSE(ran_);
  EXPECT_EQ(snapshot(root_), before_);
}

TEST_F(OutputPolicy, RefusesParentsOfTheWorkingDirectory) {
  fs::create_directories("a/b");
  for (const fs::path& d : {fs::path("."), fs::path("a"), fs::path("a/b")}) mark(d);
  before_ = snapshot(root_);
  fs::current_path("a/b");
  for (const std::string& p :
       std::vector<std::string>{"..", "../..", "../../sub/..", "/", root_.string()})
    expect_refused([&] { write_directory_atomically(p, recording_writer()); }, p,
                   "is a parent of the working directory");
  EXPECT_FALSE(ran_);
  EXPECT_EQ(snapshot(root_), before_);
}

TEST_F(OutputPolicy, RefusesAnInputAndItsParents) {
  fs::create_directories("data/capture");
  put("data/capture/manifest.json", "{}");
  mark("data");  // an earlier output that now holds an input
  mark("data/capture");
  before_ = snapshot(root_);
  const std::vector<fs::path> inputs{"data/capture", "data/capture/manifest.json"};
  for (const std::string p :
       {"data/capture", "data", "data/capture/..", "data/capture/manifest.json"})
    expect_refused([&] { (void)check_output_path(p, OutputKind::Directory, inputs); }, p,
                   "the input");
  expect_refused(
      [&] { (void)check_output_path("data/capture/manifest.json", OutputKind::File, inputs); },
      "data/capture/manifest.json", "is the input");
  // Beside or inside an input is fine, and inputs that do not exist are no reason to refuse.
  EXPECT_NO_THROW((void)check_output_path("data/other", OutputKind::Directory, inputs));
  EXPECT_NO_THROW((void)check_output_path("data/capture/cloud.ply", OutputKind::File, inputs));
  EXPECT_NO_THROW((void)check_output_path("gray_phase", OutputKind::Directory, {"gray_phase"}));
  EXPECT_EQ(snapshot(root_), before_);
}

TEST_F(OutputPolicy, LeavesAForeignNonEmptyDirectoryUntouched) {
  expect_refused([&] { write_directory_atomically("sub", recording_writer()); }, "sub");
  try {
    (void)check_output_path("sub", OutputKind::Directory);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(kOutputMarker), std::string::npos) << e.what();
  }
  EXPECT_FALSE(ran_);
  EXPECT_EQ(snapshot(root_), before_);  // byte for byte
}

TEST_F(OutputPolicy, ReplacesItsOwnMarkedDirectory) {
  write_directory_atomically("out", [](const fs::path& t) { put(t / "a.txt", "first"); });
  EXPECT_TRUE(fs::is_regular_file(root_ / "out" / kOutputMarker));
  write_directory_atomically("out", [](const fs::path& t) { put(t / "b.txt", "second"); });
  EXPECT_FALSE(fs::exists("out/a.txt"));
  EXPECT_EQ(read_text_file("out/b.txt"), "second");
  EXPECT_TRUE(fs::is_regular_file(root_ / "out" / kOutputMarker));
  expect_no_temporaries(root_);
  // The user's files beside it are still all there.
  for (const auto& [path, what] : before_) EXPECT_EQ(snapshot(root_).at(path), what) << path;
}

TEST_F(OutputPolicy, FillsAnEmptyDirectory) {
  fs::create_directory("empty");
  write_directory_atomically("empty/", [](const fs::path& t) { put(t / "a.txt", "a"); });
  EXPECT_EQ(read_text_file("empty/a.txt"), "a");
  expect_no_temporaries(root_);
}

TEST_F(OutputPolicy, FileAndDirectoryNeverReplaceEachOther) {
  expect_refused([&] { write_directory_atomically("keep.txt", recording_writer()); }, "keep.txt");
  fs::create_directory("empty");
  before_ = snapshot(root_);
  for (const std::string& p : std::vector<std::string>{"sub", "empty", "empty/"})
    expect_refused([&] { write_atomically(p, recording_writer()); }, p);
  EXPECT_FALSE(ran_);
  EXPECT_EQ(snapshot(root_), before_);
  write_text_file("keep.txt", "replaced");  // a file by a file: allowed
  EXPECT_EQ(read_text_file("keep.txt"), "replaced");
  expect_no_temporaries(root_);
}

TEST_F(OutputPolicy, SymbolicLinksAreResolvedAndLoopsReportedCleanly) {
  fs::create_directory_symlink(".", "here");
  fs::create_directory_symlink("..", "up");
  fs::create_symlink("loop", "loop");
  fs::create_directory_symlink("sub", "to_sub");
  before_ = snapshot(root_);
  for (const std::string& p :
       std::vector<std::string>{"here", "here/", "up", "to_sub/..", "loop", "loop/x", "to_sub"})
    expect_refused([&] { write_directory_atomically(p, recording_writer()); }, p);
  expect_refused([&] { write_atomically("loop", recording_writer()); }, "loop",
                 "Too many levels of symbolic links");
  mark("sub");  // a link to inspect3d's own directory is still a link: never replaced
  expect_refused([&] { write_directory_atomically("to_sub", recording_writer()); }, "to_sub",
                 "is a symbolic link");
  EXPECT_FALSE(ran_);
  before_["sub/" + std::string(kOutputMarker)] = "file:";
  EXPECT_EQ(snapshot(root_), before_);
}

TEST_F(OutputPolicy, ALinkNamedAsAFileOutputIsReplacedNotFollowed) {
  fs::create_symlink("keep.txt", "alias.txt");
  write_text_file("alias.txt", "new");
  EXPECT_FALSE(fs::is_symlink("alias.txt"));
  EXPECT_EQ(read_text_file("alias.txt"), "new");
  EXPECT_EQ(read_text_file("keep.txt"), "precious\n");
}

TEST_F(OutputPolicy, MissingParentIsRefusedBeforeAnyWork) {
  expect_refused([&] { write_directory_atomically("no/parent/out", recording_writer()); },
                 "no/parent/out");
  expect_refused([&] { write_atomically("keep.txt/x", recording_writer()); }, "keep.txt/x");
  EXPECT_FALSE(ran_);
  EXPECT_EQ(snapshot(root_), before_);
}

TEST_F(OutputPolicy, FilesystemErrorsInAWriterBecomeInputErrors) {
  expect_refused(
      [&] {
        write_directory_atomically("out", [](const fs::path& t) {
          fs::create_directory(t / "no" / "such");  // throws std::filesystem_error
        });
      },
      "out");
  EXPECT_FALSE(fs::exists("out"));
  expect_no_temporaries(root_);
}

// calibrate's rig + report: both files or neither.
TEST_F(OutputPolicy, AllOrNoneWritesEveryFile) {
  write_files_atomically({{"rig.json", [](const fs::path& t) { put(t, "rig"); }},
                          {"keep.txt", [](const fs::path& t) { put(t, "report"); }}});
  EXPECT_EQ(read_text_file("rig.json"), "rig");
  EXPECT_EQ(read_text_file("keep.txt"), "report");
  expect_no_temporaries(root_);
}

TEST_F(OutputPolicy, AllOrNoneFailedSecondWriteLeavesTheFirstAlone) {
  put("rig.json", "old rig");
  before_ = snapshot(root_);
  EXPECT_THROW(write_files_atomically(
                   {{"rig.json", [](const fs::path& t) { put(t, "new rig"); }},
                    {"report.json", [](const fs::path&) { throw InputError("disk full"); }}}),
               InputError);
  EXPECT_EQ(snapshot(root_), before_);  // old rig intact, no report, no temporaries
}

// The second file cannot go into place after the first one did (its path turned into a
// directory while the outputs were written): the first is rolled back to what it was.
TEST_F(OutputPolicy, AllOrNoneFailedSecondReplaceRollsBackTheFirst) {
  for (const bool had_rig : {true, false}) {
    if (had_rig)
      put("rig.json", "old rig");
    else
      fs::remove("rig.json");
    fs::remove_all("report.json");
    const auto expected = [&] {
      auto s = snapshot(root_);
      s["report.json"] = "dir";  // made by the "other party" below, and left alone
      s["report.json/theirs.txt"] = "file:theirs";
      return s;
    }();
    const auto squat = [](const fs::path&) {
      fs::create_directory("report.json");
      put("report.json/theirs.txt", "theirs");
    };
    expect_refused(
        [&] {
          write_files_atomically(
              {{"rig.json", [](const fs::path& t) { put(t, "new rig"); }}, {"report.json", squat}});
        },
        "report.json");
    EXPECT_EQ(snapshot(root_), expected) << "had_rig " << had_rig;
  }
}

TEST_F(OutputPolicy, AllOrNoneRefusesOnePathTwice) {
  expect_refused(
      [&] {
        write_files_atomically(
            {{"rig.json", recording_writer()}, {"./rig.json", recording_writer()}});
      },
      "./rig.json");
  EXPECT_FALSE(ran_);
  EXPECT_EQ(snapshot(root_), before_);
}

}  // namespace
}  // namespace inspect3d
