// inspect3d experiment NAME: runs one seeded accuracy experiment.
#include <algorithm>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "data_paths.hpp"
#include "experiments/experiment.hpp"
#include "inspect3d/core/error.hpp"
#include "progress.hpp"

namespace inspect3d::cli {

namespace {
struct ExperimentCliOptions {
  std::string name;
  bool json = false;
  bool list = false;
  bool quiet = false;
  std::string data;  // --data
  ExperimentOptions run;
};

// --case names must be cases of the experiment: a misspelt one would otherwise run nothing.
void check_cases(const Experiment& e, const std::vector<std::string>& cases) {
  for (const std::string& c : cases) {
    if (std::find(e.cases.begin(), e.cases.end(), c) != e.cases.end()) continue;
    std::string known;
    for (const std::string& k : e.cases) known += (known.empty() ? "" : ", ") + k;
    throw InputError("experiment " + e.name + ": --case '" + c + "' is not one of its cases (" +
                     (known.empty() ? "it has none" : known) + ")");
  }
}

int run_experiment(ExperimentCliOptions& o) {
  const auto all = all_experiments();
  if (o.list || o.name.empty()) {
    for (const auto& e : all) {
      std::cout << e.name << "\t" << e.description << "\n";
      for (const std::string& c : e.cases) std::cout << "\tcase " << c << "\n";
    }
    return 0;
  }
  for (const auto& e : all) {
    if (e.name != o.name) continue;
    check_cases(e, o.run.cases);
    // Found from the flag, the environment or the executable, never the working directory.
    o.run.data = data_folder_for(o.data);
    o.run.executable = current_executable();
    Progress progress("experiment " + e.name, o.quiet);
    ProgressAwareStream log(std::cout, progress);
    o.run.log = o.json ? nullptr : &log;
    o.run.progress = &progress;
    nlohmann::json result = e.run(o.run);
    progress.clear();
    result["experiment"] = e.name;
    result["seed"] = o.run.seed;
    result["quick"] = o.run.quick;
    if (o.json)
      std::cout << result.dump() << "\n";
    else
      std::cout << result.dump(2) << "\n";
    return 0;
  }
  throw InputError("experiment: unknown experiment '" + o.name +
                   "' (run 'inspect3d experiment --list')");
}
}  // namespace

void add_experiment_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ExperimentCliOptions>();
  CLI::App* sub =
      app.add_subcommand("experiment", "Run a seeded accuracy experiment (docs/accuracy.md)");
  sub->add_option("name", o->name, "Experiment name (see --list)");
  sub->add_flag("--list", o->list, "List the experiments");
  sub->add_flag("--json", o->json, "Print one JSON object with the figures");
  sub->add_option("--seed", o->run.seed, "Random seed")->capture_default_str();
  sub->add_option("--work-dir", o->run.work_dir,
                  "Write the experiment's inputs here (new or empty directory) so a peer tool "
                  "can run on the same data (scripts/*_peer.py)");
  sub->add_option("--case", o->run.cases,
                  "Run only this case of the experiment (repeatable; --list shows the cases)");
  sub->add_flag("--quick", o->run.quick,
                "Smaller problem sizes (for tests; figures not comparable)");
  sub->add_option("--data,--shared-data", o->data,
                  "Shared data folder, for the real-data experiments and the bunny (default: "
                  "$INSPECT3D_DATA, else the shared/data found in a folder above the "
                  "executable)");
  sub->add_flag("--quiet,-q", o->quiet, "No progress display (it is shown only on a terminal)");
  sub->callback([o, &exit_code] { exit_code = run_experiment(*o); });
}

}  // namespace inspect3d::cli
