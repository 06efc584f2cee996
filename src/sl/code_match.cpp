// Camera-camera matching of decoded projector cells and their triangulation (sl/code_match.hpp).
#include "inspect3d/sl/code_match.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace inspect3d::sl {

namespace {

/// sqrt(2) / sqrt(12): two centroids, each with a rounding-level (+-0.5 px uniform) error.
constexpr double kCentroidFloorPx = 0.408;

/// The pixels of one camera that decode to one projector cell.
struct CellSum {
  std::uint64_t key = 0;  ///< (cell row << 32) | cell column
  double sum_x = 0, sum_y = 0, sum_texture = 0;
  int count = 0;
};

// Valid pixels, sorted by (cell, pixel index) and summed per cell: the order of summation is the
// pixel order, so the centroids do not depend on threads.
std::vector<CellSum> bucket_cells(const ProjectorMap& m, double cell_px, int min_pixels) {
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
  keyed.reserve(m.count_valid());
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      if (!m.valid(x, y)) continue;
      const double cx = std::floor((m.up(x, y) + 0.5) / cell_px);
      const double cy = std::floor((m.vp(x, y) + 0.5) / cell_px);
      if (!(cx >= 0 && cy >= 0 && cx < 4.0e9 && cy < 4.0e9)) continue;  // NaN or outside
      const auto key = (static_cast<std::uint64_t>(cy) << 32) | static_cast<std::uint64_t>(cx);
      keyed.emplace_back(key, static_cast<std::uint32_t>(y * m.width + x));
    }
  std::sort(keyed.begin(), keyed.end());
  std::vector<CellSum> cells;
  for (size_t i = 0; i < keyed.size();) {
    CellSum c;
    c.key = keyed[i].first;
    for (; i < keyed.size() && keyed[i].first == c.key; ++i) {
      const std::uint32_t p = keyed[i].second;
      c.sum_x += p % static_cast<std::uint32_t>(m.width);
      c.sum_y += p / static_cast<std::uint32_t>(m.width);
      c.sum_texture += m.texture.pixels.empty() ? 0.0 : m.texture.pixels[p];
      ++c.count;
    }
    if (c.count >= min_pixels) cells.push_back(c);
  }
  return cells;
}

Eigen::Vector2d centroid(const CellSum& c) { return {c.sum_x / c.count, c.sum_y / c.count}; }

/// Cells seen by both cameras (merge of the two sorted lists), as unsolved matches.
std::vector<CodeMatch> common_cells(const std::vector<CellSum>& a, const std::vector<CellSum>& b) {
  std::vector<CodeMatch> out;
  for (size_t i = 0, j = 0; i < a.size() && j < b.size();) {
    if (a[i].key < b[j].key) {
      ++i;
    } else if (b[j].key < a[i].key) {
      ++j;
    } else {
      CodeMatch m;
      m.uv_a = centroid(a[i]);
      m.uv_b = centroid(b[j]);
      m.pixels_a = a[i].count;
      m.pixels_b = b[j].count;
      m.texture = static_cast<float>(a[i].sum_texture / a[i].count);
      out.push_back(m);
      ++i;
      ++j;
    }
  }
  return out;
}

enum class Outcome : std::uint8_t { Kept, Epipolar, Geometry };

// Residual, midpoint, and the residual-based uncertainty of one match (sl/code_match.hpp).
Outcome solve_match(const PosedDevice& a, const PosedDevice& b, const CodeMatchParams& p,
                    CodeMatch& m) {
  m.epipolar_px = epipolar_residual_px(a, m.uv_a, b, m.uv_b);
  if (!(m.epipolar_px <= p.max_epipolar_px)) return Outcome::Epipolar;
  const auto s = triangulate_stereo(a, m.uv_a, b, m.uv_b, p.stereo);
  if (!s) return Outcome::Geometry;
  m.point = s->point;
  m.gap_mm = s->gap_mm;
  // Depth direction in B: the image of A's ray near the point (its epipolar line).
  Eigen::Vector3d oa, da;
  a.ray_world(m.uv_a, oa, da);
  const auto near = b.project_world(oa + 0.99 * s->t_a * da);
  const auto far = b.project_world(oa + 1.01 * s->t_a * da);
  m.uncertainty_mm = std::numeric_limits<double>::quiet_NaN();
  if (near && far && (*far - *near).norm() > 0) {
    const Eigen::Vector2d step = (*far - *near).normalized();
    const auto moved = triangulate_stereo(a, m.uv_a, b, m.uv_b + step, p.stereo);
    if (moved)
      m.uncertainty_mm =
          (moved->point - s->point).norm() * std::hypot(m.epipolar_px, kCentroidFloorPx);
  }
  if (p.frame == CloudFrame::Camera) m.point = a.dev_from_world * m.point;
  return Outcome::Kept;
}

std::vector<Outcome> solve_all(const PosedDevice& a, const PosedDevice& b, const CodeMatchParams& p,
                               std::vector<CodeMatch>& matches) {
  std::vector<Outcome> outcome(matches.size());
  auto body = [&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, matches.size(), 1024),
                      [&](const tbb::blocked_range<size_t>& r) {
                        for (size_t i = r.begin(); i < r.end(); ++i)
                          outcome[i] = solve_match(a, b, p, matches[i]);
                      });
  };
  if (p.threads > 0) {
    tbb::task_arena arena(p.threads);
    arena.execute(body);
  } else {
    body();
  }
  return outcome;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

