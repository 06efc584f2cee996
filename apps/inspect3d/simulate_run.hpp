#pragma once
// Shared by `inspect3d simulate` and `inspect3d demo`: build scene and rig, render, write.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "inspect3d/core/capture.hpp"
#include "inspect3d/core/rig.hpp"
#include "inspect3d/sim/renderer.hpp"
#include "inspect3d/sim/scene.hpp"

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
  std::string data;                   ///< --data: shared data folder (data_paths.hpp)
  bool quiet = false;                 ///< no progress display
};

/// The scene of --scene: a name or a scene file (sim::build_scene); "bunny" reads its mesh from
/// the shared data folder (data_paths.hpp: --data, INSPECT3D_DATA or beside the checkout).
[[nodiscard]] sim::Scene scene_from_arg(const std::string& arg, const std::string& data_flag);

/// A rig JSON file, or "default" (core default_rig()).
[[nodiscard]] Rig rig_from_arg(const std::string& arg);

/// Per camera of a written capture, the pixels where it sees a surface the projector lights
/// (its ground-truth mask).
[[nodiscard]] std::vector<size_t> lit_pixels_per_camera(const std::filesystem::path& capture_dir,
                                                        const CaptureManifest& m);

/// Exit code of a finished simulation: 1 with a warning when `lit_pixels` (pixels where a camera
/// sees a surface the projector lights, over all cameras and views) is 0, else 0.
[[nodiscard]] int check_any_lit(size_t lit_pixels);

/// Hand-turned sequence: builds the poses (or reads o.poses), renders every view, writes
/// OUT/poses.json and OUT/view_NNN (a capture directory) or OUT/view_NNN.ply, atomically.
int run_motion_simulation(const SimulateOptions& o);

/// Renders and writes the capture, then prints one summary line per thing written, naming the
/// output `shown_out` (default: o.out). Returns the exit code (0). Bad input, the output path
/// included (check_output_path), throws InputError before anything is rendered or written.
int run_simulation(const SimulateOptions& o, const std::string& shown_out = {});

}  // namespace inspect3d::cli
