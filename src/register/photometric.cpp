// Photometric refinement of a view-to-view pose (photometric.hpp).
#include "inspect3d/register/photometric.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "inspect3d/core/format.hpp"
#include "register/icp_internal.hpp"

namespace inspect3d::reg {
namespace {

using Row6 = Eigen::Matrix<double, 1, 6>;
constexpr size_t kBlock = 2048;  // fixed blocks: sums do not depend on the thread count

struct SourceSample {
  Eigen::Vector3d p;  ///< world mm (source frame)
  double texture;     ///< normalized texture at the point's own pixel
};

// One source point's rows at the current pose; a term is absent when its weight is 0.
struct Rows {
  Row6 geometric = Row6::Zero(), photometric = Row6::Zero();
  double e_geometric = 0.0, e_photometric = 0.0;
  bool has_geometric = false, has_photometric = false;
};

struct TargetView {
  const PointCloud& cloud;
  const PosedDevice& camera;
  const NormalizedTexture& texture;
  const Eigen::Matrix3d R_cam;
  const Eigen::Vector3d t_cam;
  const Eigen::Vector3d camera_centre;
};

std::vector<SourceSample> source_samples(const PointCloud& c, const NormalizedTexture& t,
                                         size_t max_points) {
  std::vector<size_t> usable;
  for (size_t i = 0; i < c.size(); ++i)
    if (t.ok[i]) usable.push_back(i);
  const size_t stride =
      max_points == 0 ? 1 : std::max<size_t>(1, (usable.size() + max_points - 1) / max_points);
  std::vector<SourceSample> out;
  for (size_t k = 0; k < usable.size(); k += stride) {
    const size_t i = usable[k];
    out.push_back({c.origin + c.positions[i].cast<double>(), t.value[i]});
  }
  return out;
}

std::optional<Eigen::Vector3d> grid_point(const PointCloud& c, int x, int y) {
  if (x < 0 || y < 0 || x >= c.width || y >= c.height) return std::nullopt;
  const size_t i = static_cast<size_t>(y) * c.width + x;
  if (!c.is_valid(i) || !c.positions[i].allFinite()) return std::nullopt;
  return c.origin + c.positions[i].cast<double>();
}

// The target's normal at pixel (x, y): its own when it has normals, else from the grid
// neighbours `s` pixels either side, oriented towards the camera.
std::optional<Eigen::Vector3d> target_normal(const TargetView& t, int x, int y, int s) {
  const PointCloud& c = t.cloud;
  if (c.has_normals()) {
    const Eigen::Vector3d n = c.normals[static_cast<size_t>(y) * c.width + x].cast<double>();
    if (n.allFinite()) return n;
    return std::nullopt;
  }
  const auto l = grid_point(c, x - s, y), r = grid_point(c, x + s, y);
  const auto u = grid_point(c, x, y - s), d = grid_point(c, x, y + s);
  if (!l || !r || !u || !d) return std::nullopt;
  Eigen::Vector3d n = (*r - *l).cross(*d - *u);
  if (!(n.norm() > 0.0)) return std::nullopt;
  n.normalize();
  const auto q = grid_point(c, x, y);
  return n.dot(t.camera_centre - *q) < 0.0 ? Eigen::Vector3d(-n) : n;
}

// d(pixel)/d(point in camera) of the pinhole part; distortion is left out of the Jacobian only
// (the residual itself is exact), which slows Gauss-Newton a little but not its fixed point.
Eigen::Matrix<double, 2, 3> projection_jacobian(const PinholeModel& m, const Eigen::Vector3d& x) {
  const double iz = 1.0 / x.z(), fx = m.K(0, 0), fy = m.K(1, 1), s = m.K(0, 1);
  Eigen::Matrix<double, 2, 3> J;
  J << fx * iz, s * iz, -(fx * x.x() + s * x.y()) * iz * iz, 0.0, fy * iz, -fy * x.y() * iz * iz;
  return J;
}

Rows rows_for(const SourceSample& s, const Eigen::Isometry3d& T, const Eigen::Vector3d& centre,
              const TargetView& t, const PhotometricParams& p) {
  Rows r;
  const Eigen::Vector3d y = T * s.p;
  const Eigen::Vector3d xc = t.R_cam * y + t.t_cam;
  const std::optional<Eigen::Vector2d> uv = t.camera.model.project(xc);
  if (!uv) return r;
  const int ix = static_cast<int>(std::lround(uv->x())),
            iy = static_cast<int>(std::lround(uv->y()));
  const auto q = grid_point(t.cloud, ix, iy);
  if (!q) return r;
  const auto n = target_normal(t, ix, iy, p.normal_stencil_px);
  if (!n) return r;
  const double e_g = n->dot(y - *q);
  if (std::abs(e_g) > p.depth_gate_mm) return r;  // occluded here, or another surface
  const Eigen::Vector3d yc = y - centre;
  Eigen::Matrix<double, 3, 6> dy;  // d(w x yc + v)/d(w, v)
  dy << -skew(yc), Eigen::Matrix3d::Identity();
  r.geometric = n->transpose() * dy;
  r.e_geometric = e_g;
  r.has_geometric = true;
  const auto sample = t.texture.bilinear(uv->x(), uv->y());
  if (!sample) return r;
  const Eigen::RowVector2d g(sample->gx, sample->gy);
  r.photometric = g * projection_jacobian(t.camera.model, xc) * t.R_cam * dy;
  r.e_photometric = sample->value - s.texture;
  r.has_photometric = true;
  return r;
}

std::vector<Rows> all_rows(const std::vector<SourceSample>& samples, const Eigen::Isometry3d& T,
                           const Eigen::Vector3d& centre, const TargetView& t,
                           const PhotometricParams& p) {
  std::vector<Rows> rows(samples.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, samples.size(), kBlock), [&](const auto& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) rows[i] = rows_for(samples[i], T, centre, t, p);
  });
  return rows;
}

