#pragma once
// Runs `inspect3d experiment ...` as a user would and parses its one JSON object (shared by the
// experiment tests).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace inspect3d::test {

struct ExperimentRun {
  int exit_code = -1;
  nlohmann::json result;  ///< parsed stdout when exit_code is 0
  std::string err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// `inspect3d experiment NAME --quick --json <extra_args>`, run in `work_dir` (empty: the
/// current directory).
inline ExperimentRun run_quick_experiment(const std::string& name, const std::string& extra_args,
                                          const std::string& work_dir = "") {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("inspect3d_exp_test_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cd = work_dir.empty() ? "" : "cd '" + work_dir + "' && ";
  const std::string cmd = cd + "'" + INSPECT3D_CLI + "' experiment " + name + " --quick --json " +
                          extra_args + " > '" + out.string() + "' 2> '" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  ExperimentRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(err);
  const std::string text = slurp(out);
  fs::remove_all(dir);
  if (r.exit_code == 0) r.result = nlohmann::json::parse(text);
  return r;
}

/// A finite number at JSON pointer `path` (nlohmann dumps NaN as null, which fails here).
inline double number(const nlohmann::json& j, const std::string& path) {
  const nlohmann::json& v = j.at(nlohmann::json::json_pointer(path));
  EXPECT_TRUE(v.is_number()) << path << " = " << v.dump();
  const double d = v.is_number() ? v.get<double>() : std::nan("");
  EXPECT_TRUE(std::isfinite(d)) << path;
  return d;
}

}  // namespace inspect3d::test
