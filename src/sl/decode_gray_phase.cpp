// gray_phase: Gray word c = fringe order, phase = position inside the period p.
//   u_mod = phi p / 2 pi in [0, p). Word c covers [c p - 0.5 + o, c p + p - 0.5 + o) with o the
//   Gray edge offset (SequenceSpec::gray_offset_px; default 0: pixels [c p, c p + p - 1]); the
//   phase wraps at u = c p. The coordinate congruent to u_mod inside word c is u = c p + u_mod,
//   minus p when u_mod >= p - 0.5 + o (past the word's upper edge), plus p when u_mod < o - 0.5.
//   Then the weak-bit order correction of gray_code.hpp moves u by +-p where the word was
//   misread at a boundary.
// Boundary rule: that cut lies on the Gray edges, where the Gray bits are least certain, so a
//   pixel within a fraction of a pixel of an edge can have its phase on the other side of the cut
//   (phase noise) while its Gray word is read right: u then lands at the word's other end, a
//   period off. Where u is within kCutSigmas sigma_u of a cut (t < band or t > p - band, t = u -
//   the word's lower edge), the phase cannot tell the side, and the Gray bits decide at which of
//   the word's two boundaries the pixel lies (nearer_gray_boundary: the boundary whose separating
//   bit is clearly the weaker); where they cannot tell either, the pixel is left undecoded.
// Complementary Gray code (Zhang2012, Sec. 2): the extra bit of stripe p / 2 gives, with the
//   others, the (n+1)-bit word V2 and K2 = (V2 + 1) >> 1, whose edges lie at the middles of the
//   ordinary words. Two-order rule: where the phase puts the pixel within p / 4 of an ordinary
//   edge (tau < p/4 or tau >= 3p/4, tau = position after the edge), K2 decides the order,
//   elsewhere K1 = c; neither is used near its own edges, so no weak bit is needed.
// No complements and no references: the Gray bits are thresholded at the phase frames' mean A.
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
// Boundary rule (top of the file): the phase may be on the wrong side of a Gray word boundary
// when it lies within a few sigma of it. 3 sigma (a normal error exceeds it once in 740): a pixel
// beyond it could only be a period off if its phase erred by more than 3 sigma AND its bits
// showed no mixing although it lies at an edge. Measured on 30 virtual scans of planes and
// spheres (640 x 480, as tests/sl/gray_phase_boundary_test.cpp): no order error with 2.5, 3 or 4
// sigma; 4 sigma left 2.5x more pixels undecoded (0.04 % against 0.02 %).
constexpr float kCutSigmas = 3.0f;
// The two boundaries' separating bits must differ by 4 sigma of their difference to decide.
constexpr float kMarginSigmas = 4.0f;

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

namespace {

/// Where the phase cannot tell on which side of a Gray word boundary a pixel lies: within
/// band_px (kCutSigmas sigma of u) of the cut. margin_dn: how much weaker one boundary's
/// separating bit must be than the other's to decide (kMarginSigmas sigma of the difference).
struct BoundaryCut {
  float band_px = 0.0f, margin_dn = 0.0f;
};

/// Fringe order rules of one axis (see the top of this file).
struct OrderRule {
  const GraySet& g;
  double p;
  int extent;
  double weak_ratio;
  float pf, of;
  bool alias_top;  ///< words == 2^bits: the sliver past the last word reads as the last word

  OrderRule(const GraySet& gs, double period, int ext, double ratio)
      : g(gs),
        p(period),
        extent(ext),
        weak_ratio(ratio),
        pf(static_cast<float>(period)),
        of(static_cast<float>(gs.offset_px)),
        alias_top(gs.bits() < 31 && gs.words == (1 << gs.bits())) {}