// 1.4826 x the median absolute photometric residual: the normalized texture's noise, robust to
// the pixels whose shading or occlusion changed.
double robust_sigma(const std::vector<Rows>& rows) {
  std::vector<double> a;
  for (const Rows& r : rows)
    if (r.has_photometric) a.push_back(std::abs(r.e_photometric));
  if (a.empty()) return 0.0;
  auto mid = a.begin() + static_cast<std::ptrdiff_t>(a.size() / 2);
  std::nth_element(a.begin(), mid, a.end());
  return std::max(1.4826 * *mid, 1e-6);
}

double huber(double e, double k) { return std::abs(e) <= k ? 1.0 : k / std::abs(e); }

struct Normal6 {
  Matrix6d H = Matrix6d::Zero();
  Vector6d b = Vector6d::Zero();
  size_t photometric = 0, geometric = 0;
  double sum_e_g_sq = 0.0;
};

// Both terms, each weighted by 1/sigma^2 and a Huber kernel at 1.345 sigma (95 % efficiency);
// the photometric one also by 1 / pixels_per_observation (PhotometricParams).
Normal6 normal_equations(const std::vector<Rows>& rows, double sigma_p, double sigma_g,
                         double pixels_per_observation) {
  const double share = 1.0 / std::max(pixels_per_observation, 1.0);
  Normal6 ne;
  for (const Rows& r : rows) {
    if (r.has_geometric) {
      const double w = huber(r.e_geometric, 1.345 * sigma_g) / (sigma_g * sigma_g);
      ne.H.noalias() += w * r.geometric.transpose() * r.geometric;
      ne.b.noalias() += w * r.e_geometric * r.geometric.transpose();
      ne.sum_e_g_sq += r.e_geometric * r.e_geometric;
      ++ne.geometric;
    }
    if (r.has_photometric) {
      const double w = share * huber(r.e_photometric, 1.345 * sigma_p) / (sigma_p * sigma_p);
      ne.H.noalias() += w * r.photometric.transpose() * r.photometric;
      ne.b.noalias() += w * r.e_photometric * r.photometric.transpose();
      ++ne.photometric;
    }
  }
  return ne;
}

// x -> R(w) (x - c) + c + v: the left-multiplied increment about the centre.
Eigen::Isometry3d increment_about(const Vector6d& d, const Eigen::Vector3d& c) {
  return Eigen::Translation3d(c) * increment(d) * Eigen::Translation3d(-c);
}

