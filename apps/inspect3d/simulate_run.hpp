#pragma once
// Shared by `inspect3d simulate` and `inspect3d demo`: build scene and rig, render, write.
#include <string>

#include "inspect3d/sim/renderer.hpp"

namespace inspect3d::cli {

struct SimulateOptions {
  std::string scene = "end_cover";  ///< scene name (sim::scene_names()) or scene JSON file
  std::string rig = "default";      ///< rig JSON file, or "default" for core default_rig()
  std::string sequence = "gray_phase";
  std::string out = "capture";
  sim::RenderSettings render;
};

/// Renders and writes the capture, then prints one summary line per thing written, naming the
/// output `shown_out` (default: o.out). Returns the exit code (0). Bad input, the output path
/// included (check_output_path), throws InputError before anything is rendered or written.
int run_simulation(const SimulateOptions& o, const std::string& shown_out = {});

}  // namespace inspect3d::cli