  /// Plain Gray code + boundary rule + weak-bit correction; NaN when the pixel is ambiguous.
  /// `cut` says where the phase cannot tell the side of a word boundary (see the file comment).
  [[nodiscard]] float plain(int c, float u_mod, const GrayRows& gr, int x, float maxd, float mind,
                            const BoundaryCut& cut) const {
    float u = static_cast<float>(c) * pf + u_mod - (u_mod >= pf - 0.5f + of ? pf : 0.0f) +
              (u_mod < of - 0.5f ? pf : 0.0f);
    int word = c;
    const double t = u - (c * p - 0.5 + g.offset_px);
    if (weak_ratio > 0.0 && (t < cut.band_px || t > p - cut.band_px)) {
      const int side = nearer_gray_boundary(c, g.words, gr, x, maxd, cut.margin_dn);
      if (side == 0) return std::numeric_limits<float>::quiet_NaN();
      word = t < cut.band_px ? c + (side > 0 ? 1 : 0) : c - (side < 0 ? 1 : 0);
    } else if (mind < static_cast<float>(weak_ratio) * maxd) {
      // Only a pixel with a weak bit can have been misread (gray_code.hpp).
      word = correct_gray_word(c, t, p, g.words, gr, x, maxd, weak_ratio);
    }
    u += static_cast<float>(word - c) * pf;
    if (g.offset_px != 0.0 && ambiguous_at_ends(word, u - (word * p - 0.5 + g.offset_px)))
      return std::numeric_limits<float>::quiet_NaN();
    return u;
  }

  /// With o > 0 the first o px of the extent lie before word 0's lower edge and read as word 0's
  /// last o px; with o < 0 and a full code the sliver past the last word reads as its first -o
  /// px. Both bands of the word are left undecoded.
  [[nodiscard]] bool ambiguous_at_ends(int word, double t) const {
    if (g.offset_px > 0 && word == 0) return t >= p - g.offset_px;
    if (g.offset_px < 0 && alias_top && word == g.words - 1) return t < -g.offset_px;
    return false;
  }

  /// Two-order rule of the complementary Gray code; NaN where the order is out of range.
  [[nodiscard]] float complementary(int c, bool extra_bit, float u_mod) const {
    const int v2 = (c << 1) | (static_cast<int>(extra_bit) ^ (c & 1));
    const int k2 = (v2 + 1) >> 1;
    double tau = u_mod + 0.5 - g.offset_px;  // position after an ordinary edge, mod p
    tau -= p * std::floor(tau / p);
    const bool near_edge = tau < 0.25 * p || tau >= 0.75 * p;
    const int order = near_edge ? k2 : c;
    if (near_edge ? order > g.words : order >= g.words)
      return std::numeric_limits<float>::quiet_NaN();
    const double after = near_edge && tau >= 0.5 * p ? tau - p : tau;
    return static_cast<float>(order * p - 0.5 + g.offset_px + after);
  }
};

/// Gray rows thresholded at the phase frames' mean (no complements, no references).
GrayRows mean_threshold_rows(const DecodeContext& ctx, const GraySet& g, int y, const float* mean) {
  GrayRows r;
  r.bits = g.bits();
  for (int b = 0; b < r.bits; ++b) r.pos[b] = ctx.frames[g.pos[b]].row(y);
  r.threshold = mean;
  return r;
}

}  // namespace

