#pragma once
// Each subcommand lives in its own cmd_<name>.cpp and registers itself on the root app. The
// callback stores its exit code in `exit_code` (0 ok, 1 inspection failed tolerance, 2 bad input);
// exceptions propagate to main(), which prints one line and exits 2.
#include <CLI/CLI.hpp>

namespace inspect3d::cli {

void add_patterns_command(CLI::App& app, int& exit_code);
void add_simulate_command(CLI::App& app, int& exit_code);
void add_demo_command(CLI::App& app, int& exit_code);
void add_reconstruct_command(CLI::App& app, int& exit_code);
void add_calibrate_command(CLI::App& app, int& exit_code);
void add_experiment_command(CLI::App& app, int& exit_code);
void add_register_command(CLI::App& app, int& exit_code);
void add_library_command(CLI::App& app, int& exit_code);
void add_model_command(CLI::App& app, int& exit_code);
void add_inspect_command(CLI::App& app, int& exit_code);
void add_thermo_command(CLI::App& app, int& exit_code);
void add_rig_command(CLI::App& app, int& exit_code);
void add_capture_command(CLI::App& app, int& exit_code);

}  // namespace inspect3d::cli
