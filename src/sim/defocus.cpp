#include "defocus.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace inspect3d::sim::detail {

float blur_level(double sigma_px) {
  if (!(sigma_px > 0.0)) return 0.0f;
  const int last = static_cast<int>(kBlurSigmasPx.size()) - 1;
  if (sigma_px >= kBlurSigmasPx[last]) return static_cast<float>(last);
  int k = 0;
  while (sigma_px >= kBlurSigmasPx[k + 1]) ++k;
  const double frac = (sigma_px - kBlurSigmasPx[k]) / (kBlurSigmasPx[k + 1] - kBlurSigmasPx[k]);
  return static_cast<float>(k + frac);
}

namespace {

std::vector<float> gaussian_kernel(double sigma) {
  const int radius = std::max(1, static_cast<int>(std::ceil(3.0 * sigma)));
  std::vector<float> k(2 * radius + 1);
  double sum = 0.0;
  for (int i = -radius; i <= radius; ++i) sum += std::exp(-0.5 * i * i / (sigma * sigma));
  for (int i = -radius; i <= radius; ++i)
    k[i + radius] = static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)) / sum);
  return k;
}

// One 1-D pass along x (horizontal) or y, edge replicated. Interior pixels skip the clamping.
ImageF convolve(const ImageF& in, const std::vector<float>& k, bool horizontal) {
  ImageF out(in.width, in.height);
  const int r = static_cast<int>(k.size() / 2);
  const int n = horizontal ? in.width : in.height;
  const ptrdiff_t stride = horizontal ? 1 : in.width;
  tbb::parallel_for(0, in.height, [&](int y) {
    float* dst = out.row(y);
    for (int x = 0; x < in.width; ++x) {
      const int pos = horizontal ? x : y;
      const float* centre = in.row(y) + x;
      float acc = 0.0f;
      if (pos >= r && pos + r < n) {
        for (int i = -r; i <= r; ++i) acc += k[i + r] * centre[i * stride];
      } else {
        for (int i = -r; i <= r; ++i)
          acc += k[i + r] * centre[(std::clamp(pos + i, 0, n - 1) - pos) * stride];
      }
      dst[x] = acc;
    }
  });
  return out;
}

}  // namespace

ImageF gaussian_blur(const ImageF& img, double sigma_px) {
  if (!(sigma_px > 0.0) || img.empty()) return img;
  const std::vector<float> k = gaussian_kernel(sigma_px);
  return convolve(convolve(img, k, true), k, false);
}

std::vector<ImageF> blur_ladder(const ImageF& img, int max_level) {
  std::vector<ImageF> ladder{img};
  for (int k = 1; k <= max_level; ++k) {
    const double s0 = kBlurSigmasPx[k - 1], s1 = kBlurSigmasPx[k];
    ladder.push_back(gaussian_blur(ladder.back(), std::sqrt(s1 * s1 - s0 * s0)));
  }
  return ladder;
}

ImageF layered_blur(const ImageF& img, const BulkVector<float>& level) {
  const float top = level.empty() ? 0.0f : *std::max_element(level.begin(), level.end());
  if (!(top > 0.0f)) return img;
  const int max_level =
      std::min(static_cast<int>(std::ceil(top)), static_cast<int>(kBlurSigmasPx.size()) - 1);
  const std::vector<ImageF> ladder = blur_ladder(img, max_level);
  ImageF out(img.width, img.height);
  tbb::parallel_for(size_t{0}, img.size(), [&](size_t i) {
    const float l = level[i];
    const int k = std::min(static_cast<int>(l), max_level);
    const float f = l - k;
    const float a = ladder[k].pixels[i];
    out.pixels[i] = f > 0.0f ? a + f * (ladder[k + 1].pixels[i] - a) : a;
  });
  return out;
}

}  // namespace inspect3d::sim::detail
