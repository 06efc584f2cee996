#pragma once
// write_capture (renderer.hpp) with a callback after each frame, for a progress display. Kept
// apart from renderer.hpp so the renderer's many users do not depend on it.
#include <filesystem>
#include <functional>

#include "inspect3d/sim/renderer.hpp"

namespace inspect3d::sim {

/// Called with (frames written, frames in the sequence) after each frame; may be empty.
using FrameProgress = std::function<void(int done, int total)>;

/// write_capture(dir, scene, rig, sequence, settings), calling `progress` after each frame.
void write_capture(const std::filesystem::path& dir, const Scene& scene, const Rig& rig,
                   const SequenceSpec& sequence, const RenderSettings& settings,
                   const FrameProgress& progress);

}  // namespace inspect3d::sim
