#pragma once
// Fixture of the CLI output-safety tests: a fresh scratch folder per test with a working
// directory `work_` that holds "what the user had", and the CLI's stdout/stderr kept beside it
// (so that they are not part of what must stay untouched).
#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "apps/cli_run.hpp"
#include "core/dir_snapshot.hpp"

namespace inspect3d::test {

/// 'path' for a shell command line (built with append: GCC 12 warns, falsely, on "'" + s + "'").
inline std::string shell_quoted(const std::filesystem::path& p) {
  return std::string(1, '\'').append(p.string()).append("' ");
}

class OutputSafetyFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl =
        (std::filesystem::temp_directory_path() / "inspect3d_output_cli_XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    root_ = std::filesystem::canonical(tmpl);
    work_ = root_ / "work";
    std::filesystem::create_directories(work_ / "sub");
    put(work_ / "keep.txt", "precious\n");
    put(work_ / ".hidden", "h");
    put(work_ / "sub" / "inner.txt", "x");
    remember();
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(root_, ec);
  }

  static void put(const std::filesystem::path& p, const std::string& text) {
    std::ofstream(p, std::ios::binary) << text;
  }
  /// Takes the current state of work_ as "what the user had".
  void remember() { before_ = snapshot(work_); }

  /// `inspect3d ARGS` run in `cwd` (default: work_).
  CliRun run(const std::string& args, const std::filesystem::path& cwd = {}) const {
    return run_cli(args, root_, cwd.empty() ? work_ : cwd);
  }

  /// Exit 2 with one clean message naming `path` (as given on the command line) and `reason`,
  /// and everything the user had still there, byte for byte.
  void expect_refused(const CliRun& r, const std::string& path, const std::string& reason) const {
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_NE(r.err.find("error: " + path + ": "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(reason), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("filesystem error"), std::string::npos) << r.err;
    EXPECT_EQ(snapshot(work_), before_);
  }

  std::filesystem::path root_, work_;
  DirSnapshot before_;
};

}  // namespace inspect3d::test
