#include "surface_graph.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "inspect3d/cloud/kdtree.hpp"

namespace inspect3d::inspect::detail {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Organized grid geometry: positions, validity and the local pixel spacing along u and v.
struct Grid {
  const PointCloud& scan;
  int w, h;
  std::vector<float> su, sv;  ///< distance to the nearer valid grid neighbour along u / v, mm
  const ScalarField* sigma;   ///< the scan's "uncertainty" (1-sigma, mm) or nullptr

  [[nodiscard]] bool ok(int x, int y) const {
    return x >= 0 && y >= 0 && x < w && y < h && scan.is_valid(static_cast<size_t>(y) * w + x) &&
           scan.positions[static_cast<size_t>(y) * w + x].allFinite();
  }
  [[nodiscard]] float dist(size_t i, size_t j) const {
    return (scan.positions[i] - scan.positions[j]).norm();
  }
  // The spacing a same-surface neighbour at pixel offset (dx, dy) is expected at: each axis'
  // spacing is the smaller of the two points' (the larger may already look across an edge).
  [[nodiscard]] bool linked(size_t i, size_t j, int dx, int dy, double factor) const {
    auto pick = [](float a, float b) {
      if (std::isfinite(a) && std::isfinite(b)) return std::min(a, b);
      return std::isfinite(a) ? a : b;
    };
    float u = pick(su[i], su[j]), v = pick(sv[i], sv[j]);
    if (!std::isfinite(u)) u = v;
    if (!std::isfinite(v)) v = u;
    if (!std::isfinite(u)) return false;
    // Depth noise moves neighbours apart too (45 um noise on a 50 um grid): allow 3 sigma of
    // the difference on top, which is still far below any depth edge worth the name.
    double noise = 0.0;
    if (sigma) {
      const double a = sigma->values[i], b = sigma->values[j];
      if (std::isfinite(a) && std::isfinite(b)) noise = 3.0 * std::sqrt(a * a + b * b);
    }
    const double expected = std::abs(dx) * u + std::abs(dy) * v;
    return dist(i, j) < factor * expected + noise;
  }
};

Grid make_grid(const PointCloud& scan) {
  const ScalarField* sigma = scan.scalar("uncertainty");
  if (sigma && sigma->values.size() != scan.size()) sigma = nullptr;
  Grid g{scan, scan.width, scan.height, {}, {}, sigma};
  const size_t n = scan.size();
  g.su.assign(n, kNaN);
  g.sv.assign(n, kNaN);
  tbb::parallel_for(0, g.h, [&](int y) {
    for (int x = 0; x < g.w; ++x) {
      if (!g.ok(x, y)) continue;
      const size_t i = static_cast<size_t>(y) * g.w + x;
      float bu = kNaN, bv = kNaN;
      for (int s : {-1, 1}) {
        if (g.ok(x + s, y)) bu = std::fmin(bu, g.dist(i, i + s));
        if (g.ok(x, y + s)) bv = std::fmin(bv, g.dist(i, i + static_cast<size_t>(s) * g.w));
      }
      g.su[i] = bu;
      g.sv[i] = bv;
    }
  });
  return g;
}

// Derivative of X along one grid axis over +/- `step` pixels from linked neighbours: central
// where both exist.
Eigen::Vector3f grid_derivative(const Grid& g, int x, int y, int ax, int ay, int step,
                                double factor) {
  const size_t i = static_cast<size_t>(y) * g.w + x;
  Eigen::Vector3f d = Eigen::Vector3f::Zero();
  int steps = 0;
  for (int s : {-step, step}) {
    const int nx = x + s * ax, ny = y + s * ay;
    if (!g.ok(nx, ny)) continue;
    const size_t j = static_cast<size_t>(ny) * g.w + nx;
    if (!g.linked(i, j, s * ax, s * ay, factor)) continue;
    d += (g.scan.positions[j] - g.scan.positions[i]) / static_cast<float>(s);
    ++steps;
  }
  if (steps == 0) return Eigen::Vector3f::Constant(kNaN);
  return d / static_cast<float>(steps);
}

// |dX/du x dX/dv| projected on the surface normal. The raw cross product of one-pixel
// differences is inflated by depth noise (45 um noise on a 50 um grid adds ~30 %: the noise
// tilts each cell), while its normal component is not, to first order. The normal comes from
// differences over a wider baseline (8 px), where the noise tilts it by ~3 degrees only.
float grid_area(const Grid& g, int x, int y, double factor) {
  const Eigen::Vector3f du = grid_derivative(g, x, y, 1, 0, 1, factor);
  const Eigen::Vector3f dv = grid_derivative(g, x, y, 0, 1, 1, factor);
  const Eigen::Vector3f cell = du.cross(dv);
  if (!cell.allFinite()) return kNaN;
  for (int step : {8, 4, 2}) {
    const Eigen::Vector3f n = grid_derivative(g, x, y, 1, 0, step, factor)
                                  .cross(grid_derivative(g, x, y, 0, 1, step, factor));
    if (n.allFinite() && n.norm() > 0.0f) return std::abs(cell.dot(n.normalized()));
  }
  return cell.norm();
}

void fill_missing_areas(std::vector<float>& area) {
  std::vector<float> finite;
  for (float a : area)
    if (std::isfinite(a) && a > 0.0f) finite.push_back(a);
  if (finite.empty()) return;
  auto mid = finite.begin() + finite.size() / 2;
  std::nth_element(finite.begin(), mid, finite.end());
  for (float& a : area)
    if (!std::isfinite(a) || a <= 0.0f) a = *mid;
}

SurfaceGraph grid_graph(const PointCloud& scan, const DefectParams& p) {
  const Grid g = make_grid(scan);
  const size_t n = scan.size();
  static constexpr int kOff[8][2] = {{1, 0}, {-1, 0},  {0, 1},  {0, -1},
                                     {1, 1}, {-1, -1}, {1, -1}, {-1, 1}};
  const int k = p.connectivity == 4 ? 4 : 8;
  SurfaceGraph sg;
  std::vector<std::uint32_t> nb(n * 8, 0xffffffffu);
  sg.area_mm2.assign(n, kNaN);
  tbb::parallel_for(0, g.h, [&](int y) {
    for (int x = 0; x < g.w; ++x) {
      if (!g.ok(x, y)) continue;
      const size_t i = static_cast<size_t>(y) * g.w + x;
      for (int o = 0; o < k; ++o) {
        const int nx = x + kOff[o][0], ny = y + kOff[o][1];
        if (!g.ok(nx, ny)) continue;
        const size_t j = static_cast<size_t>(ny) * g.w + nx;
        if (g.linked(i, j, kOff[o][0], kOff[o][1], p.link_factor))
          nb[i * 8 + o] = static_cast<std::uint32_t>(j);
      }
      sg.area_mm2[i] = grid_area(g, x, y, p.link_factor);  // NaN: a side has no neighbour
    }
  });
  sg.offsets.assign(n + 1, 0);
  for (size_t i = 0; i < n; ++i) {
    sg.offsets[i] = static_cast<std::uint32_t>(sg.adjacency.size());
    for (int o = 0; o < 8; ++o)
      if (nb[i * 8 + o] != 0xffffffffu) sg.adjacency.push_back(nb[i * 8 + o]);
  }
  sg.offsets[n] = static_cast<std::uint32_t>(sg.adjacency.size());
  fill_missing_areas(sg.area_mm2);
  return sg;
}

// Median nearest-neighbour distance over every 16th valid point: the cloud's spacing.
float median_spacing(const PointCloud& scan, const cloud::KdTree& tree) {
  std::vector<float> d;
  cloud::Neighbor nb[2];
  for (size_t i = 0; i < scan.size(); i += 16) {
    if (!scan.is_valid(i) || !scan.positions[i].allFinite()) continue;
    if (tree.knn(scan.positions[i], 2, nb) == 2) d.push_back(std::sqrt(nb[1].dist_sq));
  }
  if (d.empty()) return kNaN;
  auto mid = d.begin() + d.size() / 2;
  std::nth_element(d.begin(), mid, d.end());
  return *mid;
}

// The neighbours of i within r in its local tangent plane (PCA of a 1.6 r ball). Counting them
// in the plane, not in a 3D ball, keeps depth noise (which a ball count would mistake for a lower
// density) out of the area, and gives the local mean as many points as a 5 x 5 grid window.
std::vector<std::uint32_t> tangent_neighbours(const PointCloud& scan, size_t i,
                                              const std::vector<cloud::Neighbor>& ball, float r) {
  std::vector<std::uint32_t> out;
  if (ball.size() < 3) return out;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& f : ball) mean += scan.positions[f.index].cast<double>();
  mean /= static_cast<double>(ball.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& f : ball) {
    const Eigen::Vector3d q = scan.positions[f.index].cast<double>() - mean;
    cov += q * q.transpose();
  }
  const Eigen::Vector3d n =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
  for (const auto& f : ball) {
    const Eigen::Vector3d q = (scan.positions[f.index] - scan.positions[i]).cast<double>();
    if (f.index != i && (q - q.dot(n) * n).squaredNorm() <= static_cast<double>(r) * r)
      out.push_back(f.index);
  }
  std::sort(out.begin(), out.end());  // determinism of the region walk
  return out;
}

