#pragma once
// Accuracy experiments: seeded, reproducible runs against simulator ground truth. Each returns its
// figures as one JSON object (units in key names, e.g. mean_abs_error_um) and prints a readable
// summary when not in --json mode. Results are recorded in docs/accuracy.md.
#include <functional>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

namespace inspect3d::cli {

struct ExperimentOptions {
  unsigned seed = 1;        ///< all noise is drawn from this seed
  bool quick = false;       ///< smaller sizes, for tests (figures are then not the reported ones)
  std::string shared_data;  ///< the shared data folder (--shared-data or INSPECT3D_DATA)
  std::ostream* log = nullptr;  ///< human-readable progress; null in --json mode
  /// Where experiments that feed a peer (Open3D) write their inputs; empty = they write nothing.
  std::string work_dir;
};

struct Experiment {
  std::string name;
  std::string description;
  std::function<nlohmann::json(const ExperimentOptions&)> run;
};

/// The registry (experiments_registry.cpp): one line per experiment.
[[nodiscard]] std::vector<Experiment> all_experiments();

}  // namespace inspect3d::cli
