#include "inspect3d/thermo/ppt.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "inspect3d/core/error.hpp"

namespace inspect3d::thermo {
namespace {

/// Pixels per cv::dft call: rows of one CV_32F matrix. 64 series of 1000 frames are 256 KB,
/// which stays in L2 while the block is gathered, transformed and scattered.
constexpr size_t kBlockPixels = 64;

ImageF bin_image(const std::vector<float>& cube, int width, int height, int bin) {
  ImageF img(width, height);
  const size_t n = img.pixels.size();
  std::copy(cube.begin() + bin * n, cube.begin() + (bin + 1) * n, img.pixels.begin());
  return img;
}

/// Transforms pixels [p0, p1): gathers their series (mean removed, so float keeps the small
/// bins accurate), one cv::dft per row, then amplitude and phase of the kept bins. The mean
/// goes back into bin 0 exactly: F_0 = dt * N * mean.
void transform_block(const Thermogram& t, const FrameWindow& w, size_t p0, size_t p1,
                     PptResult& r) {
  const int rows = static_cast<int>(p1 - p0);
  cv::Mat series(rows, w.count, CV_32F);
  for (int k = 0; k < w.count; ++k) {
    const float* f = t.frame(w.first + k) + p0;
    for (int i = 0; i < rows; ++i) series.at<float>(i, k) = f[i];
  }
  std::vector<double> mean(rows);
  for (int i = 0; i < rows; ++i) {
    float* s = series.ptr<float>(i);
    double sum = 0.0;
    for (int k = 0; k < w.count; ++k) sum += s[k];
    mean[i] = sum / w.count;
    for (int k = 0; k < w.count; ++k) s[k] = static_cast<float>(s[k] - mean[i]);
  }
  cv::Mat spectrum;
  cv::dft(series, spectrum, cv::DFT_ROWS | cv::DFT_COMPLEX_OUTPUT);
  const double dt = r.frame_period_s;
  const size_t np = r.pixels();
  for (int i = 0; i < rows; ++i) {
    const cv::Vec2f* c = spectrum.ptr<cv::Vec2f>(i);
    const size_t p = p0 + i;
    r.amplitude[p] = static_cast<float>(std::abs(dt * w.count * mean[i]));
    r.phase[p] = mean[i] < 0.0 ? static_cast<float>(M_PI) : 0.0f;
    for (int n = 1; n < r.bins(); ++n) {
      const double re = c[n][0], im = c[n][1];
      r.amplitude[n * np + p] = static_cast<float>(dt * std::hypot(re, im));
      r.phase[n * np + p] = static_cast<float>(std::atan2(im, re));
    }
  }
}

}  // namespace

ImageF PptResult::amplitude_image(int bin) const {
  return bin_image(amplitude, width, height, bin);
}
ImageF PptResult::phase_image(int bin) const { return bin_image(phase, width, height, bin); }

FrameWindow ppt_window(const Thermogram& t, const PptParams& params) {
  FrameWindow w;
  w.first = params.first_frame;
  if (w.first < 0) {
    w.first = 0;
    if (t.excitation.kind == ExcitationKind::Flash) {
      const double end = t.excitation.start_s + t.excitation.duration_s;
      while (w.first < t.frames() && t.times_s[w.first] < end - 1e-9) ++w.first;
    }
  }
  if (w.first >= t.frames())
    throw input_error(
        t.source, "ppt.first_frame",
        std::to_string(w.first) + " is past the last frame " + std::to_string(t.frames() - 1));
  w.count = params.frame_count > 0 ? params.frame_count : t.frames() - w.first;
  if (w.count < 4 || w.first + w.count > t.frames())
    throw input_error(t.source, "ppt.frame_count",
                      std::to_string(w.count) + " frames from frame " + std::to_string(w.first) +
                          " (need 4 or more, within the " + std::to_string(t.frames()) +
                          " frames)");
  return w;
}

PptResult run_ppt(const Thermogram& t, const PptParams& params) {
  const FrameWindow w = ppt_window(t, params);
  PptResult r;
  r.width = t.width;
  r.height = t.height;
  r.first_frame = w.first;
  r.frame_count = w.count;
  r.frame_period_s = (t.times_s[w.first + w.count - 1] - t.times_s[w.first]) / (w.count - 1);
  const int all_bins = w.count / 2 + 1;
  const int bins = params.max_bins > 0 ? std::min(params.max_bins, all_bins) : all_bins;
  for (int n = 0; n < bins; ++n) r.frequencies_hz.push_back(n / (w.count * r.frame_period_s));
  r.amplitude.assign(r.pixels() * bins, 0.0f);
  r.phase.assign(r.pixels() * bins, 0.0f);
  const size_t blocks = (r.pixels() + kBlockPixels - 1) / kBlockPixels;
  tbb::task_arena arena(params.threads > 0 ? params.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks), [&](const auto& range) {
      for (size_t b = range.begin(); b != range.end(); ++b)
        transform_block(t, w, b * kBlockPixels, std::min(r.pixels(), (b + 1) * kBlockPixels), r);
    });
  });
  return r;
}

}  // namespace inspect3d::thermo