SurfaceGraph radius_graph(const PointCloud& scan, const DefectParams& p) {
  const cloud::KdTree tree(scan.positions, scan.valid);
  const size_t n = scan.size();
  const float r = p.link_radius_mm > 0.0 ? static_cast<float>(p.link_radius_mm)
                                         : 2.5f * median_spacing(scan, tree);
  std::vector<std::vector<std::uint32_t>> lists(n);
  SurfaceGraph sg;
  sg.area_mm2.assign(n, kNaN);
  if (std::isfinite(r) && r > 0.0f) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 512), [&](const auto& range) {
      std::vector<cloud::Neighbor> found;
      for (size_t i = range.begin(); i != range.end(); ++i) {
        if (!scan.is_valid(i) || !scan.positions[i].allFinite()) continue;
        tree.radius(scan.positions[i], 1.6f * r, found);
        lists[i] = tangent_neighbours(scan, i, found, r);
        // A tangent disc of radius r holds the neighbours and i itself.
        sg.area_mm2[i] =
            std::numbers::pi_v<float> * r * r / static_cast<float>(lists[i].size() + 1);
      }
    });
  }
  sg.offsets.assign(n + 1, 0);
  for (size_t i = 0; i < n; ++i) {
    sg.offsets[i] = static_cast<std::uint32_t>(sg.adjacency.size());
    sg.adjacency.insert(sg.adjacency.end(), lists[i].begin(), lists[i].end());
  }
  sg.offsets[n] = static_cast<std::uint32_t>(sg.adjacency.size());
  fill_missing_areas(sg.area_mm2);
  return sg;
}

