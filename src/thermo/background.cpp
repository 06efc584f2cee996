// Robust polynomial background of a contrast map (contrast.hpp).
#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "inspect3d/thermo/contrast.hpp"

namespace inspect3d::thermo {
namespace {

/// Monomials x^i y^j, i + j <= degree, of coordinates scaled to [-1, 1] (conditioning).
Eigen::MatrixXd monomials(int width, int height, int degree) {
  const int terms = (degree + 1) * (degree + 2) / 2;
  Eigen::MatrixXd a(static_cast<Eigen::Index>(width) * height, terms);
  const double cx = 0.5 * (width - 1), cy = 0.5 * (height - 1);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double u = cx > 0 ? (x - cx) / cx : 0.0, v = cy > 0 ? (y - cy) / cy : 0.0;
      int t = 0;
      for (int i = 0; i <= degree; ++i)
        for (int j = 0; j + i <= degree; ++j)
          a(static_cast<Eigen::Index>(y) * width + x, t++) = std::pow(u, i) * std::pow(v, j);
    }
  return a;
}

bool inside_margin(int x, int y, int w, int h, int margin) {
  return x >= margin && y >= margin && x < w - margin && y < h - margin;
}

ImageF polynomial_residual(const ImageF& map, const BackgroundParams& p) {
  const int w = map.width, h = map.height;
  const Eigen::MatrixXd a = monomials(w, h, p.degree);
  const Eigen::Map<const Eigen::VectorXf> values(map.pixels.data(), map.pixels.size());
  const Eigen::VectorXd y = values.cast<double>();
  std::vector<char> use(map.pixels.size());
  for (int yy = 0; yy < h; ++yy)
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(yy) * w + x;
      use[i] = inside_margin(x, yy, w, h, p.margin_px) &&
               (!p.sound.same_size(map) || p.sound.pixels[i] > 0);
    }
  Eigen::VectorXd residual = y;
  for (int round = 0; round < std::max(1, p.iterations); ++round) {
    std::vector<Eigen::Index> rows;
    for (size_t i = 0; i < use.size(); ++i)
      if (use[i]) rows.push_back(static_cast<Eigen::Index>(i));
    if (rows.size() < static_cast<size_t>(a.cols())) break;
    const Eigen::MatrixXd as = a(rows, Eigen::all);
    const Eigen::VectorXd c = as.colPivHouseholderQr().solve(y(rows));
    residual = y - a * c;
    ImageF kept(static_cast<int>(rows.size()), 1);
    for (size_t k = 0; k < rows.size(); ++k) kept.pixels[k] = static_cast<float>(residual(rows[k]));
    const double med = median_of(kept), sigma = robust_sigma(kept);
    for (Eigen::Index row : rows) use[row] = std::abs(residual(row) - med) < 2.5 * sigma;
  }
  ImageF out(w, h, 0.0f);
  for (int yy = 0; yy < h; ++yy)
    for (int x = 0; x < w; ++x)
      if (inside_margin(x, yy, w, h, p.margin_px))
        out(x, yy) = static_cast<float>(residual(static_cast<Eigen::Index>(yy) * w + x));
  return out;
}

}  // namespace

double robust_sigma(const ImageF& map) {
  const double med = median_of(map);
  ImageF dev(map.width, map.height);
  for (size_t i = 0; i < map.pixels.size(); ++i)
    dev.pixels[i] = static_cast<float>(std::abs(map.pixels[i] - med));
  return 1.4826 * median_of(dev);
}

ImageF remove_background(const ImageF& map, const BackgroundParams& params) {
  if (params.kind == BackgroundKind::SoundMean) return contrast_against(map, params.sound);
  return polynomial_residual(map, params);
}

}  // namespace inspect3d::thermo
