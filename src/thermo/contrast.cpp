#include "inspect3d/thermo/contrast.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace inspect3d::thermo {

ImageU8 mask_from_rects(int width, int height, const std::vector<PixelRect>& rects) {
  ImageU8 mask(width, height, 0);
  for (const PixelRect& r : rects)
    for (int y = std::max(0, r.y); y < std::min(height, r.y + r.height); ++y)
      for (int x = std::max(0, r.x); x < std::min(width, r.x + r.width); ++x) mask(x, y) = 255;
  return mask;
}

MaskedStats masked_stats(const float* map, const ImageU8& mask) {
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (size_t i = 0; i < mask.pixels.size(); ++i)
    if (mask.pixels[i] > 0) {
      sum += map[i];
      sum2 += static_cast<double>(map[i]) * map[i];
      ++n;
    }
  if (n == 0) return {std::numeric_limits<double>::quiet_NaN(), 0.0, 0};
  const double mean = sum / n;
  return {mean, std::sqrt(std::max(0.0, sum2 / n - mean * mean)), n};
}

double median_of(const ImageF& map) {
  std::vector<float> v = map.pixels;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

ImageF contrast_against(const ImageF& map, const ImageU8& sound) {
  const MaskedStats s =
      sound.same_size(map) ? masked_stats(map.pixels.data(), sound) : MaskedStats{0.0, 0.0, 0};
  const double reference = s.count > 0 ? s.mean : median_of(map);
  ImageF out(map.width, map.height);
  for (size_t i = 0; i < map.pixels.size(); ++i)
    out.pixels[i] = static_cast<float>(map.pixels[i] - reference);
  return out;
}

}  // namespace inspect3d::thermo
