#include "inspect3d/cloud/edges.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "inspect3d/core/error.hpp"

namespace inspect3d::cloud {

namespace {

bool usable(const PointCloud& c, size_t i) { return c.is_valid(i) && c.positions[i].allFinite(); }

// Median distance between horizontally adjacent usable pixels (the view's sampling step).
double median_spacing(const PointCloud& c) {
  std::vector<float> d;
  for (int y = 0; y < c.height; y += 2)
    for (int x = 0; x + 1 < c.width; ++x) {
      const size_t i = static_cast<size_t>(y) * c.width + x;
      if (usable(c, i) && usable(c, i + 1))
        d.push_back((c.positions[i] - c.positions[i + 1]).norm());
    }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

// Seeds: usable pixels with an unusable 4-neighbour inside the grid, or one across a jump.
std::vector<std::uint8_t> edge_seeds(const PointCloud& c, double max_step) {
  const int w = c.width, h = c.height;
  std::vector<std::uint8_t> seed(c.size(), 0);
  const float max_sq = static_cast<float>(max_step * max_step);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (!usable(c, i)) continue;
      const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
      for (int k = 0; k < 4 && !seed[i]; ++k) {
        if (nx[k] < 0 || ny[k] < 0 || nx[k] >= w || ny[k] >= h) continue;
        const size_t j = static_cast<size_t>(ny[k]) * w + nx[k];
        if (!usable(c, j) || (c.positions[i] - c.positions[j]).squaredNorm() > max_sq) seed[i] = 1;
      }
    }
  return seed;
}

// Separable box dilation of a 0/1 mask by r pixels.
std::vector<std::uint8_t> dilate(const std::vector<std::uint8_t>& m, int w, int h, int r) {
  std::vector<std::uint8_t> row(m.size(), 0), out(m.size(), 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (!m[i]) continue;
      for (int dx = std::max(0, x - r); dx <= std::min(w - 1, x + r); ++dx)
        row[static_cast<size_t>(y) * w + dx] = 1;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (!row[i]) continue;
      for (int dy = std::max(0, y - r); dy <= std::min(h - 1, y + r); ++dy)
        out[static_cast<size_t>(dy) * w + x] = 1;
    }
  return out;
}

}  // namespace

size_t remove_edge_points(PointCloud& cloud, const EdgeParams& params) {
  if (params.margin_px < 0) throw InputError("remove_edge_points: margin_px must be >= 0");
  if (!(params.jump_factor > 1.0)) throw InputError("remove_edge_points: jump_factor must be > 1");
  if (!cloud.organized() || cloud.size() != static_cast<size_t>(cloud.width) * cloud.height)
    return 0;
  const double spacing = median_spacing(cloud);
  if (!(spacing > 0)) return 0;
  const std::vector<std::uint8_t> edge = dilate(edge_seeds(cloud, params.jump_factor * spacing),
                                                cloud.width, cloud.height, params.margin_px);
  if (cloud.valid.empty()) cloud.valid.assign(cloud.size(), 1);
  size_t marked = 0;
  for (size_t i = 0; i < cloud.size(); ++i)
    if (edge[i] && cloud.valid[i]) {
      cloud.valid[i] = 0;
      ++marked;
    }
  return marked;
}

}  // namespace inspect3d::cloud
