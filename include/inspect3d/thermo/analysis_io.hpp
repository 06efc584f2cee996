#pragma once
// Output of a thermogram analysis (what `inspect3d thermo analyze` writes), atomically:
//   OUT/flaws.json      method, chosen map, threshold, each flaw (bounds, area, centroid,
//                       contrast, blind frequency, depth) and the index of the images
//   OUT/<map>.png       16-bit PNG of each map: value = offset + scale * DN (in flaws.json)
//   OUT/contrast.png    the segmented map minus its background (+ contrast.npy, float32 exact)
//   OUT/flaws_mask.png  8-bit: flaw k (in flaws.json order) has value k (0 = sound)
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "inspect3d/thermo/analyze.hpp"

namespace inspect3d::thermo {

/// flaws.json as a JSON value (`input` and `pixel_mm` describe the thermogram; pixel_mm 0 =
/// unknown, then no mm^2 areas). `images` holds one {file, what, offset, scale} per map once
/// they are written; write_analysis fills it.
[[nodiscard]] nlohmann::json analysis_json(const Analysis& a, const std::string& input,
                                           double pixel_mm, const nlohmann::json& images);

/// Writes the directory (write_directory_atomically: nothing half-written is left behind, and
/// the output-path policy of core/atomic_file.hpp applies, with `input` as an input path).
void write_analysis(const std::filesystem::path& dir, const Analysis& a,
                    const std::filesystem::path& input, double pixel_mm);

}  // namespace inspect3d::thermo
