#include "inspect3d/core/pattern.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "inspect3d/core/error.hpp"

namespace inspect3d {

namespace {
constexpr double kTwoPi = 6.283185307179586476925;

double positive_mod(double a, double m) {
  const double r = std::fmod(a, m);
  return r < 0 ? r + m : r;
}

/// Bit `bit` of gray(word); words outside [0, 2^62) and bits outside 0..62 are black, so the
/// conversion and the shift are well defined whatever a frame file states.
double gray_bit_of_word(double word, int bit) {
  if (!(word >= 0 && word < 0x1p62) || bit < 0 || bit > 62) return 0.0;
  const auto code = static_cast<long long>(word);
  const long long gray = code ^ (code >> 1);
  return static_cast<double>((gray >> bit) & 1);
}

/// GrayBit with an edge offset: lit fraction of the pixel footprint [u - 0.5, u + 0.5] when word
/// c covers [c w - 0.5 + o, (c + 1) w - 0.5 + o). More than kMaxWords words under one pixel
/// (stripes < 1/1024 px) fall back to the value at the centre: they are no pattern a projector
/// can show.
double gray_bit_box(double u, double w, double o, int bit) {
  constexpr double kMaxWords = 1024;
  auto word_at = [&](double s) { return std::floor((s + 0.5 - o) / w); };
  const double a = u - 0.5, b = u + 0.5;
  const double w0 = word_at(a), w1 = word_at(b);
  if (!(w1 - w0 <= kMaxWords)) return gray_bit_of_word(word_at(u), bit);
  double lit = 0.0;
  for (double k = w0; k <= w1; k += 1.0) {
    const double lo = std::max(a, k * w - 0.5 + o), hi = std::min(b, (k + 1) * w - 0.5 + o);
    if (hi > lo) lit += (hi - lo) * gray_bit_of_word(k, bit);
  }
  return std::clamp(lit, 0.0, 1.0);
}
}  // namespace

double FrameSpec::value(double u) const {
  double v = 0.0;
  switch (kind) {
    case Kind::Constant:
      v = level;
      break;
    case Kind::Sinusoid:
      v = 0.5 + 0.5 * std::cos(kTwoPi * u / period_px - phase_rad);
      break;
    case Kind::GrayBit:
      v = offset_px == 0.0 ? gray_bit_of_word(std::floor(u / stripe_px), bit)
                           : gray_bit_box(u, stripe_px, offset_px, bit);
      break;
    case Kind::BinaryStrips:
      // Parity in double (fmod of an integral value is exact), so no integer conversion can
      // overflow; a NaN (zero width) gives black.
      v = std::fmod(std::floor((u - shift_px) / width_px), 2.0) == 0.0 ? 1.0 : 0.0;
      break;
    case Kind::Lines:
      v = positive_mod(u - shift_px, period_px) < width_px ? 1.0 : 0.0;
      break;
  }
  return inverted ? 1.0 - v : v;
}

ImageF render_frame(const FrameSpec& f, int width, int height, int bits) {
  ImageF img(width, height);
  const double levels = bits > 0 ? std::ldexp(1.0, std::min(bits, 52)) - 1.0 : 0.0;
  auto quantize = [&](double v) {
    return static_cast<float>(levels > 0 ? std::round(v * levels) / levels : v);
  };
  if (f.axis == Axis::X) {
    std::vector<float> line(width);
    for (int x = 0; x < width; ++x) line[x] = quantize(f.value(x));
    for (int y = 0; y < height; ++y) std::copy(line.begin(), line.end(), img.row(y));
  } else {
    for (int y = 0; y < height; ++y) std::fill_n(img.row(y), width, quantize(f.value(y)));
  }
  return img;
}

}  // namespace inspect3d
