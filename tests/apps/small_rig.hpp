#pragma once
// A 160x120 camera / 128x96 projector rig for the CLI tests, so a full sequence renders in well
// under a second (shared by the simulate and output-safety tests).
#include <filesystem>
#include <fstream>

#include "inspect3d/core/rig.hpp"

namespace inspect3d::test {

/// Writes the rig as `dir`/small_rig.json and returns that path.
inline std::filesystem::path write_small_rig(const std::filesystem::path& dir) {
  Rig rig = default_rig();
  auto& cam = rig.cameras[0].device.model;
  cam.width = 160, cam.height = 120;
  cam.K(0, 0) = cam.K(1, 1) = 460.0;
  cam.K(0, 2) = 79.5, cam.K(1, 2) = 59.5;
  auto& proj = rig.projector.device.model;
  proj.width = 128, proj.height = 96;
  proj.K(0, 0) = proj.K(1, 1) = 300.0;
  proj.K(0, 2) = 63.5, proj.K(1, 2) = 47.5;
  const std::filesystem::path p = dir / "small_rig.json";
  std::ofstream(p) << rig_to_json(rig).dump(2);
  return p;
}

}  // namespace inspect3d::test
