// Fiducial detection: Hough candidates, radial edge profiles, two-conic centres
// (fiducial_detect.hpp).
#include "inspect3d/thermo/fiducial_detect.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/format.hpp"

namespace inspect3d::thermo {
namespace {

/// Bilinear sample, clamped to the image.
double sample(const ImageF& im, double x, double y) {
  x = std::clamp(x, 0.0, im.width - 1.0);
  y = std::clamp(y, 0.0, im.height - 1.0);
  const int x0 = std::min(static_cast<int>(x), im.width - 2 < 0 ? 0 : im.width - 2);
  const int y0 = std::min(static_cast<int>(y), im.height - 2 < 0 ? 0 : im.height - 2);
  const int x1 = std::min(x0 + 1, im.width - 1), y1 = std::min(y0 + 1, im.height - 1);
  const double ax = x - x0, ay = y - y0;
  return (1 - ay) * ((1 - ax) * im(x0, y0) + ax * im(x1, y0)) +
         ay * ((1 - ax) * im(x0, y1) + ax * im(x1, y1));
}

struct RayEdges {
  double r[4];  ///< rising, falling (inner ring), rising, falling (outer ring), px from centre
};

/// Extrema of the profile derivative above `slope`, at sub-pixel radius (parabola through the
/// three samples around each), with their sign; then the first +, -, +, - sequence outward.
std::optional<RayEdges> ray_edges(const ImageF& im, const Eigen::Vector2d& c, double angle,
                                  double r_min, double r_max, double slope) {
  constexpr double kStep = 0.25;  // px between profile samples
  const Eigen::Vector2d dir(std::cos(angle), std::sin(angle));
  const int n = static_cast<int>((r_max - r_min) / kStep) + 1;
  if (n < 8) return std::nullopt;
  std::vector<double> prof(n), der(n, 0.0);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d p = c + (r_min + i * kStep) * dir;
    prof[i] = sample(im, p.x(), p.y());
  }
  for (int i = 2; i + 2 < n; ++i) der[i] = (prof[i + 2] - prof[i - 2]) / (4 * kStep);
  RayEdges e{};
  int found = 0;
  for (int i = 3; i + 3 < n && found < 4; ++i) {
    const double want = found % 2 == 0 ? 1.0 : -1.0;  // rising into a ring, falling out of it
    const double d = want * der[i];
    if (d < slope || d < want * der[i - 1] || d < want * der[i + 1]) continue;
    const double a = want * der[i - 1], b = want * der[i + 1];
    const double den = a - 2 * d + b;
    const double off = den < 0.0 ? std::clamp(0.5 * (a - b) / den, -0.5, 0.5) : 0.0;
    e.r[found++] = r_min + (i + off) * kStep;
  }
  if (found < 4) return std::nullopt;
  return e;
}

/// The profiles' ring centre-line points, and whether their radii are those of a fiducial.
bool ring_points(const ImageF& im, const Eigen::Vector2d& c, const FiducialDetectParams& p,
                 std::vector<Eigen::Vector2d>& inner, std::vector<Eigen::Vector2d>& outer) {
  const FiducialGeometry& g = p.geometry;
  const double r_min = 0.4 * (g.inner_radius_mm - 0.5 * g.ring_width_mm) * p.min_px_per_mm;
  const double r_max = (g.outer_radius_mm + g.ring_width_mm) * p.max_px_per_mm;
  const double ratio = g.outer_radius_mm / g.inner_radius_mm;
  for (int k = 0; k < p.rays; ++k) {
    const double angle = 2.0 * std::numbers::pi * k / p.rays;
    const auto e = ray_edges(im, c, angle, r_min, r_max, p.min_edge_slope);
    if (!e) continue;
    const double ri = 0.5 * (e->r[0] + e->r[1]), ro = 0.5 * (e->r[2] + e->r[3]);
    // Radii ratio within 25 % of the rings' (an oblique view squeezes both alike), widths of
    // 0.3 .. 3 ring widths at the scale the outer ring gives.
    const double scale = ro / g.outer_radius_mm;
    const double wi = (e->r[1] - e->r[0]) / scale, wo = (e->r[3] - e->r[2]) / scale;
    if (std::abs(ro / ri / ratio - 1.0) > 0.25) continue;
    if (wi < 0.3 * g.ring_width_mm || wi > 3 * g.ring_width_mm || wo < 0.3 * g.ring_width_mm ||
        wo > 3 * g.ring_width_mm)
      continue;
    const Eigen::Vector2d dir(std::cos(angle), std::sin(angle));
    inner.push_back(c + ri * dir);
    outer.push_back(c + ro * dir);
  }
  return static_cast<double>(inner.size()) >= p.min_ray_fraction * p.rays;
}

double mean_radius(const Eigen::Matrix3d& c) {
  // Semi-axes a, b of the ellipse: sqrt(a b) = sqrt(-det C / det(C2x2)^(3/2)) (area / pi).
  const double d2 = c(0, 0) * c(1, 1) - c(0, 1) * c(0, 1);
  return std::sqrt(std::sqrt(std::pow(-c.determinant(), 2) / std::pow(d2, 3)));
}

/// Coarse centre: a few rounds of the bright-weighted centroid in a disc around c (the rings are
/// symmetric about their centre; a Hough centre can be off by up to the inner radius, too far
/// for the profiles, when a stronger spurious peak nearby suppressed the true one).
Eigen::Vector2d recentre(const ImageF& im, Eigen::Vector2d c, double radius) {
  for (int it = 0; it < 4; ++it) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double sw = 0.0;
    const int x0 = std::max(0, static_cast<int>(c.x() - radius));
    const int x1 = std::min(im.width - 1, static_cast<int>(c.x() + radius) + 1);
    const int y0 = std::max(0, static_cast<int>(c.y() - radius));
    const int y1 = std::min(im.height - 1, static_cast<int>(c.y() + radius) + 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        if ((Eigen::Vector2d(x, y) - c).squaredNorm() > radius * radius) continue;
        const double w = std::max(0.0, im(x, y) - 0.3);
        sum += w * Eigen::Vector2d(x, y), sw += w;
      }
    if (!(sw > 0.0)) break;
    c = sum / sw;
  }
  return c;
}

