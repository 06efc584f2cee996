// Local normalization of a view's texture for the photometric refinement (photometric.hpp).
#include <algorithm>
#include <cmath>

#include "inspect3d/register/photometric.hpp"

namespace inspect3d::reg {
namespace {

// Summed-area table of w x h values, (w + 1) x (h + 1) with a zero first row and column.
std::vector<double> integral(int w, int h, const std::vector<double>& v) {
  std::vector<double> s(static_cast<size_t>(w + 1) * static_cast<size_t>(h + 1), 0.0);
  for (int y = 0; y < h; ++y) {
    double row = 0.0;
    for (int x = 0; x < w; ++x) {
      row += v[static_cast<size_t>(y) * w + x];
      s[static_cast<size_t>(y + 1) * (w + 1) + x + 1] =
          s[static_cast<size_t>(y) * (w + 1) + x + 1] + row;
    }
  }
  return s;
}

double box_sum(const std::vector<double>& s, int w, int x0, int y0, int x1, int y1) {
  const auto at = [&](int x, int y) { return s[static_cast<size_t>(y) * (w + 1) + x]; };
  return at(x1, y1) - at(x0, y1) - at(x1, y0) + at(x0, y0);
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

void add_gradients(NormalizedTexture& t) {
  const int w = t.width, h = t.height;
  for (int y = 1; y + 1 < h; ++y) {
    for (int x = 1; x + 1 < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (!t.ok[i] || !t.ok[i - 1] || !t.ok[i + 1] || !t.ok[i - w] || !t.ok[i + w]) continue;
      t.gx[i] = 0.5f * (t.value[i + 1] - t.value[i - 1]);
      t.gy[i] = 0.5f * (t.value[i + w] - t.value[i - w]);
      t.ok_grad[i] = 1;
    }
  }
}

}  // namespace

std::optional<NormalizedTexture::Sample> NormalizedTexture::bilinear(double u, double v) const {
  if (!(u >= 0.0 && v >= 0.0)) return std::nullopt;  // also rejects NaN
  const int x0 = static_cast<int>(u), y0 = static_cast<int>(v);
  if (x0 + 1 >= width || y0 + 1 >= height) return std::nullopt;
  const size_t i = static_cast<size_t>(y0) * width + x0;
  const size_t idx[4] = {i, i + 1, i + width, i + width + 1};
  for (size_t k : idx)
    if (!ok_grad[k]) return std::nullopt;
  const double fx = u - x0, fy = v - y0;
  const double wt[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
  Sample s;
  for (int k = 0; k < 4; ++k) {
    s.value += wt[k] * value[idx[k]];
    s.gx += wt[k] * gx[idx[k]];
    s.gy += wt[k] * gy[idx[k]];
  }
  return s;
}

NormalizedTexture normalize_texture(const PointCloud& cloud, int radius, double floor_fraction) {
  NormalizedTexture t;
  const ScalarField* tex = cloud.scalar("texture");
  if (!cloud.organized() || tex == nullptr || tex->values.size() != cloud.size()) return t;
  const int w = cloud.width, h = cloud.height;
  const size_t n = cloud.size();
  std::vector<double> m(n, 0.0), s1(n, 0.0), s2(n, 0.0), lit;
  for (size_t i = 0; i < n; ++i) {
    const double v = tex->values[i];
    if (!cloud.is_valid(i) || !cloud.positions[i].allFinite() || !std::isfinite(v)) continue;
    m[i] = 1.0, s1[i] = v, s2[i] = v * v;
    lit.push_back(v);
  }
  const double floor = std::max(floor_fraction * median_of(lit), 1e-12);
  const std::vector<double> M = integral(w, h, m), S1 = integral(w, h, s1), S2 = integral(w, h, s2);
  t.width = w, t.height = h;
  t.value.assign(n, 0.0f), t.gx.assign(n, 0.0f), t.gy.assign(n, 0.0f);
  t.ok.assign(n, 0), t.ok_grad.assign(n, 0);
  const double min_count = (2.0 * radius + 1) * (2.0 * radius + 1) / 3.0;
  for (int y = 0; y < h; ++y) {
    const int y0 = std::max(0, y - radius), y1 = std::min(h, y + radius + 1);
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (m[i] == 0.0) continue;
      const int x0 = std::max(0, x - radius), x1 = std::min(w, x + radius + 1);
      const double c = box_sum(M, w, x0, y0, x1, y1);
      if (c < min_count) continue;  // a silhouette corner: too little to normalize by
      const double mean = box_sum(S1, w, x0, y0, x1, y1) / c;
      const double var = std::max(0.0, box_sum(S2, w, x0, y0, x1, y1) / c - mean * mean);
      t.value[i] = static_cast<float>((s1[i] - mean) / std::max(std::sqrt(var), floor));
      t.ok[i] = 1;
    }
  }
  add_gradients(t);
  return t;
}

}  // namespace inspect3d::reg
