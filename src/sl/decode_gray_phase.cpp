// gray_phase: Gray word c = fringe order, phase = position inside the period p.
//   u_mod = phi p / 2 pi in [0, p). Word c covers projector pixels [c p, c p + p - 1], i.e. the
//   interval [c p - 0.5, c p + p - 0.5); the phase wraps at u = c p, half a pixel inside it. The
//   coordinate congruent to u_mod inside word c is u = c p + u_mod, minus p when
//   u_mod >= p - 0.5 (the last half pixel before the boundary belongs to word c - 1's phase
//   cycle). Then the weak-bit order correction of gray_code.hpp moves u by +-p where the word was
//   misread at a boundary.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "inspect3d/core/error.hpp"
#include "inspect3d/sl/phase_shift.hpp"
#include "sl/decode_internal.hpp"

namespace inspect3d::sl::detail {

namespace {

constexpr double kTwoPi = 6.283185307179586476925;
constexpr float kTwoPiF = 6.28318530718f;

struct RowState {
  std::vector<float> thr, maxd, mind, phase, mod, mean, maxv, resid;
  std::vector<std::int32_t> code;
  std::vector<std::uint8_t> weak;
  std::vector<const float*> rows;
  RowState(int w, size_t n)
      : thr(w),
        maxd(w),
        mind(w),
        phase(w),
        mod(w),
        mean(w),
        maxv(w),
        resid(n >= 4 ? w : 0),
        code(w),
        weak(w),
        rows(n) {}
};

// With the sensor noise model sigma_I depends on the mean A alone, and on integer frames
// A = float(sum of N DN) * float(1 / N) (phase_shift_row) takes at most N * DN_max + 1 values:
// tabulate sensor_sigma_dn at exactly those floats once per decode. A lookup is used only when
// the key reproduces A bit for bit, so every value equals the direct call (~20 % of a gray_phase
// decode when made once per pixel, perf); any other A, and deep bit depths, use the formula.
class SensorSigmaTable {
 public:
  SensorSigmaTable(const NoiseModel& noise, int steps, double saturation_dn) : noise_(noise) {
    const double keys = steps * std::ceil(saturation_dn) + 1;
    if (noise.fixed_dn > 0 || noise.sensor == nullptr || keys > kMaxKeys) return;
    steps_ = static_cast<float>(steps);
    inv_steps_ = 1.0f / static_cast<float>(steps);
    table_.resize(static_cast<size_t>(keys));
    for (size_t k = 0; k < table_.size(); ++k)
      table_[k] = noise.sigma(static_cast<float>(k) * inv_steps_, -1.0f);
  }
  [[nodiscard]] float sigma(float mean, float resid_var) const {
    const float key = mean * steps_ + 0.5f;  // NaN fails the range test
    if (!table_.empty() && key >= 0.0f && key < static_cast<float>(table_.size())) {
      const auto k = static_cast<size_t>(key);
      if (static_cast<float>(k) * inv_steps_ == mean) return table_[k];
    }
    return noise_.sigma(mean, resid_var);
  }

 private:
  static constexpr double kMaxKeys = 1 << 16;  // 12-bit frames with N <= 16
  const NoiseModel& noise_;
  float steps_ = 0.0f, inv_steps_ = 0.0f;
  std::vector<float> table_;
};

}  // namespace

void decode_axis_gray_phase(const DecodeContext& ctx, const AxisLayout& a, const AxisTarget& out) {
  check_gray_decidable(ctx, a.gray);
  if (a.phases.size() != 1) throw InputError("sequence.periods_px: gray_phase needs one period");
  const GraySet& g = a.gray;
  const PhaseSet& ps = a.phases[0];
  const double p = ps.period_px;
  const double n = static_cast<double>(ps.frames.size());
  const double sigma_scale = std::sqrt(2.0 / n) * p / kTwoPi;
  const float pf = static_cast<float>(p);
  const float weak_ratio = static_cast<float>(ctx.params.gray_weak_ratio);
  const DecodeParams& prm = ctx.params;
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  const SensorSigmaTable noise(ctx.noise, static_cast<int>(ps.frames.size()), ctx.saturation);
  tbb::parallel_for(tbb::blocked_range<int>(0, ctx.height, 8), [&](const auto& rr) {
    RowState s(ctx.width, ps.frames.size());
    for (int y = rr.begin(); y < rr.end(); ++y) {
      const GrayRows gr = gray_rows(ctx, g, y, s.thr.data());
      gray_code_row(gr, ctx.width, static_cast<float>(prm.gray_min_diff_dn), s.code.data(),
                    s.weak.data(), s.maxd.data(), s.mind.data());
      for (size_t k = 0; k < ps.frames.size(); ++k) s.rows[k] = ctx.frames[ps.frames[k]].row(y);
      phase_shift_row(s.rows.data(), ps.shifts_rad, ctx.width,
                      {s.phase.data(), s.mod.data(), s.mean.data(), s.maxv.data(),
                       s.resid.empty() ? nullptr : s.resid.data()});
      const size_t row0 = out.row0(y);
      if (out.texture) std::copy(s.mean.begin(), s.mean.end(), out.texture + row0);
      if (out.modulation) std::copy(s.mod.begin(), s.mod.end(), out.modulation + row0);
      for (int x = 0; x < ctx.width; ++x) {
        const int c = s.code[x];
        bool ok = s.mod[x] >= prm.min_modulation_dn && s.maxv[x] < ctx.saturation &&
                  s.weak[x] <= 1 && c < g.words;
        float u = 0.0f;
        if (ok) {
          const float u_mod = s.phase[x] * (pf / kTwoPiF);
          u = static_cast<float>(c) * pf + u_mod - (u_mod >= pf - 0.5f ? pf : 0.0f);
          // Only a pixel with a weak bit can have been misread (gray_code.hpp).
          if (s.mind[x] < weak_ratio * s.maxd[x]) {
            const double t = u - (c * p - 0.5);
            const int word =
                correct_gray_word(c, t, p, g.words, gr, x, s.maxd[x], prm.gray_weak_ratio);
            u += static_cast<float>(word - c) * pf;
          }
          ok = u >= -0.5f && u <= a.extent - 0.5f;
        }
        const float rv = s.resid.empty() ? -1.0f : s.resid[x];
        out.coord[row0 + x] = ok ? u : kNaN;
        out.sigma[row0 + x] =
            ok ? static_cast<float>(sigma_scale * noise.sigma(s.mean[x], rv) / s.mod[x]) : kNaN;
        out.valid[row0 + x] = ok;
      }
    }
  });
}

}  // namespace inspect3d::sl::detail
