#include "inspect3d/thermo/thermogram.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/limits.hpp"

namespace inspect3d::thermo {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

/// Strictly increasing and evenly spaced: a dropped frame shows as a step of about twice the
/// median, a repeated time stamp as 0. Cameras jitter by far less than 10 % of a frame.
void check_times(const std::vector<double>& times, const std::string& where) {
  for (size_t k = 0; k < times.size(); ++k)
    if (!std::isfinite(times[k]))
      throw input_error(where, "times_s[" + std::to_string(k) + "]", "not finite");
  std::vector<double> steps(times.size() - 1);
  for (size_t k = 1; k < times.size(); ++k) {
    steps[k - 1] = times[k] - times[k - 1];
    if (!(steps[k - 1] > 0.0))
      throw input_error(where, "times_s[" + std::to_string(k) + "]",
                        num(times[k]) + " s is not after the previous frame's " +
                            num(times[k - 1]) + " s (times must increase strictly)");
  }
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  for (size_t k = 0; k < steps.size(); ++k)
    if (std::abs(steps[k] - median) > 0.1 * median)
      throw input_error(where, "times_s[" + std::to_string(k + 1) + "]",
                        "frame step " + num(steps[k]) + " s differs from the median step " +
                            num(median) + " s by more than 10 % (dropped or repeated frames?)");
}

void check_values(const Thermogram& t, const std::string& where) {
  const size_t n = t.frame_pixels();
  for (size_t i = 0; i < t.values.size(); ++i)
    if (!std::isfinite(t.values[i])) {
      const size_t k = i / n, p = i % n;
      throw input_error(where, "values",
                        "non-finite value (" + num(t.values[i]) + ") in frame " +
                            std::to_string(k) + " at x " + std::to_string(p % t.width) + ", y " +
                            std::to_string(p / t.width));
    }
}

}  // namespace

std::string to_string(ExcitationKind kind) {
  switch (kind) {
    case ExcitationKind::Flash:
      return "flash";
    case ExcitationKind::Step:
      return "step";
    case ExcitationKind::None:
      break;
  }
  return "none";
}

ExcitationKind excitation_kind_from(const std::string& text, const std::string& where,
                                    const std::string& field) {
  if (text == "none") return ExcitationKind::None;
  if (text == "flash") return ExcitationKind::Flash;
  if (text == "step") return ExcitationKind::Step;
  throw input_error(where, field, "'" + text + "' is not one of none, flash, step");
}

ImageF Thermogram::frame_image(int k) const {
  ImageF img(width, height);
  std::copy(frame(k), frame(k) + frame_pixels(), img.pixels.begin());
  return img;
}

double Thermogram::frame_period_s() const {
  assert(frames() >= 2);
  return (times_s.back() - times_s.front()) / (frames() - 1);
}

void check_cube_size(long long width, long long height, long long frames, const std::string& where,
                     const std::string& field) {
  limits::check_image_size(width, height, where, field);
  if (frames < 2 || frames > kMaxThermogramFrames)
    throw input_error(where, field,
                      std::to_string(frames) + " frames (need 2 to " +
                          std::to_string(kMaxThermogramFrames) + ")");
  const auto samples = static_cast<unsigned long long>(width) * height * frames;
  if (samples > kMaxThermogramSamples)
    throw input_error(where, field,
                      std::to_string(width) + " x " + std::to_string(height) + " x " +
                          std::to_string(frames) + " samples exceed the limit of " +
                          std::to_string(kMaxThermogramSamples));
}

void validate(const Thermogram& t, const std::string& where) {
  check_cube_size(t.width, t.height, t.frames(), where, "width/height/frames");
  if (t.values.size() != t.frame_pixels() * t.times_s.size())
    throw input_error(where, "values",
                      std::to_string(t.values.size()) + " values for " + std::to_string(t.width) +
                          " x " + std::to_string(t.height) + " x " + std::to_string(t.frames()) +
                          " frames");
  if (t.unit != "K" && t.unit != "counts")
    throw input_error(where, "unit", "'" + t.unit + "' is not K or counts");
  const Excitation& e = t.excitation;
  if (!std::isfinite(e.start_s) || !std::isfinite(e.duration_s) || e.duration_s < 0.0)
    throw input_error(where, "excitation",
                      "start_s " + num(e.start_s) + ", duration_s " + num(e.duration_s) +
                          " (need finite values, duration >= 0)");
  if (!std::isfinite(t.pixel_mm) || t.pixel_mm < 0.0)
    throw input_error(where, "pixel_mm", num(t.pixel_mm) + " (need >= 0, 0 = unknown)");
  check_times(t.times_s, where);
  check_values(t, where);
}

Thermogram time_derivative(const Thermogram& t) {
  assert(t.frames() >= 3);
  Thermogram d = t;
  d.times_s.clear();
  d.values.assign(t.frame_pixels() * (t.frames() - 1), 0.0f);
  for (int k = 0; k + 1 < t.frames(); ++k) {
    const double dt = t.times_s[k + 1] - t.times_s[k];
    d.times_s.push_back(0.5 * (t.times_s[k] + t.times_s[k + 1]));
    const float *a = t.frame(k), *b = t.frame(k + 1);
    float* out = d.frame(k);
    for (size_t p = 0; p < t.frame_pixels(); ++p)
      out[p] = static_cast<float>((static_cast<double>(b[p]) - a[p]) / dt);
  }
  if (t.excitation.kind == ExcitationKind::Step)
    d.excitation = {ExcitationKind::Flash, t.excitation.start_s, 0.0};
  return d;
}

Thermogram crop(const Thermogram& t, int x0, int y0, int w, int h) {
  assert(x0 >= 0 && y0 >= 0 && w > 0 && h > 0 && x0 + w <= t.width && y0 + h <= t.height);
  Thermogram c = t;
  c.width = w;
  c.height = h;
  c.values.assign(static_cast<size_t>(w) * h * t.frames(), 0.0f);
  for (int k = 0; k < t.frames(); ++k)
    for (int y = 0; y < h; ++y) {
      const float* src = t.frame(k) + static_cast<size_t>(y0 + y) * t.width + x0;
      std::copy(src, src + w, c.frame(k) + static_cast<size_t>(y) * w);
    }
  return c;
}

}  // namespace inspect3d::thermo
