#pragma once
// atan2 in float without a library call, so that the PPT's 500 phases per pixel vectorize:
// octant reduction to [0, 1], then Cephes' atanf (S. L. Moshier, Cephes Math Library, atanf.c:
// a further reduction by tan(pi/8) and a degree-9 odd polynomial, error ~1 ulp of float).
// Signs and zeros as std::atan2 (atan2(+-0, -x) = +-pi, atan2(0, 0) = 0). Checked against
// std::atan2 in tests/thermo/ppt_test.cpp.
#include <algorithm>
#include <cmath>
#include <opencv2/core/hal/intrin.hpp>

namespace inspect3d::thermo::detail {

/// Every operation is computed unconditionally and only selected afterwards: GCC then turns the
/// selects into blends and vectorizes the caller's loop (it does not speculate a division that
/// sits inside a branch).
inline float fast_atan2(float y, float x) {
  constexpr float kPi = 3.14159265358979f, kHalfPi = 1.57079632679490f;
  constexpr float kQuarterPi = 0.78539816339745f, kTanPiOver8 = 0.41421356237310f;
  constexpr float kTiny = 1e-37f;  // hi = 0 means lo = 0: 0 / kTiny = 0
  const float ax = std::fabs(x), ay = std::fabs(y);
  const float hi = std::max(ax, ay), lo = std::min(ax, ay);
  const float a = lo / std::max(hi, kTiny);  // in [0, 1]
  const float reduced = (a - 1.0f) / (a + 1.0f);
  const bool upper = a > kTanPiOver8;
  const float t = upper ? reduced : a;
  const float offset = upper ? kQuarterPi : 0.0f;
  const float z = t * t;
  const float poly =
      ((8.05374449538e-2f * z - 1.38776856032e-1f) * z + 1.99777106478e-1f) * z - 3.33329491539e-1f;
  const float r0 = poly * z * t + t + offset;
  const float r1 = ay > ax ? kHalfPi - r0 : r0;
  const float r2 = std::signbit(x) ? kPi - r1 : r1;
  return std::copysign(r2, y);
}

/// amplitude[i] = scale * |z_i|, phase[i] = atan2(Im z_i, Re z_i) for the n complex numbers
/// stored as re, im pairs at `pairs`. OpenCV's universal intrinsics (SSE, AVX, NEON...) with the
/// same operations as fast_atan2: GCC does not vectorize that loop itself unless FP traps and
/// errno are switched off for the whole build, and the loop is ~7x faster vectorized.
inline void polar_interleaved(const float* pairs, float* amplitude, float* phase, int n,
                              float scale) {
  int i = 0;
#if CV_SIMD
  const int lanes = cv::v_float32::nlanes;
  const cv::v_float32 pi = cv::vx_setall_f32(3.14159265358979f);
  const cv::v_float32 half_pi = cv::vx_setall_f32(1.57079632679490f);
  const cv::v_float32 quarter_pi = cv::vx_setall_f32(0.78539816339745f);
  const cv::v_float32 tan_pi_8 = cv::vx_setall_f32(0.41421356237310f);
  const cv::v_float32 one = cv::vx_setall_f32(1.0f), tiny = cv::vx_setall_f32(1e-37f);
  const cv::v_float32 sign = cv::vx_setall_f32(-0.0f), zero = cv::vx_setzero_f32();
  const cv::v_float32 vscale = cv::vx_setall_f32(scale);
  for (; i + lanes <= n; i += lanes) {
    cv::v_float32 re, im;
    cv::v_load_deinterleave(pairs + 2 * i, re, im);
    cv::v_store(amplitude + i, vscale * cv::v_sqrt(re * re + im * im));
    const cv::v_float32 ax = cv::v_abs(re), ay = cv::v_abs(im);
    const cv::v_float32 a = cv::v_min(ax, ay) / cv::v_max(cv::v_max(ax, ay), tiny);
    const cv::v_float32 upper = a > tan_pi_8;
    const cv::v_float32 t = cv::v_select(upper, (a - one) / (a + one), a);
    const cv::v_float32 z = t * t;
    cv::v_float32 poly = cv::v_muladd(cv::vx_setall_f32(8.05374449538e-2f), z,
                                      cv::vx_setall_f32(-1.38776856032e-1f));
    poly = cv::v_muladd(poly, z, cv::vx_setall_f32(1.99777106478e-1f));
    poly = cv::v_muladd(poly, z, cv::vx_setall_f32(-3.33329491539e-1f));
    const cv::v_float32 r0 = poly * z * t + t + cv::v_select(upper, quarter_pi, zero);
    const cv::v_float32 r1 = cv::v_select(ay > ax, half_pi - r0, r0);
    const cv::v_float32 negative_x = cv::v_reinterpret_as_f32(
        cv::v_reinterpret_as_s32(re) < cv::vx_setzero_s32());  // sign bit set, -0 included
    const cv::v_float32 r2 = cv::v_select(negative_x, pi - r1, r1);
    cv::v_store(phase + i, r2 | (im & sign));  // r2 >= 0: copysign(r2, im)
  }
#endif
  for (; i < n; ++i) {
    const float re = pairs[2 * i], im = pairs[2 * i + 1];
    amplitude[i] = scale * std::sqrt(re * re + im * im);
    phase[i] = fast_atan2(im, re);
  }
}

}  // namespace inspect3d::thermo::detail
