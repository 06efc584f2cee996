// Binocular phase matching, set-up and the B -> A pass: map checks, the searched axis, code grids,
// matching every pixel of one camera into the other, and reading that match map back
// (sl/phase_match.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "inspect3d/core/error.hpp"
#include "phase_match_internal.hpp"

namespace inspect3d::sl::phase_match_detail {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

bool coded(const ProjectorMap& m, Axis a) { return a == Axis::X ? m.has_up : m.has_vp; }
const ImageF& code_of(const ProjectorMap& m, Axis a) { return a == Axis::X ? m.up : m.vp; }
const ImageF& sigma_of(const ProjectorMap& m, Axis a) {
  return a == Axis::X ? m.sigma_up : m.sigma_vp;
}
Axis other_axis(Axis a) { return a == Axis::X ? Axis::Y : Axis::X; }

// Median |d code / d step| of A's map along A's epipolar direction (the line through the pixel
// and the image of B's centre), on every 7th pixel: which axis the epipolar lines cross faster.
double along_line_gradient(const ProjectorMap& m, Axis axis, const PosedDevice& a,
                           const PosedDevice& b) {
  const Eigen::Vector3d e = a.dev_from_world * b.centre_in_world();  // epipole, homogeneous
  const ImageF& c = code_of(m, axis);
  std::vector<double> g;
  for (int y = 1; y + 1 < m.height; y += 7)
    for (int x = 1; x + 1 < m.width; x += 7) {
      if (!m.valid(x, y) || !m.valid(x + 1, y) || !m.valid(x - 1, y) || !m.valid(x, y + 1) ||
          !m.valid(x, y - 1))
        continue;
      const Eigen::Vector2d xn = a.model.pixel_to_normalized({x, y});
      const Eigen::Vector2d dn(e.x() - e.z() * xn.x(), e.y() - e.z() * xn.y());
      const Eigen::Vector2d dp = (a.model.K.topLeftCorner<2, 2>() * dn).normalized();
      const double gx = 0.5 * (c(x + 1, y) - c(x - 1, y)), gy = 0.5 * (c(x, y + 1) - c(x, y - 1));
      if (std::isfinite(gx) && std::isfinite(gy) && dp.allFinite())
        g.push_back(std::abs(gx * dp.x() + gy * dp.y()));
    }
  if (g.empty()) return 0.0;
  std::nth_element(g.begin(), g.begin() + static_cast<std::ptrdiff_t>(g.size() / 2), g.end());
  return g[g.size() / 2];
}

}  // namespace

void check_map(const ProjectorMap& m, const PosedDevice& cam, const char* which) {
  const auto size = [](int w, int h) { return std::to_string(w) + "x" + std::to_string(h); };
  const bool planes_ok = m.valid.same_size(m.width, m.height) &&
                         (!m.has_up || m.up.same_size(m.width, m.height)) &&
                         (!m.has_vp || m.vp.same_size(m.width, m.height));
  if (m.width != cam.model.width || m.height != cam.model.height || !planes_ok)
    throw InputError(std::string("match_phase: ") + which + " is " + size(m.width, m.height) +
                     (planes_ok ? "" : " (its planes are not)") + " but its camera is " +
                     size(cam.model.width, cam.model.height));
}

Axis choose_axis(const ProjectorMap& ma, const ProjectorMap& mb, const PosedDevice& a,
                 const PosedDevice& b, SearchAxis requested) {
  if (requested != SearchAxis::Auto) {
    const Axis ax = requested == SearchAxis::X ? Axis::X : Axis::Y;
    for (const auto* m : {&ma, &mb})
      if (!coded(*m, ax))
        throw InputError(std::string("match_phase: params.axis = ") + (ax == Axis::X ? "X" : "Y") +
                         " but " + (m == &ma ? "map_a" : "map_b") + " does not code that axis");
    return ax;
  }
  const bool x = ma.has_up && mb.has_up, y = ma.has_vp && mb.has_vp;
  if (!x && !y) throw InputError("match_phase: map_a and map_b code no common projector axis");
  if (x && y)
    return along_line_gradient(ma, Axis::X, a, b) >= along_line_gradient(ma, Axis::Y, a, b)
               ? Axis::X
               : Axis::Y;
  return x ? Axis::X : Axis::Y;
}

CodeGrid make_grid(const ProjectorMap& m, Axis axis, bool check_other, double max_step) {
  CodeGrid g;
  g.width = m.width;
  g.height = m.height;
  g.code = code_of(m, axis).pixels.data();
  const ImageF& s = sigma_of(m, axis);
  g.sigma = s.same_size(m.width, m.height) ? s.pixels.data() : nullptr;
  g.other = check_other ? code_of(m, other_axis(axis)).pixels.data() : nullptr;
  g.valid = m.valid.pixels.data();
  g.max_step = max_step;
  return g;
}

LineTarget target_at(const CodeGrid& g, size_t i, double tolerance, double hint_depth) {
  return {g.code[i], g.other ? g.other[i] : 0.0, tolerance, hint_depth};
}

// Every valid pixel of `from` matched into `to`: the match's pixel in `to`, NaN where none.
void match_all(const CodeGrid& from, const CodeGrid& to, const CameraRays& rays, const Epipolar& e,
               const PhaseMatchParams& p, ImageF& mx, ImageF& my) {
  mx = ImageF(from.width, from.height, kNaN);
  my = ImageF(from.width, from.height, kNaN);
  for_each_row(from.height, p.threads, [&](int y, SearchScratch& scratch) {
    double hint = std::numeric_limits<double>::quiet_NaN();  // previous match of the row
    for (int x = 0; x < from.width; ++x) {
      const size_t i = static_cast<size_t>(y) * from.width + x;
      if (!from.valid[i]) {
        hint = std::numeric_limits<double>::quiet_NaN();
        continue;
      }
      const LineMatch m = search_line(e, to, rays.dir(i),
                                      target_at(from, i, p.other_axis_tolerance_px, hint), scratch);
      hint = m.outcome == LineOutcome::Found ? m.depth : std::numeric_limits<double>::quiet_NaN();
      if (m.outcome != LineOutcome::Found) continue;
      mx.pixels[i] = static_cast<float>(m.uv.x());
      my.pixels[i] = static_cast<float>(m.uv.y());
    }
  });
}

// B's match map interpolated at B's sub-pixel uv over those of its 4 pixels that have a match.
std::optional<Eigen::Vector2d> back_match(const ImageF& bx, const ImageF& by,
                                          const Eigen::Vector2d& uv) {
  const double fx0 = std::floor(uv.x()), fy0 = std::floor(uv.y());
  if (!(fx0 >= 0 && fy0 >= 0 && fx0 + 1 < bx.width && fy0 + 1 < bx.height)) return std::nullopt;
  const int x0 = static_cast<int>(fx0), y0 = static_cast<int>(fy0);
  const double fx = uv.x() - fx0, fy = uv.y() - fy0;
  Eigen::Vector2d sum(0, 0);
  double wsum = 0;
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx) {
      const float px = bx(x0 + dx, y0 + dy), py = by(x0 + dx, y0 + dy);
      if (!std::isfinite(px)) continue;
      const double w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy);
      sum += w * Eigen::Vector2d(px, py);
      wsum += w;
    }
  if (!(wsum > 1e-6)) return std::nullopt;
  return sum / wsum;
}

}  // namespace inspect3d::sl::phase_match_detail
