#pragma once
// Runs `inspect3d experiment ...` as a user would and parses its one JSON object (shared by the
// experiment tests).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "apps/cli_run.hpp"

namespace inspect3d::test {

struct ExperimentRun {
  int exit_code = -1;
  nlohmann::json result;  ///< parsed stdout when exit_code is 0
  std::string err;
};

/// `inspect3d experiment NAME --quick --json <extra_args>`, run in `work_dir` (empty: a
/// temporary directory).
inline ExperimentRun run_quick_experiment(const std::string& name, const std::string& extra_args,
                                          const std::string& work_dir = "") {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("inspect3d_exp_test_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const CliRun c = run_cli("experiment " + name + " --quick --json " + extra_args, dir, work_dir);
  fs::remove_all(dir);
  ExperimentRun r;
  r.exit_code = c.exit_code;
  r.err = c.err;
  if (r.exit_code == 0) r.result = nlohmann::json::parse(c.out);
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