std::string fmt_px(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

}  // namespace

double epipolar_residual_px(const PosedDevice& cam_a, const Eigen::Vector2d& uv_a,
                            const PosedDevice& cam_b, const Eigen::Vector2d& uv_b) {
  const Eigen::Isometry3d b_from_a = cam_b.dev_from_world * cam_a.dev_from_world.inverse();
  const Eigen::Vector3d t = b_from_a.translation();
  Eigen::Matrix3d tx;
  tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  const Eigen::Matrix3d E = tx * b_from_a.linear();
  const Eigen::Vector3d xa = cam_a.model.ray(uv_a);  // undistorted, normalized (z = 1)
  const Eigen::Vector3d pb = cam_b.model.K * cam_b.model.ray(uv_b);
  const Eigen::Vector3d line = cam_b.model.K.inverse().transpose() * (E * xa);  // F uv_a
  const double n = std::hypot(line.x(), line.y());
  return n > 0 ? std::abs(line.dot(pb / pb.z())) / n : std::numeric_limits<double>::infinity();
}

CodeMatchResult match_codes(const ProjectorMap& map_a, const ProjectorMap& map_b,
                            const PosedDevice& cam_a, const PosedDevice& cam_b,
                            const CodeMatchParams& p) {
  if (map_a.width != cam_a.model.width || map_a.height != cam_a.model.height ||
      map_b.width != cam_b.model.width || map_b.height != cam_b.model.height)
    throw std::invalid_argument("match_codes: map size differs from its camera's");
  CodeMatchResult r;
  if (!map_a.has_up || !map_a.has_vp || !map_b.has_up || !map_b.has_vp) {
    r.status = "camera-camera matching needs both projector axes coded (x and y)";
    return r;
  }
  const std::vector<CellSum> a = bucket_cells(map_a, p.cell_px, p.min_pixels_per_cell);
  const std::vector<CellSum> b = bucket_cells(map_b, p.cell_px, p.min_pixels_per_cell);
  CodeMatchStats& s = r.stats;
  s.cells_a = a.size();
  s.cells_b = b.size();
  std::vector<CodeMatch> all = common_cells(a, b);
  s.common_cells = all.size();
  if (all.empty()) {
    r.status = "no projector cell seen by both cameras";
    return r;
  }
  const std::vector<Outcome> outcome = solve_all(cam_a, cam_b, p, all);
  std::vector<double> residuals, inliers;
  residuals.reserve(all.size());
  for (size_t i = 0; i < all.size(); ++i) {
    residuals.push_back(all[i].epipolar_px);
    s.rejected_epipolar += outcome[i] == Outcome::Epipolar;
    s.rejected_geometry += outcome[i] == Outcome::Geometry;
    if (outcome[i] != Outcome::Kept) continue;
    inliers.push_back(all[i].epipolar_px);
    r.matches.push_back(all[i]);
  }
  s.matched = r.matches.size();
  s.residual_median_px = quantile(residuals, 0.5);
  s.residual_p90_px = quantile(residuals, 0.9);
  s.inlier_residual_median_px = quantile(inliers, 0.5);
  s.inlier_residual_p90_px = quantile(inliers, 0.9);
  const double inlier_fraction = static_cast<double>(s.common_cells - s.rejected_epipolar) /
                                 static_cast<double>(s.common_cells);
  if (inlier_fraction < p.min_inlier_fraction) {
    r.status = "the calibration does not fit the codes: median epipolar residual " +
               fmt_px(s.residual_median_px) + " px, only " + fmt_px(100.0 * inlier_fraction) +
               " % of " + std::to_string(s.common_cells) + " common cells within " +
               fmt_px(p.max_epipolar_px) + " px (wrong or swapped camera poses?)";
    r.matches.clear();
  } else if (r.matches.empty()) {
    r.status = "no match triangulated (rays parallel or behind a camera)";
  }
  return r;
}

PointCloud code_match_cloud(const CodeMatchResult& result) {
  PointCloud c;
  c.resize(result.matches.size());
  c.valid.assign(c.size(), 1);
  for (const char* name : {"texture", "uncertainty", "epipolar_px", "gap_mm"}) c.add_scalar(name);
  // Looked up after all are added: add_scalar may move the earlier fields.
  ScalarField& tex = *c.scalar("texture");
  ScalarField& unc = *c.scalar("uncertainty");
  ScalarField& epi = *c.scalar("epipolar_px");
  ScalarField& gap = *c.scalar("gap_mm");
  for (size_t i = 0; i < result.matches.size(); ++i) {
    const CodeMatch& m = result.matches[i];
    c.positions[i] = m.point.cast<float>();
    tex.values[i] = m.texture;
    unc.values[i] = static_cast<float>(m.uncertainty_mm);
    epi.values[i] = static_cast<float>(m.epipolar_px);
    gap.values[i] = static_cast<float>(m.gap_mm);
  }
  return c;
}

}  // namespace inspect3d::sl
