// Per-pixel families: phase_shift, multi_frequency, gray_code, gray_phase. Each is one oneTBB
// parallel_for over row blocks; a block allocates its row buffers once, then every row runs the
// contiguous kernels of phase_shift.hpp / gray_code.hpp and a scalar combine loop.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/format.hpp"
#include "inspect3d/sl/phase_shift.hpp"
#include "inspect3d/sl/temporal_unwrap.hpp"
#include "sl/decode_internal.hpp"

namespace inspect3d::sl::detail {

namespace {

constexpr double kTwoPi = 6.283185307179586476925;
constexpr int kRowGrain = 8;

/// Row buffers of one phase set.
struct PhaseBuffers {
  std::vector<float> phase, modulation, mean, max_value, resid_var;
  std::vector<const float*> rows;
  explicit PhaseBuffers(int w, size_t n)
      : phase(w), modulation(w), mean(w), max_value(w), resid_var(n >= 4 ? w : 0), rows(n) {}
  void run(const DecodeContext& ctx, const PhaseSet& ps, int y) {
    for (size_t k = 0; k < ps.frames.size(); ++k) rows[k] = ctx.frames[ps.frames[k]].row(y);
    phase_shift_row(rows.data(), ps.shifts_rad, ctx.width,
                    {phase.data(), modulation.data(), mean.data(), max_value.data(),
                     resid_var.empty() ? nullptr : resid_var.data()});
  }
  [[nodiscard]] bool good(const DecodeContext& ctx, int x) const {
    return modulation[x] >= ctx.params.min_modulation_dn && max_value[x] < ctx.saturation;
  }
  /// sigma of the coded coordinate from phase noise: sqrt(2/N) sigma_I / B * p / 2 pi.
  [[nodiscard]] float sigma_u(const DecodeContext& ctx, const PhaseSet& ps, int x) const {
    const float rv = resid_var.empty() ? -1.0f : resid_var[x];
    const double n = static_cast<double>(ps.frames.size());
    const double s_phi = std::sqrt(2.0 / n) * ctx.noise.sigma(mean[x], rv) / modulation[x];
    return static_cast<float>(s_phi * ps.period_px / kTwoPi);
  }
};

bool inside(double u, int extent) { return u >= -0.5 && u <= extent - 0.5; }

UnwrapPlan plan_for(const AxisLayout& a, const std::string& family, const std::string& unwrap) {
  std::vector<double> periods;
  for (const auto& ps : a.phases) periods.push_back(ps.period_px);
  if (family == "phase_shift") {
    if (periods.size() != 1 || periods[0] < a.extent)
      throw InputError("sequence.periods_px: phase_shift with period " +
                       format_number(periods.empty() ? 0.0 : periods[0]) + " px < coded extent " +
                       std::to_string(a.extent) +
                       " px is ambiguous; use decode_wrapped_phase() or a multi_frequency / "
                       "gray_phase sequence");
    return UnwrapPlan{UnwrapMethod::Hierarchical, static_cast<double>(a.extent), {periods}};
  }
  if (unwrap != "hierarchical" && unwrap != "heterodyne")
    throw InputError("sequence.unwrap: '" + unwrap + "' (use hierarchical or heterodyne)");
  return make_unwrap_plan(
      periods, unwrap == "heterodyne" ? UnwrapMethod::Heterodyne : UnwrapMethod::Hierarchical,
      a.extent);
}

}  // namespace

GrayRows gray_rows(const DecodeContext& ctx, const GraySet& g, int y, float* threshold_row) {
  GrayRows r;
  r.bits = g.bits();
  for (int b = 0; b < r.bits; ++b) {
    r.pos[b] = ctx.frames[g.pos[b]].row(y);
    r.neg[b] = g.neg.empty() ? nullptr : ctx.frames[g.neg[b]].row(y);
  }
  if (g.neg.empty()) {
    const float* w = ctx.frames[ctx.layout.white].row(y);
    const float* k = ctx.frames[ctx.layout.black].row(y);
    for (int x = 0; x < ctx.width; ++x) threshold_row[x] = 0.5f * (w[x] + k[x]);
    r.threshold = threshold_row;
  }
  return r;
}

void check_gray_decidable(const DecodeContext& ctx, const GraySet& g) {
  if (g.bits() > kMaxGrayBits)
    throw InputError("sequence.gray_bits: at most " + std::to_string(kMaxGrayBits) + " bits");
  if (g.neg.empty() && (ctx.layout.white < 0 || ctx.layout.black < 0))
    throw InputError(
        "sequence: Gray code frames need complements or white/black references to decode");
}

void decode_axis_phase_only(const DecodeContext& ctx, const AxisLayout& a,
                            const std::string& family, const std::string& unwrap,
                            const AxisTarget& out) {
  const UnwrapPlan plan = plan_for(a, family, unwrap);
  const bool single = a.phases.size() == 1;
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  tbb::parallel_for(tbb::blocked_range<int>(0, ctx.height, kRowGrain), [&](const auto& rr) {
    std::vector<PhaseBuffers> buf;
    for (const auto& ps : a.phases) buf.emplace_back(ctx.width, ps.frames.size());
    std::vector<float> wrapped(a.phases.size());
    for (int y = rr.begin(); y < rr.end(); ++y) {
      for (size_t l = 0; l < buf.size(); ++l) buf[l].run(ctx, a.phases[l], y);
      const size_t row0 = out.row0(y);
      if (out.texture) std::copy(buf[0].mean.begin(), buf[0].mean.end(), out.texture + row0);
      if (out.modulation)
        std::copy(buf[0].modulation.begin(), buf[0].modulation.end(), out.modulation + row0);
      for (int x = 0; x < ctx.width; ++x) {
        bool ok = true;
        for (size_t l = 0; l < buf.size(); ++l) {
          ok = ok && buf[l].good(ctx, x);
          wrapped[l] = buf[l].phase[x];
        }
        double u = 0.0;
        if (ok)
          u = single ? absolute_from_single_period(wrapped[0], a.phases[0].period_px, a.extent)
                     : unwrap_coordinate(wrapped.data(), plan);
        ok = ok && inside(u, a.extent);
        out.coord[row0 + x] = ok ? static_cast<float>(u) : kNaN;
        out.sigma[row0 + x] = ok ? buf[0].sigma_u(ctx, a.phases[0], x) : kNaN;
        out.valid[row0 + x] = ok;
      }
    }
  });
}

void decode_axis_gray(const DecodeContext& ctx, const AxisLayout& a, const AxisTarget& out) {
  check_gray_decidable(ctx, a.gray);
  const GraySet& g = a.gray;
  // A code word is a uniform distribution over stripe_px projector pixels: sigma = w / sqrt(12).
  const float sigma = static_cast<float>(g.stripe_px / std::sqrt(12.0));
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  tbb::parallel_for(tbb::blocked_range<int>(0, ctx.height, kRowGrain), [&](const auto& rr) {
    std::vector<float> thr(ctx.width), maxd(ctx.width);
    std::vector<std::int32_t> code(ctx.width);
    std::vector<std::uint8_t> weak(ctx.width);
    for (int y = rr.begin(); y < rr.end(); ++y) {
      const GrayRows rows = gray_rows(ctx, g, y, thr.data());
      gray_code_row(rows, ctx.width, static_cast<float>(ctx.params.gray_min_diff_dn), code.data(),
                    weak.data(), maxd.data());
      const float* white = ctx.layout.white >= 0 ? ctx.frames[ctx.layout.white].row(y) : nullptr;
      const float* black = ctx.layout.black >= 0 ? ctx.frames[ctx.layout.black].row(y) : nullptr;
      const bool refs = white != nullptr && black != nullptr;
      const size_t row0 = out.row0(y);
      for (int x = 0; x < ctx.width; ++x) {
        const float contrast = refs ? white[x] - black[x] : maxd[x];
        if (out.texture)
          out.texture[row0 + x] =
              refs ? 0.5f * (white[x] + black[x]) : 0.5f * (rows.pos[0][x] + rows.neg[0][x]);
        if (out.modulation) out.modulation[row0 + x] = contrast;
        const bool ok =
            weak[x] == 0 && code[x] < g.words && contrast >= ctx.params.min_modulation_dn;
        out.coord[row0 + x] =
            ok ? static_cast<float>(gray_word_centre(code[x], g.stripe_px)) : kNaN;
        out.sigma[row0 + x] = ok ? sigma : kNaN;
        out.valid[row0 + x] = ok;
      }
    }
  });
}

}  // namespace inspect3d::sl::detail
