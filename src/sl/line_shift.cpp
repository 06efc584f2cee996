// line_shift decoding (method: include/inspect3d/sl/line_shift.hpp).
#include "inspect3d/sl/line_shift.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <mutex>

#include "sl/edge_map.hpp"

namespace inspect3d::sl {

void find_line_peaks(const float* f, int n, const std::function<float(float)>& sigma_of,
                     float min_slope, std::vector<RowPeak>& out) {
  out.clear();
  auto g4 = [f](int i) { return f[i - 2] + f[i - 1] - f[i + 1] - f[i + 2]; };
  if (n < 6) return;
  float g_prev = g4(2);
  for (int i = 2; i + 3 < n; ++i) {
    const float g_next = g4(i + 1);
    if (g_prev < 0.0f && g_next >= 0.0f) {
      const float slope = g_next - g_prev;
      if (slope >= min_slope) {
        // x = i + g0 / (g0 - g1) with g0 = g4(i), g1 = g4(i + 1): dx/dg0 = -g1 / s^2,
        // dx/dg1 = g0 / s^2 (s = g1 - g0). Samples i-2 .. i+3 enter g0 with weights
        // (+1, +1, 0, -1, -1, 0) and g1 with (0, +1, +1, 0, -1, -1); two of them are shared, so
        // the variance is summed per sample, each with its own sigma.
        const float a = -g_next / (slope * slope), b = g_prev / (slope * slope);
        const float w[6] = {a, a + b, b, -a, -a - b, -b};
        float var = 0.0f;
        for (int k = 0; k < 6; ++k) {
          const float sk = sigma_of(f[i - 2 + k]);
          var += w[k] * w[k] * sk * sk;
        }
        out.push_back({i + g_prev / (g_prev - g_next), std::sqrt(var)});
      }
    }
    g_prev = g_next;
  }
}

namespace detail {

namespace {

struct LineRow {
  int n, p;
  std::vector<float> thr, maxd, texture, contrast, hi, lo;
  std::vector<std::uint8_t> weak, brightest;
  std::vector<std::int32_t> code;
  std::vector<RowPeak> peaks;
  std::vector<EdgeSample> samples;
  LineRow(int n_, int p_)
      : n(n_),
        p(p_),
        thr(n),
        maxd(n),
        texture(n),
        contrast(n),
        hi(n),
        lo(n),
        weak(n),
        brightest(n),
        code(n) {}
};

/// Per pixel: mean, max - min over the line frames and the brightest frame's shift.
void line_statistics(const DecodeContext& ctx, const LineSet& ls, int y, LineRow& r) {
  std::vector<float>& hi = r.hi;
  std::vector<float>& lo = r.lo;
  std::fill(hi.begin(), hi.end(), -INFINITY);
  std::fill(lo.begin(), lo.end(), INFINITY);
  std::fill(r.texture.begin(), r.texture.end(), 0.0f);
  for (int s = 0; s < r.p; ++s) {
    const float* f = ctx.frames[ls.frames[s]].row(y);
    for (int x = 0; x < r.n; ++x) {
      r.texture[x] += f[x];
      if (f[x] > hi[x]) {
        hi[x] = f[x];
        r.brightest[x] = static_cast<std::uint8_t>(s);
      }
      lo[x] = std::min(lo[x], f[x]);
    }
  }
  for (int x = 0; x < r.n; ++x) {
    r.texture[x] /= static_cast<float>(r.p);
    r.contrast[x] = hi[x] - lo[x];
  }
}

bool brightest_near(const LineRow& r, int i, int s) {
  for (int x = std::max(0, i - 1); x <= std::min(r.n - 1, i + 1); ++x)
    if (r.brightest[x] == s) return true;
  return false;
}

}  // namespace

void decode_axis_lines(const DecodeContext& ctx, const AxisLayout& a, const AxisTarget& out,
                       std::vector<EdgePoint>& peaks) {
  check_gray_decidable(ctx, a.gray);
  const LineSet& ls = a.lines;
  const double centre = 0.5 * (ls.width_px - 1);  // line centre offset from its first pixel
  const DecodeParams& prm = ctx.params;
  std::mutex peaks_mutex;
  const std::function<float(float)> sigma_of = [&ctx](float v) {
    return ctx.noise.sigma(v, -1.0f);
  };
  tbb::parallel_for(tbb::blocked_range<int>(0, ctx.height, 4), [&](const auto& rr) {
    LineRow r(ctx.width, ls.period_px);
    std::vector<EdgePoint> local;
    for (int y = rr.begin(); y < rr.end(); ++y) {
      const GrayRows gr = gray_rows(ctx, a.gray, y, r.thr.data());
      gray_code_row(gr, r.n, static_cast<float>(prm.gray_min_diff_dn), r.code.data(), r.weak.data(),
                    r.maxd.data());
      line_statistics(ctx, ls, y, r);
      r.samples.clear();
      for (int s = 0; s < r.p; ++s) {
        const float* f = ctx.frames[ls.frames[s]].row(y);
        find_line_peaks(f, r.n, sigma_of, static_cast<float>(prm.min_modulation_dn) * 0.1f,
                        r.peaks);
        for (const RowPeak& pk : r.peaks) {
          const int i = std::clamp(static_cast<int>(std::lround(pk.x)), 0, r.n - 1);
          const int c = r.code[i];
          if (r.contrast[i] < prm.min_modulation_dn || r.weak[i] > 1 || c >= a.gray.words ||
              !brightest_near(r, i, s))
            continue;
          const double t = s + centre + 0.5;
          const int word = correct_gray_word(c, t, ls.period_px, a.gray.words, gr, i, r.maxd[i],
                                             prm.gray_weak_ratio);
          const double u = static_cast<double>(word) * ls.period_px + s + centre;
          r.samples.push_back({pk.x, static_cast<float>(u), pk.sigma_x});
        }
      }
      const size_t row0 = out.row0(y);
      if (out.texture) std::copy(r.texture.begin(), r.texture.end(), out.texture + row0);
      if (out.modulation) std::copy(r.contrast.begin(), r.contrast.end(), out.modulation + row0);
      clear_pixels(out, row0, row0 + r.n);
      fill_row_from_edges(r.samples, r.n, y, out.coord + row0, out.sigma + row0, out.valid + row0,
                          local);
    }
    const std::lock_guard<std::mutex> lock(peaks_mutex);
    peaks.insert(peaks.end(), local.begin(), local.end());
  });
}

}  // namespace detail

EdgeDecode decode_line_shift(const std::vector<ImageF>& frames, const SequenceSpec& spec,
                             const DecodeParams& params) {
  EdgeDecode out;
  detail::decode_edge_family(frames, spec, params, detail::decode_axis_lines, out);
  return out;
}

}  // namespace inspect3d::sl
