#include "inspect3d/sl/gray_code.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

namespace inspect3d::sl {

void gray_code_row(const GrayRows& rows, int width, float min_diff_dn, std::int32_t* code,
                   std::uint8_t* weak, float* max_diff, float* min_diff) {
  std::fill_n(code, width, 0);
  std::fill_n(weak, width, std::uint8_t{0});
  std::fill_n(max_diff, width, 0.0f);
  if (min_diff != nullptr) std::fill_n(min_diff, width, std::numeric_limits<float>::infinity());
  for (int b = 0; b < rows.bits; ++b) {
    const float* p = rows.pos[b];
    const float* n = rows.neg[b];
    const float* t = rows.threshold;
    for (int x = 0; x < width; ++x) {
      const float d = n != nullptr ? p[x] - n[x] : 2.0f * (p[x] - t[x]);
      const float a = std::fabs(d);
      code[x] |= static_cast<std::int32_t>(d > 0.0f) << b;
      weak[x] = static_cast<std::uint8_t>(weak[x] + (a < min_diff_dn));
      max_diff[x] = std::max(max_diff[x], a);
    }
    if (min_diff != nullptr)
      for (int x = 0; x < width; ++x)
        min_diff[x] = std::min(
            min_diff[x], n != nullptr ? std::fabs(p[x] - n[x]) : 2.0f * std::fabs(p[x] - t[x]));
  }
  for (int x = 0; x < width; ++x)
    code[x] = static_cast<std::int32_t>(gray_to_binary(static_cast<std::uint32_t>(code[x])));
}

int correct_gray_word(int c, double t_px, double word_px, int words, const GrayRows& rows, int x,
                      float max_diff, double weak_ratio) {
  if (weak_ratio <= 0.0) return c;
  constexpr float kStrong = std::numeric_limits<float>::infinity();
  auto separating = [&](int k) {  // |d| of the bit that changes between words k-1 and k
    if (k <= 0 || k >= words) return kStrong;
    const int b = std::countr_zero(static_cast<unsigned>(k));
    return b < rows.bits ? std::fabs(rows.diff(b, x)) : kStrong;
  };
  const float limit = static_cast<float>(weak_ratio) * max_diff;
  const float lower = separating(c);      // boundary c-1 | c
  const float upper = separating(c + 1);  // boundary c | c+1
  if (t_px < 0.25 * word_px && upper < limit && upper < lower) return c + 1;
  if (t_px > 0.75 * word_px && lower < limit && lower < upper) return c - 1;
  return c;
}

int nearer_gray_boundary(int c, int words, const GrayRows& rows, int x, float max_diff,
                         float margin_dn) {
  auto separating = [&](int k) {  // |d| of the bit that changes between words k-1 and k
    if (k <= 0 || k >= words) return max_diff;
    const int b = std::countr_zero(static_cast<unsigned>(k));
    return b < rows.bits ? std::fabs(rows.diff(b, x)) : max_diff;
  };
  const float lower = separating(c), upper = separating(c + 1);
  if (lower - upper > margin_dn) return 1;
  if (upper - lower > margin_dn) return -1;
  return 0;
}

}  // namespace inspect3d::sl
