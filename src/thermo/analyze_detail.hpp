#pragma once
// Internals of analyze.cpp shared with analyze_maps.cpp.
#include <limits>
#include <string>
#include <vector>

#include "inspect3d/thermo/analyze.hpp"

namespace inspect3d::thermo::detail {

struct MethodMaps {
  std::vector<ImageF> candidates;  ///< maps that may be segmented
  std::vector<std::string> candidate_what;
  std::vector<NamedImage> images;  ///< maps written out
  int first_index = 0;             ///< index the first candidate has (PPT: bin 1, PCT: EOF 1)
  int first_candidate = 0;         ///< first candidate the automatic choice considers
  double max_noise = std::numeric_limits<double>::infinity();  ///< noisier maps are not chosen
};

[[nodiscard]] ImageF inner(const ImageF& img, int margin);
[[nodiscard]] MethodMaps ppt_maps(const PptResult& r, int max_bins);
[[nodiscard]] MethodMaps tsr_maps(const TsrResult& r);
[[nodiscard]] MethodMaps pct_maps(const PctResult& r);
struct Significance {
  double score = 0.0;  ///< largest smoothed |contrast| over the smoothed noise
  double noise = 0.0;  ///< per-pixel noise estimate of the map
};
[[nodiscard]] Significance significance(const ImageF& contrast, int margin, const ImageU8& sound);

}  // namespace inspect3d::thermo::detail
