#include "inspect3d/sl/phase_shift.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cassert>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace inspect3d::sl {

namespace {
constexpr float kTwoPiF = 6.28318530718f;

float wrap_phase(float phi) {
  const float wrapped = phi < 0.0f ? phi + kTwoPiF : phi;
  return wrapped >= kTwoPiF ? 0.0f : wrapped;  // -tiny + 2 pi can round to 2 pi
}

#if defined(__SSE2__)
__m128 select(__m128 mask, __m128 a, __m128 b) {
  return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
}

/// Phase (fast_atan2, same polynomial and steps, wrapped to [0, 2 pi)) and modulation
/// scale * |(s, c)| four pixels at a time. GCC does not if-convert the scalar version under
/// -ftrapping-math, so it would stay scalar. `phase` may alias `s` and `mod` may alias `c`: each
/// index is read before it is written.
void polar_row(const float* s_in, const float* c_in, float* phase, float* mod, float scale,
               int width) {
  const __m128 sign = _mm_set1_ps(-0.0f);
  const __m128 vscale = _mm_set1_ps(scale);
  int i = 0;
  for (; i + 4 <= width; i += 4) {
    const __m128 vy = _mm_loadu_ps(s_in + i), vx = _mm_loadu_ps(c_in + i);
    const __m128 ax = _mm_andnot_ps(sign, vx), ay = _mm_andnot_ps(sign, vy);
    const __m128 swap = _mm_cmpgt_ps(ay, ax);
    const __m128 a =
        _mm_div_ps(_mm_min_ps(ax, ay), _mm_add_ps(_mm_max_ps(ax, ay), _mm_set1_ps(1e-30f)));
    const __m128 s = _mm_mul_ps(a, a);
    __m128 r = _mm_set1_ps(-0.0117212f);
    r = _mm_add_ps(_mm_mul_ps(r, s), _mm_set1_ps(0.05265332f));
    r = _mm_sub_ps(_mm_mul_ps(r, s), _mm_set1_ps(0.11643287f));
    r = _mm_add_ps(_mm_mul_ps(r, s), _mm_set1_ps(0.19354346f));
    r = _mm_sub_ps(_mm_mul_ps(r, s), _mm_set1_ps(0.33262347f));
    r = _mm_add_ps(_mm_mul_ps(r, s), _mm_set1_ps(0.99997723f));
    r = _mm_mul_ps(r, a);
    r = select(swap, _mm_sub_ps(_mm_set1_ps(1.57079632679f), r), r);
    r = select(_mm_cmplt_ps(vx, _mm_setzero_ps()), _mm_sub_ps(_mm_set1_ps(3.14159265359f), r), r);
    r = _mm_xor_ps(r, _mm_and_ps(_mm_cmplt_ps(vy, _mm_setzero_ps()), sign));
    r = select(_mm_cmplt_ps(r, _mm_setzero_ps()), _mm_add_ps(r, _mm_set1_ps(kTwoPiF)), r);
    r = _mm_andnot_ps(_mm_cmpge_ps(r, _mm_set1_ps(kTwoPiF)), r);
    const __m128 m =
        _mm_mul_ps(vscale, _mm_sqrt_ps(_mm_add_ps(_mm_mul_ps(vx, vx), _mm_mul_ps(vy, vy))));
    _mm_storeu_ps(phase + i, r);
    _mm_storeu_ps(mod + i, m);
  }
  for (; i < width; ++i) {
    const float y = s_in[i], x = c_in[i];
    phase[i] = wrap_phase(fast_atan2(y, x));
    mod[i] = scale * std::sqrt(x * x + y * y);
  }
}
#else
void polar_row(const float* s_in, const float* c_in, float* phase, float* mod, float scale,
               int width) {
  for (int i = 0; i < width; ++i) {
    const float y = s_in[i], x = c_in[i];
    phase[i] = wrap_phase(fast_atan2(y, x));
    mod[i] = scale * std::sqrt(x * x + y * y);
  }
}
#endif

}  // namespace

void phase_shift_row(const float* const* rows, const std::vector<double>& shifts_rad, int width,
                     const PhaseRow& out) {
  const int n = static_cast<int>(shifts_rad.size());
  assert(n >= 3);
  // Accumulate S (in phase), C (in modulation), sum (in mean), max: frame-outer loops over
  // contiguous rows, so each inner loop vectorizes.
  float* S = out.phase;
  float* C = out.modulation;
  std::fill_n(S, width, 0.0f);
  std::fill_n(C, width, 0.0f);
  std::fill_n(out.mean, width, 0.0f);
  std::fill_n(out.max_value, width, 0.0f);
  for (int k = 0; k < n; ++k) {
    const float sk = static_cast<float>(std::sin(shifts_rad[k]));
    const float ck = static_cast<float>(std::cos(shifts_rad[k]));
    const float* r = rows[k];
    for (int x = 0; x < width; ++x) {
      S[x] += r[x] * sk;
      C[x] += r[x] * ck;
      out.mean[x] += r[x];
      out.max_value[x] = std::max(out.max_value[x], r[x]);
    }
  }
  const float inv_n = 1.0f / static_cast<float>(n);
  const float two_over_n = 2.0f * inv_n;
  for (int x = 0; x < width; ++x) out.mean[x] *= inv_n;
  if (out.resid_var != nullptr && n >= 4) {
    std::fill_n(out.resid_var, width, 0.0f);
    for (int k = 0; k < n; ++k) {
      const float sk = two_over_n * static_cast<float>(std::sin(shifts_rad[k]));
      const float ck = two_over_n * static_cast<float>(std::cos(shifts_rad[k]));
      const float* r = rows[k];
      for (int x = 0; x < width; ++x) {
        const float e = r[x] - out.mean[x] - (C[x] * ck + S[x] * sk);
        out.resid_var[x] += e * e;
      }
    }
    const float inv_dof = 1.0f / static_cast<float>(n - 3);
    for (int x = 0; x < width; ++x) out.resid_var[x] *= inv_dof;
  }
  polar_row(S, C, out.phase, out.modulation, two_over_n, width);  // in place: S, C are the outputs
}

PhaseShiftImages analyze_phase_shift(const std::vector<const ImageF*>& frames,
                                     const std::vector<double>& shifts_rad) {
  assert(!frames.empty() && frames.size() == shifts_rad.size());
  const int w = frames[0]->width, h = frames[0]->height;
  const bool resid = frames.size() >= 4;
  PhaseShiftImages out{ImageF(w, h), ImageF(w, h), ImageF(w, h), ImageF(w, h),
                       resid ? ImageF(w, h) : ImageF()};
  tbb::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& rr) {
    std::vector<const float*> rows(frames.size());
    for (int y = rr.begin(); y < rr.end(); ++y) {
      for (size_t k = 0; k < frames.size(); ++k) rows[k] = frames[k]->row(y);
      phase_shift_row(rows.data(), shifts_rad, w,
                      {out.phase.row(y), out.modulation.row(y), out.mean.row(y),
                       out.max_value.row(y), resid ? out.resid_var.row(y) : nullptr});
    }
  });
  return out;
}

}  // namespace inspect3d::sl
