#pragma once
// Shared pieces of the real-data experiments statue_real and slstudio_skull: finding the repo's
// capture manifests (data/real/<set>) and wall-clock timing.
#include <chrono>
#include <filesystem>
#include <string>

#include "experiment.hpp"

namespace inspect3d::cli::exp {

/// data/real/<set> of the repo (a directory with manifest.json): cli::real_capture_dir
/// (data_paths.hpp) with the experiment's data folder and executable. InputError when not found.
[[nodiscard]] std::filesystem::path real_capture_dir(const ExperimentOptions& o,
                                                     const std::string& set);

/// Milliseconds since `start` (steady clock).
[[nodiscard]] inline double elapsed_ms(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace inspect3d::cli::exp