/// Distance from c (inside the conic) to the conic along d.
double ray_to_conic(const Eigen::Matrix3d& conic, const Eigen::Vector2d& c,
                    const Eigen::Vector2d& d) {
  const Eigen::Vector3d x(c.x(), c.y(), 1.0), v(d.x(), d.y(), 0.0);
  const double a = v.dot(conic * v), b = v.dot(conic * x), k = x.dot(conic * x);
  const double disc = b * b - a * k;
  return disc >= 0.0 && a != 0.0 ? (-b + (a > 0 ? 1 : -1) * std::sqrt(disc)) / a : NAN;
}

/// Mean value on the two ring conics minus the mean midway between them, over `rays` directions.
double ring_contrast(const ImageF& im, const DetectedFiducial& f, int rays) {
  double on = 0.0, gap = 0.0;
  int n = 0;
  for (int k = 0; k < rays; ++k) {
    const double angle = 2.0 * std::numbers::pi * k / rays;
    const Eigen::Vector2d d(std::cos(angle), std::sin(angle));
    const double ti = ray_to_conic(f.inner_conic, f.centre_px, d);
    const double to = ray_to_conic(f.outer_conic, f.centre_px, d);
    if (!(ti > 0.0 && to > ti)) continue;
    const Eigen::Vector2d pi = f.centre_px + ti * d, po = f.centre_px + to * d;
    const Eigen::Vector2d pg = f.centre_px + 0.5 * (ti + to) * d;
    on += 0.5 * (sample(im, pi.x(), pi.y()) + sample(im, po.x(), po.y()));
    gap += sample(im, pg.x(), pg.y());
    ++n;
  }
  return n > rays / 2 ? (on - gap) / n : 0.0;
}

void check_params(const FiducialDetectParams& p, const std::string& where) {
  const FiducialGeometry& g = p.geometry;
  if (!(g.ring_width_mm > 0.0 && g.inner_radius_mm > g.ring_width_mm &&
        g.outer_radius_mm > g.inner_radius_mm + g.ring_width_mm))
    throw input_error(where, "geometry", "need 0 < ring width < inner radius < outer - width");
  if (!(p.min_px_per_mm > 0.0 && p.max_px_per_mm >= p.min_px_per_mm))
    throw input_error(where, "min/max_px_per_mm", "need 0 < min <= max");
  if (p.rays < 8 || p.rays > 3600) throw input_error(where, "rays", "need 8 .. 3600");
}

}  // namespace

ImageF ring_top_hat(const ImageF& image, bool rings_dark, int diameter_px) {
  const int d = std::max(3, diameter_px | 1);
  cv::Mat in(image.height, image.width, CV_32F, const_cast<float*>(image.pixels.data()));
  const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(d, d));
  ImageF out(image.width, image.height);
  cv::Mat o(out.height, out.width, CV_32F, out.pixels.data());
  cv::morphologyEx(in, o, rings_dark ? cv::MORPH_BLACKHAT : cv::MORPH_TOPHAT, disc, {-1, -1}, 1,
                   cv::BORDER_REPLICATE);
  return out;
}

