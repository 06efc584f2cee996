// The 1-D crossing search of binocular phase matching along one epipolar segment
// (sl/phase_match.hpp, file comment: "Epipolar search").
#include <algorithm>
#include <cmath>
#include <limits>

#include "phase_match_internal.hpp"

namespace inspect3d::sl::phase_match_detail {

namespace {

/// A segment of a line longer than this many samples is cut (a 32768 px image's diagonal).
constexpr size_t kMaxSamples = 50000;

/// to's image border (pixel-centre convention: the image spans [-0.5, size - 0.5]) undistorted
/// into its normalized plane: the bounding box that the epipolar segment is clipped to.
void image_box(const PinholeModel& m, Eigen::Vector2d& lo, Eigen::Vector2d& hi) {
  lo.setConstant(std::numeric_limits<double>::infinity());
  hi = -lo;
  const double w = m.width - 0.5, h = m.height - 0.5;
  const int n = 64;
  for (int k = 0; k <= n; ++k) {
    const double fx = -0.5 + (w + 0.5) * k / n, fy = -0.5 + (h + 0.5) * k / n;
    for (const Eigen::Vector2d& uv : {Eigen::Vector2d(fx, -0.5), Eigen::Vector2d(fx, h),
                                      Eigen::Vector2d(-0.5, fy), Eigen::Vector2d(w, fy)}) {
      const Eigen::Vector2d xn = m.undistort(m.pixel_to_normalized(uv));
      lo = lo.cwiseMin(xn);
      hi = hi.cwiseMax(xn);
    }
  }
  // Two pixels of margin: the border is sampled, and distortion may bulge between samples.
  const double margin = 2.0 / std::min(m.K(0, 0), m.K(1, 1));
  lo.array() -= margin;
  hi.array() += margin;
}

/// Liang-Barsky: clips s in [s0, s1] of x(s) = a + s * u to the box. false when empty.
bool clip_to_box(const Eigen::Vector2d& a, const Eigen::Vector2d& u, const Eigen::Vector2d& lo,
                 const Eigen::Vector2d& hi, double& s0, double& s1) {
  for (int i = 0; i < 2; ++i) {
    if (std::abs(u[i]) < 1e-300) {
      if (a[i] < lo[i] || a[i] > hi[i]) return false;
      continue;
    }
    double t0 = (lo[i] - a[i]) / u[i], t1 = (hi[i] - a[i]) / u[i];
    if (t0 > t1) std::swap(t0, t1);
    s0 = std::max(s0, t0);
    s1 = std::min(s1, t1);
  }
  return s0 <= s1;
}

/// The straight segment of the ray's image in to's normalized plane (H&Z sec. 9.1): the ray
/// points at distances [min_range, max_range] that lie min_depth_to in front of `to`.
bool segment(const Epipolar& e, const Eigen::Vector3d& dir_from, Eigen::Vector2d& start,
             Eigen::Vector2d& dir, double& length) {
  const Eigen::Vector3d d = e.to_R_from * dir_from;
  const Eigen::Vector3d& o = e.to_t_from;
  double lo = e.min_range, hi = e.max_range;
  // depth in `to`: o.z + t d.z >= min_depth_to
  if (d.z() > 0) lo = std::max(lo, (e.min_depth_to - o.z()) / d.z());
  if (d.z() < 0) hi = std::min(hi, (e.min_depth_to - o.z()) / d.z());
  if (d.z() == 0 && o.z() < e.min_depth_to) return false;
  if (!(lo < hi)) return false;
  const Eigen::Vector3d p_lo = o + lo * d, p_hi = o + hi * d;
  start = p_lo.head<2>() / p_lo.z();
  const Eigen::Vector2d delta = p_hi.head<2>() / p_hi.z() - start;
  length = delta.norm();
  if (!(length > 0)) return false;
  dir = delta / length;
  return true;
}

CodeSample sample_at(const Epipolar& e, const CodeGrid& g, const Eigen::Vector2d& xn) {
  const Eigen::Vector2d uv = e.to->normalized_to_pixel(e.to->distort(xn));
  return sample_code(g, uv.x(), uv.y());
}

bool same_direction(const CodeSample& a, const CodeSample& b, double diff, double max_step) {
  const double d = b.code - a.code;
  return a.ok && b.ok && std::abs(d) <= max_step && (d > 0) == (diff > 0) && d != 0.0;
}

}  // namespace

CodeSample sample_code(const CodeGrid& g, double u, double v) {
  CodeSample s;
  const double fx0 = std::floor(u), fy0 = std::floor(v);
  if (!(fx0 >= 0 && fy0 >= 0 && fx0 + 1 < g.width && fy0 + 1 < g.height)) return s;
  const int x0 = static_cast<int>(fx0), y0 = static_cast<int>(fy0);
  const size_t i00 = static_cast<size_t>(y0) * g.width + x0, i01 = i00 + g.width;
  const size_t idx[4] = {i00, i00 + 1, i01, i01 + 1};
  if (!g.valid[idx[0]] || !g.valid[idx[1]] || !g.valid[idx[2]] || !g.valid[idx[3]]) return s;
  const double c[4] = {g.code[idx[0]], g.code[idx[1]], g.code[idx[2]], g.code[idx[3]]};
  const auto [mn, mx] = std::minmax({c[0], c[1], c[2], c[3]});
  if (!(mx - mn <= g.max_step)) return s;  // a jump inside the cell (or NaN)
  const double fx = u - fx0, fy = v - fy0;
  const double w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
  s.ok = true;
  for (int i = 0; i < 4; ++i) {
    s.code += w[i] * c[i];
    if (g.sigma) s.var += w[i] * w[i] * double(g.sigma[idx[i]]) * g.sigma[idx[i]];
    if (g.other) s.other += w[i] * g.other[idx[i]];
  }
  if (!g.sigma) s.var = std::numeric_limits<double>::quiet_NaN();
  return s;
}

Epipolar make_epipolar(const PosedDevice& from, const PosedDevice& to, const PhaseMatchParams& p) {
  Epipolar e;
  const Eigen::Isometry3d to_from_from = to.dev_from_world * from.dev_from_world.inverse();
  e.to_R_from = to_from_from.linear();
  e.to_t_from = to_from_from.translation();
  e.to = &to.model;
  image_box(to.model, e.box_min, e.box_max);
  // One step of sample_step_px along the larger focal length: <= 1 step in either pixel axis.
  e.step_n = p.sample_step_px / std::max(to.model.K(0, 0), to.model.K(1, 1));
  e.min_range = std::max(p.min_range_mm, p.stereo.min_range_mm);
  e.max_range = p.max_range_mm;
  e.min_depth_to = std::max(p.stereo.min_range_mm, 1e-6);
  return e;
}

namespace {

/// The clipped segment x(s) = a + s u, s in [s0, s1], of one ray o + t d (to's frame).
struct Segment {
  Eigen::Vector2d a, u;
  double s0 = 0, s1 = 0;
  Eigen::Vector3d o, d;
};

bool make_segment(const Epipolar& e, const Eigen::Vector3d& dir_from, Segment& seg) {
  double length = 0;
  if (!segment(e, dir_from, seg.a, seg.u, length)) return false;
  seg.s0 = 0;
  seg.s1 = length;
  seg.o = e.to_t_from;
  seg.d = e.to_R_from * dir_from;
  return clip_to_box(seg.a, seg.u, e.box_min, e.box_max, seg.s0, seg.s1);
}

/// s of the ray point at distance t (NaN when it is not in front of `to`).
double s_of_depth(const Segment& seg, double t) {
  const Eigen::Vector3d p = seg.o + t * seg.d;
  if (!(p.z() > 0)) return std::numeric_limits<double>::quiet_NaN();
  return seg.u.dot(p.head<2>() / p.z() - seg.a);
}

/// Distance t along the ray of the point imaged at x (on the line): the component of
/// (o.xy + t d.xy) - x (o.z + t d.z) along u vanishes.
double depth_of(const Segment& seg, const Eigen::Vector2d& x) {
  const double xu = seg.u.dot(x);
  return (xu * seg.o.z() - seg.u.dot(seg.o.head<2>())) /
         (seg.u.dot(seg.d.head<2>()) - xu * seg.d.z());
}

/// The samples of one segment, each computed on first use: sample k is at s = s0 + k step_n.
class Sampler {
 public:
  Sampler(const Epipolar& e, const CodeGrid& g, const Segment& seg, SearchScratch& scratch)
      : e_(e), g_(g), seg_(seg), sc_(scratch) {
    n_ = std::min(kMaxSamples, static_cast<size_t>((seg.s1 - seg.s0) / e.step_n) + 2);
    if (sc_.samples.size() < n_) {
      sc_.samples.resize(n_);
      sc_.stamp.resize(n_, 0);
    }
    if (++sc_.generation == 0) {  // wrapped: forget every stamp
      std::fill(sc_.stamp.begin(), sc_.stamp.end(), 0u);
      sc_.generation = 1;
    }
  }
  [[nodiscard]] size_t size() const { return n_; }
  [[nodiscard]] double s_of(size_t k) const { return seg_.s0 + static_cast<double>(k) * e_.step_n; }
  const CodeSample& operator()(size_t k) {
    if (sc_.stamp[k] != sc_.generation) {
      sc_.samples[k] = sample_at(e_, g_, seg_.a + s_of(k) * seg_.u);
      sc_.stamp[k] = sc_.generation;
    }
    return sc_.samples[k];
  }

