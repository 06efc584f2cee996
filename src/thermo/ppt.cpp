#include "inspect3d/thermo/ppt.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "fast_atan2.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d::thermo {
namespace {

/// Pixels per cv::dft call: rows of one CV_32F matrix. 64 series of 1000 frames are 256 KB
/// (as much again for the spectrum), which stays in L2 while the block is gathered,
/// transformed and scattered.
constexpr size_t kBlockPixels = 64;

ImageF bin_image(const std::vector<float>& cube, int width, int height, int bin) {
  ImageF img(width, height);
  const size_t n = img.pixels.size();
  std::copy(cube.begin() + bin * n, cube.begin() + (bin + 1) * n, img.pixels.begin());
  return img;
}

/// Per-thread buffers of one block, reused from block to block: a fresh 0.5 MB allocation per
/// block costs page faults that took longer than the DFT itself.
struct Workspace {
  cv::Mat series;                ///< block rows x N, float
  cv::Mat spectrum;              ///< packed real DFT of each row
  std::vector<double> mean;      ///< per row
  std::vector<float> amplitude;  ///< rows x bins, row-major (then written out bin-major)
  std::vector<float> phase;
};

/// series <- the histories of pixels [p0, p0 + rows), each with its mean removed (so float
/// keeps the small bins accurate; the mean goes back into bin 0 exactly: F_0 = dt N mean).
void gather(const Thermogram& t, const FrameWindow& w, size_t p0, int rows, Workspace& ws) {
  ws.series.create(rows, w.count, CV_32F);
  for (int k = 0; k < w.count; ++k) {
    const float* f = t.frame(w.first + k) + p0;
    for (int i = 0; i < rows; ++i) ws.series.at<float>(i, k) = f[i];
  }
  ws.mean.assign(rows, 0.0);
  for (int i = 0; i < rows; ++i) {
    float* s = ws.series.ptr<float>(i);
    double sum = 0.0;
    for (int k = 0; k < w.count; ++k) sum += s[k];
    ws.mean[i] = sum / w.count;
    for (int k = 0; k < w.count; ++k) s[k] = static_cast<float>(s[k] - ws.mean[i]);
  }
}

/// Amplitude and phase of bins 1.. of each row, from the packed (CCS) spectrum: per row Re0,
/// Re1, Im1, Re2, Im2, ..., and Re(N/2) last when N is even. Row by row over contiguous bins
/// (vectorized), then written bin-major so each bin's block of the output is contiguous.
void polar(const FrameWindow& w, size_t p0, int rows, Workspace& ws, PptResult& r) {
  const int bins = r.bins();
  const float dt = static_cast<float>(r.frame_period_s);
  ws.amplitude.resize(static_cast<size_t>(rows) * bins);
  ws.phase.resize(ws.amplitude.size());
  const int complete = std::min(bins, (w.count + 1) / 2);  // bins with Re and Im stored
  for (int i = 0; i < rows; ++i) {
    const float* c = ws.spectrum.ptr<float>(i);
    float* a = ws.amplitude.data() + static_cast<size_t>(i) * bins;
    float* ph = ws.phase.data() + static_cast<size_t>(i) * bins;
    a[0] = static_cast<float>(std::abs(r.frame_period_s * w.count * ws.mean[i]));
    ph[0] = ws.mean[i] < 0.0 ? static_cast<float>(M_PI) : 0.0f;
    detail::polar_interleaved(c + 1, a + 1, ph + 1, complete - 1, dt);
    if (complete < bins) {  // Nyquist bin of an even N: real
      a[bins - 1] = dt * std::abs(c[w.count - 1]);
      ph[bins - 1] = c[w.count - 1] < 0.0f ? static_cast<float>(M_PI) : 0.0f;
    }
  }
  const size_t np = r.pixels();
  for (int n = 0; n < bins; ++n)
    for (int i = 0; i < rows; ++i) {
      r.amplitude[n * np + p0 + i] = ws.amplitude[static_cast<size_t>(i) * bins + n];
      r.phase[n * np + p0 + i] = ws.phase[static_cast<size_t>(i) * bins + n];
    }
}

void transform_block(const Thermogram& t, const FrameWindow& w, size_t p0, size_t p1, Workspace& ws,
                     PptResult& r) {
  const int rows = static_cast<int>(p1 - p0);
  gather(t, w, p0, rows, ws);
  cv::dft(ws.series, ws.spectrum, cv::DFT_ROWS);
  polar(w, p0, rows, ws, r);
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
  PptResult r;
  run_ppt(t, params, r);
  return r;
}

void run_ppt(const Thermogram& t, const PptParams& params, PptResult& r) {
  const FrameWindow w = ppt_window(t, params);
  r.frequencies_hz.clear();
  r.width = t.width;
  r.height = t.height;
  r.first_frame = w.first;
  r.frame_count = w.count;
  r.frame_period_s = (t.times_s[w.first + w.count - 1] - t.times_s[w.first]) / (w.count - 1);
  const int all_bins = w.count / 2 + 1;
  const int bins = params.max_bins > 0 ? std::min(params.max_bins, all_bins) : all_bins;
  for (int n = 0; n < bins; ++n) r.frequencies_hz.push_back(n / (w.count * r.frame_period_s));
  r.amplitude.resize(r.pixels() * bins);  // every element is written below
  r.phase.resize(r.pixels() * bins);
  const size_t blocks = (r.pixels() + kBlockPixels - 1) / kBlockPixels;
  tbb::task_arena arena(params.threads > 0 ? params.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks), [&](const auto& range) {
      Workspace ws;
      for (size_t b = range.begin(); b != range.end(); ++b)
        transform_block(t, w, b * kBlockPixels, std::min(r.pixels(), (b + 1) * kBlockPixels), ws,
                        r);
    });
  });
}

}  // namespace inspect3d::thermo