void grid_window_mean(const PointCloud& scan, const std::vector<float>& dev,
                      const std::vector<float>& sig, const DefectParams& p, LocalMean& out) {
  const Grid g = make_grid(scan);
  const int hw = std::max(0, p.smoothing_radius_px);
  tbb::parallel_for(0, g.h, [&](int y) {
    for (int x = 0; x < g.w; ++x) {
      const size_t i = static_cast<size_t>(y) * g.w + x;
      if (!std::isfinite(dev[i])) continue;
      double sum = 0.0, var = 0.0;
      int count = 0;
      for (int dy = -hw; dy <= hw; ++dy) {
        for (int dx = -hw; dx <= hw; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (!g.ok(nx, ny)) continue;
          const size_t j = static_cast<size_t>(ny) * g.w + nx;
          if (!std::isfinite(dev[j])) continue;
          if (j != i && !g.linked(i, j, dx, dy, p.link_factor)) continue;
          sum += dev[j];
          var += static_cast<double>(sig[j]) * sig[j];
          ++count;
        }
      }
      out.mean[i] = static_cast<float>(sum / count);
      out.sigma[i] = static_cast<float>(std::sqrt(var) / count);
    }
  });
}

}  // namespace

SurfaceGraph build_surface_graph(const PointCloud& scan, const DefectParams& p) {
  return scan.organized() ? grid_graph(scan, p) : radius_graph(scan, p);
}

LocalMean local_mean(const PointCloud& scan, const SurfaceGraph& graph,
                     const std::vector<float>& dev, const std::vector<float>& sig,
                     const DefectParams& p) {
  const size_t n = scan.size();
  LocalMean out{std::vector<float>(n, kNaN), std::vector<float>(n, kNaN)};
  if (scan.organized()) {
    grid_window_mean(scan, dev, sig, p, out);
    return out;
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024), [&](const auto& range) {
    for (size_t i = range.begin(); i != range.end(); ++i) {
      if (!std::isfinite(dev[i])) continue;
      double sum = dev[i], var = static_cast<double>(sig[i]) * sig[i];
      int count = 1;
      for (std::uint32_t k = graph.offsets[i]; k < graph.offsets[i + 1]; ++k) {
        const std::uint32_t j = graph.adjacency[k];
        if (!std::isfinite(dev[j])) continue;
        sum += dev[j];
        var += static_cast<double>(sig[j]) * sig[j];
        ++count;
      }
      out.mean[i] = static_cast<float>(sum / count);
      out.sigma[i] = static_cast<float>(std::sqrt(var) / count);
    }
  });
  return out;
}

}  // namespace inspect3d::inspect::detail
