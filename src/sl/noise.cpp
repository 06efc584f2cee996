// Image noise for the uncertainty maps: the sensor model of core/rig.hpp and image estimates.
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "sl/decode_internal.hpp"

namespace inspect3d::sl {

double sensor_sigma_dn(const SensorModel& s, double signal_dn) {
  // Invert DN = DN_max clamp(DN_lin / DN_max)^(1/gamma) to DN_lin, then propagate the linear
  // noise (shot + read, in electrons, times gain DN_max / full_well) through the curve's slope.
  const double dn_max = s.dn_max();
  const double x = std::clamp(signal_dn / dn_max, 1e-6, 1.0);
  // pow(x, 1) == x exactly: the shortcut for linear sensors changes no value, but decode calls
  // this once per pixel and pow was ~15 % of a gray_phase decode (perf, bench/pipeline_bench).
  const double lin = dn_max * (s.gamma == 1.0 ? x : std::pow(x, s.gamma));
  const double slope = s.gamma == 1.0 ? 1.0 : std::pow(lin / dn_max, 1.0 / s.gamma - 1.0) / s.gamma;
  const double dn_per_e = s.gain * dn_max / s.full_well_e;
  const double electrons = dn_per_e > 0 ? std::max(0.0, (lin - s.black_level_dn) / dn_per_e) : 0;
  const double var_lin =
      dn_per_e * dn_per_e * ((s.shot_noise ? electrons : 0.0) + s.read_noise_e * s.read_noise_e);
  return std::sqrt(slope * slope * var_lin + 1.0 / 12.0);
}

namespace detail {

AxisMaps::AxisMaps(int w, int h)
    : coord(w, h), sigma(w, h), valid(w, h), texture(w, h), modulation(w, h) {}

AxisTarget AxisMaps::target() {
  return {coord.pixels.data(),   sigma.pixels.data(),      valid.pixels.data(),
          texture.pixels.data(), modulation.pixels.data(), coord.width};
}

void clear_pixels(const AxisTarget& t, size_t begin, size_t end) {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  std::fill(t.coord + begin, t.coord + end, kNaN);
  std::fill(t.sigma + begin, t.sigma + end, kNaN);
  std::fill(t.valid + begin, t.valid + end, std::uint8_t{0});
}

NoiseModel make_noise_model(const DecodeParams& p) {
  NoiseModel m;
  m.fixed_dn = p.noise_sigma_dn;
  m.sensor = p.sensor ? &*p.sensor : nullptr;
  return m;
}

double estimate_noise_dn(const ImageF& img) {
  const int w = img.width, h = img.height;
  if (w < 3 || h < 3) return 0.0;
  const double sum = tbb::parallel_reduce(
      tbb::blocked_range<int>(1, h - 1), 0.0,
      [&](const tbb::blocked_range<int>& r, double acc) {
        for (int y = r.begin(); y < r.end(); ++y) {
          const float* a = img.row(y - 1);
          const float* b = img.row(y);
          const float* c = img.row(y + 1);
          for (int x = 1; x < w - 1; ++x) {
            const float v = (a[x - 1] - 2 * a[x] + a[x + 1]) -
                            2 * (b[x - 1] - 2 * b[x] + b[x + 1]) + (c[x - 1] - 2 * c[x] + c[x + 1]);
            acc += std::fabs(v);
          }
        }
        return acc;
      },
      std::plus<>());
  return std::sqrt(M_PI / 2.0) * sum / (6.0 * (w - 2.0) * (h - 2.0));
}

ImageF mean_of(const ImageF& a, const ImageF& b) {
  ImageF out(a.width, a.height);
  for (size_t i = 0; i < a.pixels.size(); ++i) out.pixels[i] = 0.5f * (a.pixels[i] + b.pixels[i]);
  return out;
}

}  // namespace detail
}  // namespace inspect3d::sl
