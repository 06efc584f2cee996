#pragma once
// Shared pieces of the real-data experiments statue_real and slstudio_skull: finding the repo's
// capture manifests (data/real/<set>) and wall-clock timing.
#include <chrono>
#include <filesystem>
#include <string>

#include "experiment.hpp"

namespace inspect3d::cli::exp {

/// data/real/<set> of the repo (a directory with manifest.json). The manifests point at
/// ../../../../shared/data, so the repo sits beside shared/: looked for from the working
/// directory (repo root or a build directory in it) and among the siblings of shared/.
/// InputError when not found.
[[nodiscard]] std::filesystem::path real_capture_dir(const ExperimentOptions& o,
                                                     const std::string& set);

/// Milliseconds since `start` (steady clock).
[[nodiscard]] inline double elapsed_ms(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace inspect3d::cli::exp
