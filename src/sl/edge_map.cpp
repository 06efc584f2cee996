#include "sl/edge_map.hpp"

#include <algorithm>
#include <cmath>

namespace inspect3d::sl::detail {

void fill_row_from_edges(std::vector<EdgeSample>& edges, int n, int row, float* coord, float* sigma,
                         std::uint8_t* valid, std::vector<EdgePoint>& points) {
  std::sort(edges.begin(), edges.end(),
            [](const EdgeSample& a, const EdgeSample& b) { return a.x < b.x; });
  auto neighbour_pair = [&](size_t k) {
    return std::fabs(std::fabs(edges[k + 1].u - edges[k].u) - 1.0f) < 1e-3f &&
           edges[k + 1].x > edges[k].x;
  };
  for (size_t k = 0; k < edges.size(); ++k) {
    // Local |du/dx| for this edge's sigma_coord: from a neighbour one column away.
    float dudx = NAN;
    if (k + 1 < edges.size() && neighbour_pair(k))
      dudx = 1.0f / (edges[k + 1].x - edges[k].x);
    else if (k > 0 && neighbour_pair(k - 1))
      dudx = 1.0f / (edges[k].x - edges[k - 1].x);
    points.push_back({edges[k].x, static_cast<float>(row), edges[k].u, edges[k].sigma_x,
                      edges[k].sigma_x * dudx});
  }
  for (size_t k = 0; k + 1 < edges.size(); ++k) {
    if (!neighbour_pair(k)) continue;
    const EdgeSample& e0 = edges[k];
    const EdgeSample& e1 = edges[k + 1];
    const float dx = e1.x - e0.x, du = e1.u - e0.u;
    const int x0 = std::max(0, static_cast<int>(std::ceil(e0.x)));
    const int x1 = std::min(n - 1, static_cast<int>(std::floor(e1.x)));
    for (int x = x0; x <= x1; ++x) {
      const float t = (x - e0.x) / dx;
      const float a = (1.0f - t) * e0.sigma_x, b = t * e1.sigma_x;
      coord[x] = e0.u + t * du;
      sigma[x] = std::fabs(du / dx) * std::sqrt(a * a + b * b);
      valid[x] = 1;
    }
  }
}

int column_from_gray_and_johnson(int c, int r, int m, int words) {
  if (c < 0 || c >= words || r < 0 || r >= 2 * m) return -1;
  const int q = r % m;  // position inside the strip
  if ((c & 1) == r / m) return c * m + q;
  // Gray word off by one: the neighbour whose column is nearer word c's interval.
  const bool up_ok = c + 1 < words, down_ok = c - 1 >= 0;
  const bool prefer_up = q + 0.5 < m - 0.5 - q;
  if (up_ok && (prefer_up || !down_ok)) return (c + 1) * m + q;
  if (down_ok) return (c - 1) * m + q;
  return -1;
}

ImageF transpose(const ImageF& img) {
  ImageF t(img.height, img.width);
  constexpr int kBlock = 32;
  for (int y0 = 0; y0 < img.height; y0 += kBlock)
    for (int x0 = 0; x0 < img.width; x0 += kBlock)
      for (int y = y0; y < std::min(img.height, y0 + kBlock); ++y)
        for (int x = x0; x < std::min(img.width, x0 + kBlock); ++x) t(y, x) = img(x, y);
  return t;
}

void transpose_into(const AxisMaps& m, const AxisTarget& out) {
  // m is (w' = h) x (h' = w); out has width w = m.height.
  const int w = m.coord.height, h = m.coord.width;
  for (int y = 0; y < h; ++y) {
    const size_t row0 = out.row0(y);
    for (int x = 0; x < w; ++x) {
      out.coord[row0 + x] = m.coord(y, x);
      out.sigma[row0 + x] = m.sigma(y, x);
      out.valid[row0 + x] = m.valid(y, x);
      if (out.texture) out.texture[row0 + x] = m.texture(y, x);
      if (out.modulation) out.modulation[row0 + x] = m.modulation(y, x);
    }
  }
}

double edge_family_global_noise(const DecodeContext& ctx, const AxisLayout& a) {
  // An edge or line sample pair has one lit and one dark sample (f_P and f_N, or the flanks of
  // a line), so the per-sample noise that sigma_D = sqrt(2) sigma_I assumes is the RMS of the
  // lit and dark noise; the white frame alone overstates it (measured ~1.5x with shot noise).
  if (ctx.layout.white >= 0 && ctx.layout.black >= 0) {
    const double w = estimate_noise_dn(ctx.frames[ctx.layout.white]);
    const double b = estimate_noise_dn(ctx.frames[ctx.layout.black]);
    return std::sqrt(0.5 * (w * w + b * b));
  }
  if (ctx.layout.white >= 0) return estimate_noise_dn(ctx.frames[ctx.layout.white]);
  if (!a.strips.pos.empty())
    return std::sqrt(2.0) *
           estimate_noise_dn(mean_of(ctx.frames[a.strips.pos[0]], ctx.frames[a.strips.neg[0]]));
  if (!a.gray.neg.empty())
    return std::sqrt(2.0) *
           estimate_noise_dn(mean_of(ctx.frames[a.gray.pos[0]], ctx.frames[a.gray.neg[0]]));
  return estimate_noise_dn(ctx.frames[a.lines.frames[0]]);  // overestimates (line structure)
}

}  // namespace inspect3d::sl::detail
