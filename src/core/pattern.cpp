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
    case Kind::GrayBit: {
      // Words outside [0, 2^62) and bits outside 0..62 are black: the conversion and the shift
      // below are then well defined whatever a frame file states.
      const double word = std::floor(u / stripe_px);
      if (!(word >= 0 && word < 0x1p62) || bit < 0 || bit > 62) break;
      const auto code = static_cast<long long>(word);
      const long long gray = code ^ (code >> 1);
      v = static_cast<double>((gray >> bit) & 1);
      break;
    }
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
