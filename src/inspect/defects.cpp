#include "inspect3d/inspect/defects.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "inspect3d/cloud/kdtree.hpp"
#include "inspect3d/core/error.hpp"
#include "surface_graph.hpp"

namespace inspect3d::inspect {
namespace {

void check_params(const DefectParams& p) {
  const ToleranceBand& t = p.tolerance;
  if (!std::isfinite(t.lower_mm) || !std::isfinite(t.upper_mm) || t.lower_mm >= t.upper_mm)
    throw input_error("DefectParams", "tolerance",
                      "needs finite lower < upper, got [" + std::to_string(t.lower_mm) + ", " +
                          std::to_string(t.upper_mm) + "]");
  auto nonneg = [](double v, const char* f) {
    if (!std::isfinite(v) || v < 0.0)
      throw input_error("DefectParams", f, "must be finite and >= 0, got " + std::to_string(v));
  };
  nonneg(p.min_area_mm2, "min_area_mm2");
  nonneg(p.point_k, "point_k");
  nonneg(p.link_radius_mm, "link_radius_mm");
  nonneg(p.gross_deviation_mm, "gross_deviation_mm");
  if (!(p.link_factor > 1.0) || !std::isfinite(p.link_factor))
    throw input_error("DefectParams", "link_factor", "must be > 1");
  if (!(p.peak_fit_radius_mm > 0.0) || !std::isfinite(p.peak_fit_radius_mm))
    throw input_error("DefectParams", "peak_fit_radius_mm", "must be > 0");
  if (p.connectivity != 4 && p.connectivity != 8)
    throw input_error("DefectParams", "connectivity",
                      "must be 4 or 8, got " + std::to_string(p.connectivity));
  if (p.smoothing_radius_px < 0 || p.smoothing_radius_px > 10)
    throw input_error("DefectParams", "smoothing_radius_px", "must be in [0, 10]");
}

void check_sizes(const PointCloud& scan, const DeviationResult& d) {
  const size_t n = scan.size();
  if (n == 0) throw input_error("scan", "positions", "empty");
  if (d.deviation.size() != n || d.sigma.size() != n)
    throw input_error("deviation", "deviation/sigma",
                      "has " + std::to_string(d.deviation.size()) + " values for " +
                          std::to_string(n) + " scan points");
  if (scan.organized() && static_cast<size_t>(scan.width) * scan.height != n)
    throw input_error("scan", "width x height", "does not match the point count");
  if (!scan.valid.empty() && scan.valid.size() != n)
    throw input_error("scan", "valid", "size differs from the positions");
}

// +1 above the band, -1 below, 0 a non-candidate (defects.hpp, tests (1) and (2)).
std::vector<signed char> candidates(const detail::LocalMean& lm, const DefectParams& p) {
  std::vector<signed char> c(lm.mean.size(), 0);
  for (size_t i = 0; i < c.size(); ++i) {
    const float m = lm.mean[i];
    if (!std::isfinite(m) || std::abs(m) < p.point_k * lm.sigma[i]) continue;
    if (m > p.tolerance.upper_mm) c[i] = 1;
    if (m < p.tolerance.lower_mm) c[i] = -1;
  }
  return c;
}

// Connected regions of same-sign candidates, walked from the lowest index (deterministic).
std::vector<std::vector<std::uint32_t>> regions(const detail::SurfaceGraph& g,
                                                const std::vector<signed char>& cand) {
  std::vector<std::vector<std::uint32_t>> out;
  std::vector<std::uint8_t> seen(cand.size(), 0);
  for (size_t s = 0; s < cand.size(); ++s) {
    if (cand[s] == 0 || seen[s]) continue;
    std::vector<std::uint32_t> region{static_cast<std::uint32_t>(s)};
    seen[s] = 1;
    for (size_t head = 0; head < region.size(); ++head) {
      const std::uint32_t i = region[head];
      for (std::uint32_t k = g.offsets[i]; k < g.offsets[i + 1]; ++k) {
        const std::uint32_t j = g.adjacency[k];
        if (seen[j] || cand[j] != cand[s]) continue;
        seen[j] = 1;
        region.push_back(j);
      }
    }
    std::sort(region.begin(), region.end());
    out.push_back(std::move(region));
  }
  return out;
}

// Where the region is most extreme: the largest (lower bound of the) mean deviation over a ball of
// `reach` mm (a few hundred points), not the largest local mean, whose noise (9 um in a 5 x 5
// window) would pick a point up to ~0.4 mm off the top of a smooth bump and add its +2..3 sigma
// selection bias.
std::uint32_t peak_point(const PointCloud& scan, const std::vector<std::uint32_t>& region,
                         const std::vector<float>& dev, const std::vector<float>& sig, double sign,
                         double reach) {
  std::vector<Eigen::Vector3f> pts(region.size());
  for (size_t k = 0; k < region.size(); ++k) pts[k] = scan.positions[region[k]];
  const cloud::KdTree tree(pts);
  // At most ~2000 probes (every stride-th point): enough to land within a probe spacing of the
  // top, which the quadratic fit then refines.
  const size_t stride = std::max<size_t>(1, region.size() / 2000);
  std::vector<cloud::Neighbor> ball;
  std::vector<std::pair<double, size_t>> probes;  // (score, ball size) per probe
  size_t fullest = 0;
  for (size_t k = 0; k < region.size(); k += stride) {
    tree.radius(pts[k], static_cast<float>(reach), ball);
    double sum = 0.0, var = 0.0;
    for (const auto& b : ball) {
      sum += dev[region[b.index]];
      var += static_cast<double>(sig[region[b.index]]) * sig[region[b.index]];
    }
    // Lower 2-sigma bound of the ball mean, so noisy (dark) pixels do not win by their noise.
    const double n = static_cast<double>(std::max<size_t>(1, ball.size()));
    probes.emplace_back(sign * sum / n - 2.0 * std::sqrt(var) / n, ball.size());
    fullest = std::max(fullest, ball.size());
  }
  // Only balls at least half as full as the fullest: the region's fringe and the corners of a
  // plateau hold few points, and the fit around them would extrapolate.
  double best = -std::numeric_limits<double>::infinity();
  std::uint32_t top = region.front();
  for (size_t p = 0; p < probes.size(); ++p) {
    if (2 * probes[p].second < fullest || probes[p].first <= best) continue;
    best = probes[p].first;
    top = region[p * stride];
  }
  return top;
}

// Is the fitted d = b0 + b1 u + b2 v + b3 u^2 + b4 uv + b5 v^2 curved the region's way? 3 sigma
// of the Hessian's trace. A plateau (pasted paper) is not, and a noisy fit there invents tops.
bool significantly_curved(const Eigen::Matrix<double, 6, 1>& b,
                          const Eigen::Matrix<double, 6, 6>& cov, double sign) {
  const double trace = 2 * (b(3) + b(5));
  const double trace_sd = 2 * std::sqrt(std::max(0.0, cov(3, 3) + cov(5, 5) + 2 * cov(3, 5)));
  return sign * trace < -3 * trace_sd;
}

// The top of the curved fit, used when the data surround the centre (not a half disc at a
// patch's edge, which would extrapolate) and it lies within radius / 2; else the centre (0, 0),
// itself the best ball mean.
Eigen::Vector2d stationary_point(const Eigen::Matrix<double, 6, 1>& b, double support_offset,
                                 double radius) {
  Eigen::Matrix2d hess;
  hess << 2 * b(3), b(4), b(4), 2 * b(5);
  if (hess.determinant() <= 0 || support_offset > 0.25 * radius) return Eigen::Vector2d::Zero();
  const Eigen::Vector2d s = -hess.inverse() * Eigen::Vector2d(b(1), b(2));
  return s.norm() <= 0.5 * radius ? s : Eigen::Vector2d::Zero();
}

// Weighted least squares of d = a + b u + c v + d u^2 + e uv + f v^2 around the region's extreme
// local mean; the extreme of that surface (or its value at the centre when the surface has no
// extreme of the region's sign nearby, e.g. a flat plateau) with its 1-sigma g^T C g.
Estimate fit_peak(const PointCloud& scan, const std::vector<std::uint32_t>& region,
                  const std::vector<float>& dev, const std::vector<float>& sig,
                  const detail::LocalMean& lm, double sign, double radius) {
  const std::uint32_t top = peak_point(scan, region, dev, sig, sign, 0.5 * radius);
  const Eigen::Vector3d c = scan.positions[top].cast<double>();
  std::vector<std::uint32_t> near;
  for (std::uint32_t i : region)
    if ((scan.positions[i].cast<double>() - c).norm() <= radius) near.push_back(i);
  if (near.size() < 12) return {lm.mean[top], lm.sigma[top]};
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::uint32_t i : near) {
    const Eigen::Vector3d q = scan.positions[i].cast<double>() - c;
    cov += q * q.transpose();
    mean += q / static_cast<double>(near.size());
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d eu = es.eigenvectors().col(2), ev = es.eigenvectors().col(1);
  const double support_offset = Eigen::Vector2d(mean.dot(eu), mean.dot(ev)).norm();
  auto row = [](double u, double v) {
    Eigen::Matrix<double, 6, 1> g;
    g << 1.0, u, v, u * u, u * v, v * v;
    return g;
  };
  Eigen::Matrix<double, 6, 6> normal = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
  for (std::uint32_t i : near) {
    const Eigen::Vector3d q = scan.positions[i].cast<double>() - c;
    const Eigen::Matrix<double, 6, 1> g = row(q.dot(eu), q.dot(ev));
    const double w = 1.0 / std::max(1e-12, static_cast<double>(sig[i]) * sig[i]);
    normal += w * g * g.transpose();
    rhs += w * dev[i] * g;
  }
  const Eigen::Matrix<double, 6, 6> cinv = normal.inverse();
  if (!cinv.allFinite()) return {lm.mean[top], lm.sigma[top]};
  const Eigen::Matrix<double, 6, 1> b = cinv * rhs;
  const Eigen::Vector2d at = significantly_curved(b, cinv, sign)
                                 ? stationary_point(b, support_offset, radius)
                                 : Eigen::Vector2d::Zero();
  const Eigen::Matrix<double, 6, 1> g = row(at.x(), at.y());
  return {g.dot(b), std::sqrt(std::max(0.0, g.dot(cinv * g)))};
}

Defect describe(const PointCloud& scan, std::vector<std::uint32_t> region,
                const std::vector<float>& area, const std::vector<float>& dev,
                const std::vector<float>& sig, const detail::LocalMean& lm, double sign,
                const DefectParams& p) {
  Defect d;
  double a_sum = 0.0, ad_sum = 0.0, a2v_sum = 0.0;
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
  for (std::uint32_t i : region) {
    const double a = area[i];
    const Eigen::Vector3d x = scan.origin + scan.positions[i].cast<double>();
    a_sum += a;
    ad_sum += a * dev[i];
    a2v_sum += a * a * static_cast<double>(sig[i]) * sig[i];
    weighted += a * x;
    d.bounds.extend(x);
  }
  d.area_mm2 = a_sum;
  d.centroid = weighted / a_sum;
  d.mean_deviation = {ad_sum / a_sum, std::sqrt(a2v_sum) / a_sum};
  d.volume_mm3 = {ad_sum, std::sqrt(a2v_sum)};
  d.peak_deviation = fit_peak(scan, region, dev, sig, lm, sign, p.peak_fit_radius_mm);
  const bool gross = std::abs(d.peak_deviation.value) > p.gross_deviation_mm;
  if (sign > 0) d.kind = gross ? DefectKind::ExtraMaterial : DefectKind::Bump;
  if (sign < 0) d.kind = gross ? DefectKind::MissingMaterial : DefectKind::Dent;
  d.point_count = region.size();
  d.points = std::move(region);
  return d;
}

}  // namespace

const char* to_string(DefectKind k) {
  switch (k) {
    case DefectKind::Bump:
      return "bump";
    case DefectKind::Dent:
      return "dent";
    case DefectKind::ExtraMaterial:
      return "extra_material";
    case DefectKind::MissingMaterial:
      return "missing_material";
  }
  return "unknown";
}

std::vector<float> point_areas(const PointCloud& scan, const DefectParams& params) {
  check_params(params);
  return detail::build_surface_graph(scan, params).area_mm2;
}

DefectResult find_defects(const PointCloud& scan, const DeviationResult& deviation,
                          const DefectParams& params) {
  std::vector<float> areas;
  return detail::find_defects_and_areas(scan, deviation, params, areas);
}

DefectResult detail::find_defects_and_areas(const PointCloud& scan,
                                            const DeviationResult& deviation,
                                            const DefectParams& params, std::vector<float>& areas) {
  check_params(params);
  check_sizes(scan, deviation);
  detail::SurfaceGraph graph = detail::build_surface_graph(scan, params);
  const detail::LocalMean lm =
      detail::local_mean(scan, graph, deviation.deviation, deviation.sigma, params);
  const std::vector<signed char> cand = candidates(lm, params);
  DefectResult r;
  for (size_t i = 0; i < cand.size(); ++i) {
    r.candidate_points += cand[i] != 0 ? 1 : 0;
    if (std::isfinite(deviation.deviation[i])) r.inspected_area_mm2 += graph.area_mm2[i];
  }
  for (auto& region : regions(graph, cand)) {
    double area = 0.0;
    for (std::uint32_t i : region) area += graph.area_mm2[i];
    if (area < params.min_area_mm2) {
      ++r.rejected_regions;
      continue;
    }
    const double sign = cand[region.front()];
    r.defects.push_back(describe(scan, std::move(region), graph.area_mm2, deviation.deviation,
                                 deviation.sigma, lm, sign, params));
  }
  std::stable_sort(r.defects.begin(), r.defects.end(),
                   [](const Defect& a, const Defect& b) { return a.area_mm2 > b.area_mm2; });
  for (size_t k = 0; k < r.defects.size(); ++k) r.defects[k].id = static_cast<int>(k) + 1;
  areas = std::move(graph.area_mm2);
  return r;
}

}  // namespace inspect3d::inspect
