#pragma once
// Shared by `inspect3d simulate` and `inspect3d demo`: build scene and rig, render, write.
#include <cstdint>
#include <string>

#include "inspect3d/sim/renderer.hpp"

namespace inspect3d::cli {

struct SimulateOptions {
  std::string scene = "end_cover";  ///< scene name (sim::scene_names()) or scene JSON file
  std::string rig = "default";      ///< rig JSON file, or "default" for core default_rig()
  std::string sequence = "gray_phase";
  std::string out = "capture";
  sim::RenderSettings render;
  // Hand-turned sequences (--motion hand-turned): OUT/poses.json + one view per pose.
  std::string motion = "none";        ///< none | hand-turned
  int views = 24;                     ///< views of a hand-turned sequence
  std::string poses;                  ///< poses.json to render instead of generated poses
  std::uint64_t motion_seed = 1;      ///< seed of the generated hand motion
  std::string texture = "none";       ///< none | speckle: printed/painted solid texture
  std::string view_kind = "capture";  ///< capture (fringe sequence) | cloud (fast organized PLY)
  int binning = 1;                    ///< camera binning (2: 1280x960 -> 640x480)
};

/// Hand-turned sequence: builds the poses (or reads o.poses), renders every view, writes
/// OUT/poses.json and OUT/view_NNN (a capture directory) or OUT/view_NNN.ply, atomically.
int run_motion_simulation(const SimulateOptions& o);

/// Renders and writes the capture, then prints one summary line per thing written, naming the
/// output `shown_out` (default: o.out). Returns the exit code (0). Bad input, the output path
/// included (check_output_path), throws InputError before anything is rendered or written.
int run_simulation(const SimulateOptions& o, const std::string& shown_out = {});

}  // namespace inspect3d::cli