void decode_axis_gray_phase(const DecodeContext& ctx, const AxisLayout& a, const AxisTarget& out) {
  const GraySet& g = a.gray;
  const bool mean_threshold = g.neg.empty() && (ctx.layout.white < 0 || ctx.layout.black < 0);
  if (!mean_threshold) check_gray_decidable(ctx, g);
  if (g.bits() > kMaxGrayBits - (g.complementary() ? 1 : 0))
    throw InputError("sequence.gray_bits: at most " + std::to_string(kMaxGrayBits) +
                     " bits, the complementary bit included");
  if (a.phases.size() != 1) throw InputError("sequence.periods_px: gray_phase needs one period");
  const PhaseSet& ps = a.phases[0];
  const double p = ps.period_px;
  const double n = static_cast<double>(ps.frames.size());
  const double sigma_scale = std::sqrt(2.0 / n) * p / kTwoPi;
  const float pf = static_cast<float>(p);
  const DecodeParams& prm = ctx.params;
  const float min_diff = static_cast<float>(prm.gray_min_diff_dn);
  const OrderRule rule(g, p, a.extent, prm.gray_weak_ratio);
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  const SensorSigmaTable noise(ctx.noise, static_cast<int>(ps.frames.size()), ctx.saturation);
  // sigma of a Gray bit's d per sigma_I: I - I_inv with complements; 2 I - (W + B) with
  // references, 2 (I - A) at the phase mean (variance at most 6 sigma_I^2 for both). The boundary
  // rule compares two such |d|: the difference has sqrt(2) times that sigma.
  const float bit_sigma = g.neg.empty() ? std::sqrt(6.0f) : std::sqrt(2.0f);
  const float margin_per_sigma = kMarginSigmas * std::sqrt(2.0f) * bit_sigma;
  tbb::parallel_for(tbb::blocked_range<int>(0, ctx.height, 8), [&](const auto& rr) {
    RowState s(ctx.width, ps.frames.size());
    for (int y = rr.begin(); y < rr.end(); ++y) {
      for (size_t k = 0; k < ps.frames.size(); ++k) s.rows[k] = ctx.frames[ps.frames[k]].row(y);
      phase_shift_row(s.rows.data(), ps.shifts_rad, ctx.width,
                      {s.phase.data(), s.mod.data(), s.mean.data(), s.maxv.data(),
                       s.resid.empty() ? nullptr : s.resid.data()});
      const GrayRows gr = mean_threshold ? mean_threshold_rows(ctx, g, y, s.mean.data())
                                         : gray_rows(ctx, g, y, s.thr.data());
      gray_code_row(gr, ctx.width, min_diff, s.code.data(), s.weak.data(), s.maxd.data(),
                    s.mind.data());
      const float* extra_pos = g.complementary() ? ctx.frames[g.extra_pos].row(y) : nullptr;
      const float* extra_neg = g.extra_neg >= 0 ? ctx.frames[g.extra_neg].row(y) : nullptr;
      const size_t row0 = out.row0(y);
      if (out.texture) std::copy(s.mean.begin(), s.mean.end(), out.texture + row0);
      if (out.modulation) std::copy(s.mod.begin(), s.mod.end(), out.modulation + row0);
      for (int x = 0; x < ctx.width; ++x) {
        const int c = s.code[x];
        int weak = s.weak[x];
        float extra_d = 0.0f;
        if (extra_pos != nullptr) {
          extra_d = extra_neg != nullptr ? extra_pos[x] - extra_neg[x]
                                         : 2.0f * (extra_pos[x] - gr.threshold[x]);
          weak += std::fabs(extra_d) < min_diff;
        }
        bool ok = s.mod[x] >= prm.min_modulation_dn && s.maxv[x] < ctx.saturation && weak <= 1 &&
                  c < g.words;
        float u = 0.0f, sigma_u = kNaN;
        if (ok) {
          const float sigma_i = noise.sigma(s.mean[x], s.resid.empty() ? -1.0f : s.resid[x]);
          sigma_u = static_cast<float>(sigma_scale * sigma_i / s.mod[x]);
          const BoundaryCut cut{kCutSigmas * sigma_u, margin_per_sigma * sigma_i};
          const float u_mod = s.phase[x] * (pf / kTwoPiF);
          u = extra_pos != nullptr ? rule.complementary(c, extra_d > 0.0f, u_mod)
                                   : rule.plain(c, u_mod, gr, x, s.maxd[x], s.mind[x], cut);
          ok = u >= -0.5f && u <= a.extent - 0.5f;  // false for NaN
        }
        out.coord[row0 + x] = ok ? u : kNaN;
        out.sigma[row0 + x] = ok ? sigma_u : kNaN;
        out.valid[row0 + x] = ok;
      }
    }
  });
}

}  // namespace inspect3d::sl::detail
