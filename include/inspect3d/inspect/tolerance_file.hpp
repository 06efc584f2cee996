#pragma once
// Tolerances per region and fixture exclusions from a JSON file (`inspect --tolerance-file`):
//   {
//     "tolerance_mm": 0.1,                      // or {"lower": -0.05, "upper": 0.15}
//     "regions": [ {"name": "sealing face", "box_mm": {"min": [x,y,z], "max": [x,y,z]},
//                   "tolerance_mm": 0.02} ],    // first region containing a point wins
//     "exclusions": [ {"name": "clamp", "box_mm": {"min": [...], "max": [...]}} ]
//   }
// Boxes are axis-aligned in the reference frame, mm. Schema: docs/inspection-report.md.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "inspect3d/inspect/pipeline.hpp"

namespace inspect3d::inspect {

struct TolerancePlan {
  std::optional<ToleranceBand> tolerance;  ///< absent: the command line's --tolerance
  std::vector<ToleranceRegion> regions;
  std::vector<Eigen::AlignedBox3d> exclusions;
  std::vector<std::string> exclusion_names;
};

/// Parses the JSON value; `where` (the file name) prefixes every message. InputError names the
/// field for a wrong type, a non-finite number, lower >= upper, min > max or an unknown key.
[[nodiscard]] TolerancePlan parse_tolerance_plan(const nlohmann::json& j, const std::string& where);
[[nodiscard]] TolerancePlan read_tolerance_plan(const std::filesystem::path& path);

}  // namespace inspect3d::inspect