 private:
  const Epipolar& e_;
  const CodeGrid& g_;
  const Segment& seg_;
  SearchScratch& sc_;
  size_t n_ = 0;
};

/// Index k of the only valid crossing between samples k, k+1 for k in [k0, k1), or -1 with the
/// reason in `outcome`. Samples are read in blocks of kBlock: an accepted crossing needs 4
/// consecutive valid samples (k-1 .. k+2), which always include a block end, so a block whose
/// two ends are invalid is skipped, and so is one whose ends are valid on the same side of the
/// target (a crossing inside it would come with a second one: not locally monotonic). Both
/// shortcuts only change which rejection a line gets, never an accepted match.
long find_crossing(Sampler& get, size_t k0, size_t k1, double target, double max_step,
                   LineOutcome& outcome) {
  constexpr size_t kBlock = 4;
  const size_t n = get.size();
  long found = -1;
  int count = 0;
  bool bad = false;
  for (size_t c = k0; c < k1; c += kBlock) {
    const CodeSample& first = get(c);
    const bool first_ok = first.ok, first_below = first.code < target;
    const bool last_ok = c + kBlock < n && get(c + kBlock).ok;
    if (!first_ok && !last_ok) continue;
    if (first_ok && last_ok && first_below == (get(c + kBlock).code < target)) continue;
    for (size_t k = c; k < std::min(c + kBlock, k1) && k + 1 < n; ++k) {
      const CodeSample a = get(k), b = get(k + 1);
      if (!a.ok || !b.ok || ((a.code - target) < 0) == ((b.code - target) < 0)) continue;
      const double diff = b.code - a.code;
      // Locally monotonic: the pair and both its neighbours step the same way, none jumps.
      const bool good = std::abs(diff) <= max_step && k >= 1 && k + 2 < n &&
                        same_direction(get(k - 1), a, diff, max_step) &&
                        same_direction(b, get(k + 2), diff, max_step);
      bad |= !good;
      count += good;
      if (good) found = static_cast<long>(k);
    }
  }
  outcome = count == 1  ? LineOutcome::Found
            : count > 1 ? LineOutcome::Ambiguous
            : bad       ? LineOutcome::Jump
                        : LineOutcome::NoCrossing;
  return count == 1 ? found : -1;
}

/// Bracket index of the crossing: first in a window around the hint's depth (continuity with the
/// previous pixel of the row), else along the whole segment.
long locate(Sampler& get, const Segment& seg, const LineTarget& target, double step,
            double max_step, LineOutcome& outcome) {
  constexpr double kWindowSamples = 12;  // +- this many samples around the predicted match
  const double predicted = std::isfinite(target.hint_depth)
                               ? s_of_depth(seg, target.hint_depth)
                               : std::numeric_limits<double>::quiet_NaN();
  const double k_pred = (predicted - seg.s0) / step;
  if (k_pred > -kWindowSamples && k_pred < static_cast<double>(get.size()) + kWindowSamples) {
    const auto k0 = static_cast<size_t>(std::max(0.0, k_pred - kWindowSamples));
    const auto k1 =
        static_cast<size_t>(std::min(static_cast<double>(get.size()), k_pred + kWindowSamples));
    const long k = find_crossing(get, k0, k1, target.code, max_step, outcome);
    if (k >= 0) return k;
  }
  return find_crossing(get, 0, get.size(), target.code, max_step, outcome);
}

}  // namespace

LineMatch search_line(const Epipolar& e, const CodeGrid& g, const Eigen::Vector3d& dir_from,
                      const LineTarget& target, SearchScratch& scratch) {
  LineMatch m;
  Segment seg;
  if (!make_segment(e, dir_from, seg)) return m;
  Sampler get(e, g, seg, scratch);
  const long k = locate(get, seg, target, e.step_n, g.max_step, m.outcome);
  if (k < 0) return m;
  // Linear interpolation in the bracket, refined by regula falsi on the bilinear interpolant.
  double lo = get.s_of(static_cast<size_t>(k)), hi = lo + e.step_n;
  double d_lo = get(static_cast<size_t>(k)).code - target.code;
  double d_hi = get(static_cast<size_t>(k) + 1).code - target.code;
  m.slope = (d_hi - d_lo) / e.step_n;
  double at = lo + d_lo / (d_lo - d_hi) * (hi - lo);
  CodeSample c = sample_at(e, g, seg.a + at * seg.u);
  for (int it = 0; it < 2 && c.ok && c.code != target.code; ++it) {
    const double d = c.code - target.code;
    ((d < 0) == (d_lo < 0) ? lo : hi) = at;
    ((d < 0) == (d_lo < 0) ? d_lo : d_hi) = d;
    at = lo + d_lo / (d_lo - d_hi) * (hi - lo);
    c = sample_at(e, g, seg.a + at * seg.u);
  }
  if (!c.ok) {
    m.outcome = LineOutcome::Jump;  // the bracket's interior reads an invalid pixel
    return m;
  }
  if (g.other && !(std::abs(c.other - target.other) <= target.other_tolerance)) {
    m.outcome = LineOutcome::OtherAxis;
    return m;
  }
  m.xn = seg.a + at * seg.u;
  m.uv = e.to->normalized_to_pixel(e.to->distort(m.xn));
  m.dir_n = seg.u;
  m.var_code = c.var;
  m.depth = depth_of(seg, m.xn);
  return m;
}

}  // namespace inspect3d::sl::phase_match_detail
