#pragma once
// Runs the inspect3d CLI as a user would (a shell, a working directory, stdout and stderr to
// files) for the tests of tests/apps.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace inspect3d::test {

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// `inspect3d ARGS` run in `work_dir` (empty: `out_dir`); stdout and stderr go through files in
/// `out_dir`, which must exist. `env`: a command put before the CLI's (e.g. "env -u VAR ").
inline CliRun run_cli(const std::string& args, const std::filesystem::path& out_dir,
                      const std::filesystem::path& work_dir = {}, const std::string& env = "") {
  const std::filesystem::path out = out_dir / "stdout.txt", err = out_dir / "stderr.txt";
  const std::string cwd = (work_dir.empty() ? out_dir : work_dir).string();
  const std::string cmd = "cd '" + cwd + "' && " + env + "'" + INSPECT3D_CLI + "' " + args +
                          " > '" + out.string() + "' 2> '" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

}  // namespace inspect3d::test