std::vector<CircleCandidate> hough_circles(const ImageF& enhanced, const FiducialDetectParams& p) {
  cv::Mat f(enhanced.height, enhanced.width, CV_32F, const_cast<float*>(enhanced.pixels.data()));
  cv::Mat u8;
  f.convertTo(u8, CV_8U, 255.0, 0.0);
  const FiducialGeometry& g = p.geometry;
  const int r_lo =
      std::max(1, static_cast<int>((g.inner_radius_mm - g.ring_width_mm) * p.min_px_per_mm));
  const int r_hi =
      static_cast<int>(std::ceil((g.outer_radius_mm + g.ring_width_mm) * p.max_px_per_mm));
  const double votes =
      std::max(8.0, p.hough_votes * 2.0 * std::numbers::pi * g.outer_radius_mm * p.min_px_per_mm);
  std::vector<cv::Vec3f> circles;
  // Centres closer than the inner ring belong to the same fiducial (its four edge circles).
  cv::HoughCircles(u8, circles, cv::HOUGH_GRADIENT, 2.0, g.inner_radius_mm * p.min_px_per_mm,
                   p.edge_threshold * 255.0 * 8.0, votes, r_lo, r_hi);
  std::vector<CircleCandidate> out;
  for (const cv::Vec3f& c : circles) out.push_back({{c[0], c[1]}, c[2]});
  return out;
}

std::optional<DetectedFiducial> refine_fiducial(const ImageF& im, const CircleCandidate& cand,
                                                const FiducialDetectParams& p, std::string& why) {
  const FiducialGeometry& g = p.geometry;
  Eigen::Vector2d c =
      recentre(im, cand.centre_px, 1.2 * (g.outer_radius_mm + g.ring_width_mm) * p.max_px_per_mm);
  DetectedFiducial f;
  for (int it = 0; it <= p.refinements; ++it) {
    std::vector<Eigen::Vector2d> inner, outer;
    if (!ring_points(im, c, p, inner, outer)) {
      why = "only " + std::to_string(inner.size()) + " of " + std::to_string(p.rays) +
            " profiles cross two rings";
      return std::nullopt;
    }
    double rms_i = 0.0, rms_o = 0.0;
    const auto ci = fit_ellipse_conic(inner, &rms_i), co = fit_ellipse_conic(outer, &rms_o);
    if (!ci || !co) {
      why = "ring points do not fit an ellipse";
      return std::nullopt;
    }
    f.inner_conic = *ci, f.outer_conic = *co;
    f.fit_rms_px = std::max(rms_i, rms_o);
    f.rays_used = static_cast<int>(inner.size());
    f.ellipse_centre_px = 0.5 * (conic_centre(*ci) + conic_centre(*co));
    f.inner_radius_px = mean_radius(*ci);
    f.outer_radius_px = mean_radius(*co);
    const auto pole = concentric_centre(*ci, *co);
    // The pole lies within a fraction of a pixel of the ellipse centres (their offset grows as
    // r^2 / distance): farther means the conics are not those of concentric circles.
    const bool pole_ok = pole && (*pole - f.ellipse_centre_px).norm() < 0.1 * f.inner_radius_px;
    f.centre_px = pole_ok ? *pole : f.ellipse_centre_px;
    c = f.centre_px;
  }
  if (f.fit_rms_px > p.max_fit_rms_px) {
    why = "ring conic rms " + format_number(f.fit_rms_px, 3) + " px";
    return std::nullopt;
  }
  f.ring_contrast = ring_contrast(im, f, p.rays);
  if (f.ring_contrast < p.min_ring_contrast) {
    why = "ring contrast " + std::to_string(f.ring_contrast);
    return std::nullopt;
  }
  return f;
}

FiducialDetection detect_fiducials(const ImageF& image, const FiducialDetectParams& p,
                                   const std::string& where) {
  check_finite_image(image, where);
  check_params(p, where);
  FiducialDetection d;
  StretchParams st = p.stretch;
  ImageF base = image;
  if (p.top_hat) {
    const double d_px = 2.0 * p.geometry.ring_width_mm * p.max_px_per_mm;
    base = ring_top_hat(image, p.rings_dark, static_cast<int>(std::ceil(d_px)));
  } else {
    st.invert = p.rings_dark != st.invert;
  }
  d.enhanced = perona_malik(stretch_contrast(base, st, where), p.diffusion, where);
  d.edges = canny_edges(
      d.enhanced, {0.5 * p.edge_threshold, p.edge_threshold, 3, /*l2_gradient=*/false}, where);
  d.candidates = hough_circles(d.enhanced, p);
  for (const CircleCandidate& c : d.candidates) {
    std::string why;
    auto f = refine_fiducial(d.enhanced, c, p, why);
    if (!f) {
      d.rejected.push_back(why);
      continue;
    }
    // Two candidates refined onto the same fiducial: keep the better fit.
    bool duplicate = false;
    for (DetectedFiducial& o : d.fiducials)
      if ((o.centre_px - f->centre_px).norm() < 0.5 * f->inner_radius_px) {
        duplicate = true;
        if (f->fit_rms_px < o.fit_rms_px) o = *f;
      }
    if (!duplicate) d.fiducials.push_back(*f);
  }
  std::sort(d.fiducials.begin(), d.fiducials.end(), [](const auto& a, const auto& b) {
    return a.centre_px.x() != b.centre_px.x() ? a.centre_px.x() < b.centre_px.x()
                                              : a.centre_px.y() < b.centre_px.y();
  });
  return d;
}

}  // namespace inspect3d::thermo
