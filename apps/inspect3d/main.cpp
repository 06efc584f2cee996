// inspect3d: industrial optical 3D inspection from the command line.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <exception>
#include <new>
#include <string>

#include "commands.hpp"
#include "inspect3d/core/error.hpp"

namespace {

/// One line on stderr: newlines of the message (e.g. from a library's what()) become spaces.
void print_error(std::string message) {
  std::replace(message.begin(), message.end(), '\n', ' ');
  std::fprintf(stderr, "inspect3d: error: %s\n", message.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"inspect3d: structured-light 3D capture, registration and defect inspection"};
  app.set_version_flag("--version", std::string("inspect3d ") + INSPECT3D_VERSION);
  app.require_subcommand(1);
  int exit_code = 0;
  using namespace inspect3d::cli;
  add_demo_command(app, exit_code);
  add_simulate_command(app, exit_code);
  add_patterns_command(app, exit_code);
  add_reconstruct_command(app, exit_code);
  add_calibrate_command(app, exit_code);
  add_rig_command(app, exit_code);
  add_capture_command(app, exit_code);
  add_register_command(app, exit_code);
  add_library_command(app, exit_code);
  add_model_command(app, exit_code);
  add_inspect_command(app, exit_code);
  add_experiment_command(app, exit_code);
  add_thermo_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const inspect3d::InputError& e) {
    print_error(e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    // Readers bound what they allocate by what the input holds; this is a genuine shortage.
    print_error(
        "out of memory (std::bad_alloc): the input or the requested sizes are too large "
        "for this machine");
    return 2;
  } catch (const std::exception& e) {
    print_error(e.what());
    return 2;
  } catch (...) {
    print_error("unknown exception");
    return 2;
  }
  return exit_code;
}
