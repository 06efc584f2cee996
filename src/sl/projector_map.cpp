// sl module
#include "inspect3d/sl/projector_map.hpp"

#include <algorithm>

namespace inspect3d::sl {

size_t ProjectorMap::count_valid() const {
  return static_cast<size_t>(std::count(valid.pixels.begin(), valid.pixels.end(), std::uint8_t{1}));
}

std::string ProjectorMap::empty_reason() const {
  const std::string what = "no valid pixels in the projector map";
  if (status.empty()) return what;
  return status.rfind("no valid pixels", 0) == 0 ? status : what + ": " + status;
}

}  // namespace inspect3d::sl