std::string why_not_usable(const View& source, const View& target) {
  if (!source.has_texture() || !target.has_texture())
    return "the views are not both organized with a texture";
  if (!target.camera) return "the target view has no camera to project into";
  if (target.camera->model.width != target.cloud.width ||
      target.camera->model.height != target.cloud.height)
    return "the target camera's image size differs from its grid";
  return {};
}

void finish(PhotometricResult& out, const Eigen::Isometry3d& init, const PhotometricParams& p) {
  const Eigen::Isometry3d D = out.target_from_source * init.inverse();
  const Eigen::Vector3d& c = out.information_centre;
  out.change_rad = Eigen::AngleAxisd(D.linear()).angle();
  out.change_mm = (D * c - c).norm();
  if (!out.converged) {
    out.reason = "did not converge in " + std::to_string(out.iterations) + " iterations";
  } else if (out.photometric_pairs < p.min_pairs) {
    out.reason = std::to_string(out.photometric_pairs) + " textured pixels in common (need " +
                 std::to_string(p.min_pairs) + ")";
  } else if (out.photometric_sigma > p.max_photometric_sigma) {
    out.reason = "the two textures differ (normalized residual sigma " +
                 format_number(out.photometric_sigma, 3) + ", at most " +
                 format_number(p.max_photometric_sigma, 3) + "): not the same print";
  } else if (out.change_rad > p.max_change_rad || out.change_mm > p.max_change_mm) {
    out.reason = "the texture moved the pose by " + format_number(out.change_rad * 180.0 / M_PI) +
                 " deg / " + format_number(out.change_mm) + " mm, more than the surface allows";
  } else {
    out.applied = true;
    return;
  }
  out.target_from_source = init;
}

}  // namespace

PhotometricResult refine_photometric(const View& source, const View& target,
                                     const Eigen::Isometry3d& init, const PhotometricParams& p,
                                     const Eigen::Vector3d& information_centre) {
  PhotometricResult out;
  out.target_from_source = init;
  out.reason = why_not_usable(source, target);
  if (!out.reason.empty()) return out;
  const auto ns = normalize_texture(source.cloud, p.window_radius_px, p.contrast_floor);
  const auto nt = normalize_texture(target.cloud, p.window_radius_px, p.contrast_floor);
  const std::vector<SourceSample> samples = source_samples(source.cloud, ns, p.max_points);
  if (samples.size() < p.min_pairs) {
    out.reason = "too few textured source pixels (" + std::to_string(samples.size()) + ")";
    return out;
  }
  const PosedDevice& cam = *target.camera;
  const TargetView t{
      target.cloud,         cam, nt, cam.dev_from_world.linear(), cam.dev_from_world.translation(),
      cam.centre_in_world()};
  Eigen::Vector3d c = information_centre;
  if (!c.allFinite()) {
    c.setZero();
    for (const SourceSample& s : samples) c += init * s.p;
    c /= static_cast<double>(samples.size());
  }
  out.information_centre = c;
  Eigen::Isometry3d T = init;
  Normal6 ne;
  for (out.iterations = 0; out.iterations < p.max_iterations;) {
    const std::vector<Rows> rows = all_rows(samples, T, c, t, p);
    out.photometric_sigma = robust_sigma(rows);
    ne = normal_equations(rows, out.photometric_sigma, p.depth_sigma_mm, p.pixels_per_observation);
    if (ne.photometric < 6 || ne.geometric < 6) break;
    const Vector6d d = -ne.H.ldlt().solve(ne.b);
    if (!d.allFinite()) break;
    T = increment_about(d, c) * T;
    ++out.iterations;
    if (d.head<3>().norm() < p.rotation_tolerance_rad &&
        d.tail<3>().norm() < p.translation_tolerance_mm) {
      out.converged = true;
      break;
    }
  }
  out.target_from_source = T;
  out.information = ne.H;
  out.photometric_pairs = ne.photometric;
  out.geometric_pairs = ne.geometric;
  out.geometric_rms_mm =
      ne.geometric ? std::sqrt(ne.sum_e_g_sq / static_cast<double>(ne.geometric)) : 0.0;
  finish(out, init, p);
  return out;
}

}  // namespace inspect3d::reg
