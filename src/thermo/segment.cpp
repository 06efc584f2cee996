#include "inspect3d/thermo/segment.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "inspect3d/core/format.hpp"
#include "inspect3d/thermo/contrast.hpp"

namespace inspect3d::thermo {
namespace {

bool is_flaw(float c, double threshold, Polarity pol) {
  switch (pol) {
    case Polarity::Positive:
      return c > threshold;
    case Polarity::Negative:
      return c < -threshold;
    case Polarity::Either:
      break;
  }
  return std::abs(c) > threshold;
}

/// The component's peak: the largest |3 x 3 mean| of the contrast over its pixels, robust to one
/// noisy pixel and, unlike a percentile of the component's values, independent of how far out
/// in the tail the detection threshold cut the component.
double component_peak(const ImageF& smoothed, const ImageU8& component) {
  double peak = 0.0;
  for (size_t i = 0; i < component.pixels.size(); ++i)
    if (component.pixels[i])
      peak = std::max(peak, std::abs(static_cast<double>(smoothed.pixels[i])));
  return peak;
}

ImageF box3(const ImageF& contrast) {
  cv::Mat src(contrast.height, contrast.width, CV_32F, const_cast<float*>(contrast.pixels.data()));
  cv::Mat dst;
  cv::blur(src, dst, cv::Size(3, 3), cv::Point(-1, -1), cv::BORDER_REPLICATE);
  ImageF out(contrast.width, contrast.height);
  std::copy(dst.ptr<float>(), dst.ptr<float>() + out.pixels.size(), out.pixels.begin());
  return out;
}

/// Bounds, area, centroid and contrasts of the pixels of `mask`.
void describe(const ImageF& contrast, Flaw& f) {
  f.x_min = contrast.width, f.y_min = contrast.height, f.x_max = -1, f.y_max = -1;
  f.area_px = 0;
  double sum = 0.0, sx = 0.0, sy = 0.0;
  for (int y = 0; y < contrast.height; ++y)
    for (int x = 0; x < contrast.width; ++x) {
      if (!f.mask(x, y)) continue;
      const float c = contrast(x, y);
      ++f.area_px;
      sum += c, sx += x, sy += y;
      f.x_min = std::min(f.x_min, x), f.x_max = std::max(f.x_max, x);
      f.y_min = std::min(f.y_min, y), f.y_max = std::max(f.y_max, y);
      if (std::abs(c) > std::abs(f.peak_contrast)) f.peak_contrast = c;
    }
  if (f.area_px == 0) return;
  f.mean_contrast = sum / f.area_px;
  f.centroid_x = sx / f.area_px;
  f.centroid_y = sy / f.area_px;
}

Flaw size_component(const ImageF& contrast, const ImageF& smoothed, const cv::Mat& labels,
                    int label, double fraction) {
  Flaw f;
  f.detected = ImageU8(contrast.width, contrast.height, 0);
  for (int y = 0; y < contrast.height; ++y)
    for (int x = 0; x < contrast.width; ++x)
      if (labels.at<int>(y, x) == label) f.detected(x, y) = 255;
  f.mask = f.detected;
  if (fraction > 0.0) {
    const double cut = fraction * component_peak(smoothed, f.detected);
    for (size_t i = 0; i < f.mask.pixels.size(); ++i)
      if (f.mask.pixels[i] && std::abs(contrast.pixels[i]) < cut) f.mask.pixels[i] = 0;
  }
  describe(contrast, f);
  return f;
}

}  // namespace

SegmentResult segment_flaws(const ImageF& contrast, const SegmentParams& params) {
  SegmentResult r;
  if (contrast.empty()) {
    r.reason = "empty contrast map";
    return r;
  }
  const double sigma = params.noise_sigma > 0.0 ? params.noise_sigma : robust_sigma(contrast);
  r.threshold = params.threshold > 0.0 ? params.threshold : params.sigma_factor * sigma;
  if (!(r.threshold > 0.0)) {  // a flat map (no noise, no contrast): nothing stands out
    r.reason = "the map has no noise and no contrast (threshold 0)";
    return r;
  }
  cv::Mat binary(contrast.height, contrast.width, CV_8U);
  for (int y = 0; y < contrast.height; ++y)
    for (int x = 0; x < contrast.width; ++x)
      binary.at<std::uint8_t>(y, x) =
          is_flaw(contrast(x, y), r.threshold, params.polarity) ? 255 : 0;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
  const ImageF smoothed = box3(contrast);
  for (int label = 1; label < n; ++label) {
    if (stats.at<int>(label, cv::CC_STAT_AREA) < params.min_area_px) continue;
    Flaw f = size_component(contrast, smoothed, labels, label, params.size_fraction);
    if (f.area_px >= params.min_area_px) r.flaws.push_back(std::move(f));
  }
  std::sort(r.flaws.begin(), r.flaws.end(), [](const Flaw& a, const Flaw& b) {
    return std::abs(a.mean_contrast) * a.area_px > std::abs(b.mean_contrast) * b.area_px;
  });
  if (r.flaws.empty())
    r.reason = "no component of at least " + std::to_string(params.min_area_px) +
               " px beyond the threshold " + format_number(r.threshold);
  return r;
}

double mask_iou(const ImageU8& a, const ImageU8& b) {
  assert(a.same_size(b));
  size_t inter = 0, uni = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const bool x = a.pixels[i] > 0, y = b.pixels[i] > 0;
    inter += x && y;
    uni += x || y;
  }
  return uni == 0 ? 0.0 : static_cast<double>(inter) / static_cast<double>(uni);
}

}  // namespace inspect3d::thermo
