#pragma once
// Accuracy experiments: seeded, reproducible runs against simulator ground truth. Each returns its
// figures as one JSON object (units in key names, e.g. mean_abs_error_um) and prints a readable
// summary when not in --json mode. Results are recorded in docs/accuracy.md.
#include <algorithm>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "../data_paths.hpp"
#include "../progress.hpp"

namespace inspect3d::cli {

struct ExperimentOptions {
  unsigned seed = 1;   ///< all noise is drawn from this seed
  bool quick = false;  ///< smaller sizes, for tests (figures are then not the reported ones)
  /// The shared data folder (data_paths.hpp: --data, INSPECT3D_DATA or beside the checkout).
  DataFolder data;
  std::filesystem::path executable;  ///< the running program: finds the repo's data/real
  std::ostream* log = nullptr;       ///< human-readable progress; null in --json mode
  /// Where experiments that feed a peer (Open3D) write their inputs; empty = they write nothing.
  std::string work_dir;
  /// The CLI's progress counter (progress.hpp), ticked after each unit of work (a scan, a
  /// trial; count_step); `log` clears its line before each line it prints. Null = none.
  Progress* progress = nullptr;
  /// Run only these of the experiment's cases (Experiment::cases; --case); empty = all.
  std::vector<std::string> cases;
};

struct Experiment {
  std::string name;
  std::string description;
  std::function<nlohmann::json(const ExperimentOptions&)> run;
  /// The cases that ExperimentOptions::cases may select; empty = the experiment runs as one.
  std::vector<std::string> cases = {};
};

/// Whether case `name` is to run: every case when none was selected.
[[nodiscard]] inline bool case_selected(const ExperimentOptions& o, const std::string& name) {
  return o.cases.empty() || std::find(o.cases.begin(), o.cases.end(), name) != o.cases.end();
}

/// One more unit of work `what` (e.g. "trials") on the progress counter, when there is one.
inline void count_step(const ExperimentOptions& o, const std::string& what) {
  if (o.progress) o.progress->tick(what);
}

/// The registry (experiments_registry.cpp): one line per experiment.
[[nodiscard]] std::vector<Experiment> all_experiments();

}  // namespace inspect3d::cli
