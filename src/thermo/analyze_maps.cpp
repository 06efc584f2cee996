// The maps of each method and the choice of the most significant one (analyze.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "analyze_detail.hpp"

namespace inspect3d::thermo {
namespace detail {

ImageF inner(const ImageF& img, int margin) {
  const int w = std::max(1, img.width - 2 * margin), h = std::max(1, img.height - 2 * margin);
  const int m = (img.width - 2 * margin) > 0 && (img.height - 2 * margin) > 0 ? margin : 0;
  ImageF out(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) out(x, y) = img(x + m, y + m);
  return out;
}

std::string hz(double f) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g Hz", f);
  return text;
}

std::string indexed(const std::string& stem, int i) {
  char text[64];
  std::snprintf(text, sizeof text, "%s%02d", stem.c_str(), i);
  return text;
}

MethodMaps ppt_maps(const PptResult& r, int max_bins) {
  MethodMaps m;
  const int last = std::min(r.bins() - 1, max_bins);
  for (int n = 1; n <= last; ++n) {
    m.candidates.push_back(r.phase_image(n));
    m.candidate_what.push_back("PPT phase (rad) of bin " + std::to_string(n) + " at " +
                               hz(r.frequencies_hz[n]));
  }
  for (int n = 1; n <= std::min(last, 8); ++n) {
    m.images.push_back({indexed("phase_bin", n), m.candidate_what[n - 1], r.phase_image(n)});
    m.images.push_back(
        {indexed("amplitude_bin", n),
         "PPT amplitude (K s) of bin " + std::to_string(n) + " at " + hz(r.frequencies_hz[n]),
         r.amplitude_image(n)});
  }
  m.first_index = 1;
  // Phase noise beyond ~0.3 rad wraps at +-pi now and then, and a wrapped pixel looks like a
  // flaw to the smoothed significance: such bins are not chosen automatically.
  m.max_noise = 0.3;
  return m;
}

MethodMaps tsr_maps(const TsrResult& r) {
  MethodMaps m;
  const double t0 = r.times_s.front(), t1 = r.times_s.back();
  for (int i = 0; i < kTsrTimes; ++i) {
    const double ts = t0 * std::pow(t1 / t0, (i + 0.5) / kTsrTimes);
    char when[48];
    std::snprintf(when, sizeof when, " at t = %.4g s", ts);
    m.candidates.push_back(r.second_derivative(ts));
    m.candidate_what.push_back(std::string("TSR d2 ln dT / d(ln t)^2") + when);
    m.images.push_back({indexed("tsr_d2_", i), m.candidate_what.back(), m.candidates.back()});
    m.images.push_back({indexed("tsr_d1_", i), std::string("TSR d ln dT / d ln t") + when,
                        r.first_derivative(ts)});
  }
  return m;
}

MethodMaps pct_maps(const PctResult& r) {
  MethodMaps m;
  for (size_t i = 0; i < r.eofs.size(); ++i) {
    char what[80];
    std::snprintf(what, sizeof what, "PCT EOF %zu (%.3g %% of the variance)", i + 1,
                  100.0 * r.explained[i]);
    m.candidates.push_back(r.eofs[i]);
    m.candidate_what.push_back(what);
    m.images.push_back({indexed("pct_eof", static_cast<int>(i + 1)), what, r.eofs[i]});
  }
  // EOF 1 follows the mean history of all pixels (the heating itself; Rajic 2002): flaws show in
  // the next ones, so automatic choice starts at EOF 2 when there is one.
  m.first_index = 1;
  m.first_candidate = r.eofs.size() > 1 ? 1 : 0;
  return m;
}

/// Largest |5 x 5 box mean| of the contrast over the noise of those means (their standard
/// deviation over the sound pixels when given, else their robust sigma): a flaw of a few px or
/// more stands out of the noise, which the box averages down.
Significance significance(const ImageF& contrast, int margin, const ImageU8& sound) {
  const bool have_sound = sound.same_size(contrast);
  const ImageF c = have_sound ? contrast : inner(contrast, margin);
  cv::Mat src(c.height, c.width, CV_32F, const_cast<float*>(c.pixels.data())), box;
  cv::blur(src, box, cv::Size(5, 5), cv::Point(-1, -1), cv::BORDER_REFLECT);
  ImageF smooth(c.width, c.height);
  std::copy(box.ptr<float>(), box.ptr<float>() + c.pixels.size(), smooth.pixels.begin());
  const double sigma =
      have_sound ? masked_stats(smooth.pixels.data(), sound).stddev : robust_sigma(smooth);
  const double med =
      have_sound ? masked_stats(smooth.pixels.data(), sound).mean : median_of(smooth);
  double peak = 0.0;
  for (float v : smooth.pixels) peak = std::max(peak, std::abs(v - med));
  return {sigma > 0.0 ? peak / sigma : 0.0, sigma * 5.0};  // box of 25: noise / 5
}

}  // namespace detail

int most_significant_map(const std::vector<ImageF>& maps, const BackgroundParams& background,
                         int first, double max_noise) {
  int best = first;
  double best_score = -1.0;
  for (int i = first; i < static_cast<int>(maps.size()); ++i) {
    const detail::Significance s = detail::significance(remove_background(maps[i], background),
                                                        background.margin_px, background.sound);
    if (s.noise <= max_noise && s.score > best_score) best = i, best_score = s.score;
  }
  return best;
}

}  // namespace inspect3d::thermo
