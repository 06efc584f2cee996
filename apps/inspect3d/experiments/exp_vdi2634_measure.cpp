// vdi2634: rendering an artefact with the true rig, reconstructing it with a rig under test
// (sl::reconstruct: camera-projector triangulation, or binocular phase matching with the
// projector uncalibrated), and the VDI/VDE 2634 Part 2 figures (exp_vdi2634.hpp).
#include <algorithm>
#include <cmath>

#include "exp_vdi2634.hpp"
#include "inspect3d/core/capture.hpp"
#include "inspect3d/sl/reconstruct.hpp"

namespace inspect3d::cli::vdi {

namespace {

// VDI/VDE 2634-2 (2012) lets up to 0.3 % of the measured points be discarded
// before the form and flatness figures are evaluated. Discarded: those of largest |residual|.
constexpr double kDiscardFraction = 0.003;

std::vector<Eigen::Vector3d> without_largest(const std::vector<Eigen::Vector3d>& pts,
                                             const std::vector<double>& residuals) {
  std::vector<size_t> order(pts.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return std::abs(residuals[a]) < std::abs(residuals[b]); });
  const auto keep =
      static_cast<size_t>(std::ceil(static_cast<double>(pts.size()) * (1.0 - kDiscardFraction)));
  std::vector<Eigen::Vector3d> out;
  out.reserve(keep);
  for (size_t k = 0; k < keep && k < order.size(); ++k) out.push_back(pts[order[k]]);
  return out;
}

double range_um(const std::vector<double>& r) {
  if (r.empty()) return std::nan("");
  const auto [lo, hi] = std::minmax_element(r.begin(), r.end());
  return (*hi - *lo) * 1e3;
}

std::vector<double> sphere_residuals(const std::vector<Eigen::Vector3d>& pts,
                                     const exp::SphereFit& f) {
  std::vector<double> r(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) r[i] = (pts[i] - f.centre).norm() - f.radius_mm;
  return r;
}

std::vector<double> plane_residuals(const std::vector<Eigen::Vector3d>& pts,
                                    const exp::PlaneFit& f) {
  std::vector<double> r(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) r[i] = f.signed_distance(pts[i]);
  return r;
}

}  // namespace

Rendered render(const sim::Scene& scene, const Rig& truth, const SequenceSpec& sequence,
                const sim::RenderSettings& render) {
  const sim::RenderResult rr = sim::render_capture(scene, truth, make_frames(sequence), render);
  Rendered out;
  for (const sim::CameraRender& cam : rr.cameras) {
    out.frames.push_back(to_float_frames(cam.frames));
    out.bits.push_back(cam.bits);
  }
  return out;
}

std::vector<Eigen::Vector3d> reconstruct(Rendered& r, const Rig& rig, const SequenceSpec& sequence,
                                         bool binocular) {
  Capture cap;
  CaptureManifest& m = cap.manifest;
  m.rig = rig;
  m.rig.projector.calibrated = !binocular;  // binocular: the projector only labels the surface
  m.sequence = sequence;
  m.frames = make_frames(sequence);
  for (size_t c = 0; c < rig.cameras.size(); ++c) {
    CameraFrames cf;
    cf.camera = rig.cameras[c].name;
    cf.bit_depth = r.bits[c];
    cf.files.resize(m.frames.size());
    m.cameras.push_back(cf);
  }
  cap.frames = std::move(r.frames);  // lent to the capture, returned below
  sl::ReconstructParams p;
  p.cameras =
      binocular ? std::vector<std::string>{"cam0", "cam1"} : std::vector<std::string>{"cam0"};
  p.colors = false;
  // The artefacts lie within +-15 mm of the 150 mm working distance: a shorter epipolar segment.
  p.phase_match.min_range_mm = 110.0;
  p.phase_match.max_range_mm = 190.0;
  const sl::ReconstructResult res = sl::reconstruct(cap, p);
  r.frames = std::move(cap.frames);
  std::vector<Eigen::Vector3d> pts;
  for (const sl::CameraCloud& c : res.cameras) {
    if (!c.ok()) continue;
    const std::vector<Eigen::Vector3d> cp = exp::cloud_points(c.cloud);
    pts.insert(pts.end(), cp.begin(), cp.end());
  }
  return pts;
}

SphereFigures sphere_figures(const std::vector<Eigen::Vector3d>& points,
                             const Eigen::Vector3d& true_centre, double radius_mm,
                             double select_mm) {
  std::vector<Eigen::Vector3d> pts;
  for (const Eigen::Vector3d& p : points)
    if (std::abs((p - true_centre).norm() - radius_mm) < select_mm) pts.push_back(p);
  SphereFigures s;
  s.points = pts.size();
  if (pts.size() < 10) {
    s.form_all_um = s.form_um = s.size_um = std::nan("");
    return s;
  }
  const exp::SphereFit all = exp::fit_sphere(pts, 0);  // plain least squares, free radius
  const std::vector<double> r_all = sphere_residuals(pts, all);
  const std::vector<Eigen::Vector3d> kept = without_largest(pts, r_all);
  const exp::SphereFit fit = exp::fit_sphere(kept, 0);
  s.form_all_um = range_um(r_all);
  s.form_um = range_um(sphere_residuals(kept, fit));
  s.size_um = 2.0 * (all.radius_mm - radius_mm) * 1e3;  // P_S on all points
  s.centre = all.centre;
  return s;
}

PlaneFigures plane_figures(const std::vector<Eigen::Vector3d>& points) {
  PlaneFigures f;
  f.points = points.size();
  if (points.size() < 10) {
    f.flatness_all_um = f.flatness_um = f.rms_um = std::nan("");
    return f;
  }
  const exp::PlaneFit all = exp::fit_plane(points, 0);
  const std::vector<double> r_all = plane_residuals(points, all);
  const std::vector<Eigen::Vector3d> kept = without_largest(points, r_all);
  const exp::PlaneFit fit = exp::fit_plane(kept, 0);
  f.flatness_all_um = range_um(r_all);
  f.flatness_um = range_um(plane_residuals(kept, fit));
  f.rms_um = all.rms_mm * 1e3;
  return f;
}

}  // namespace inspect3d::cli::vdi
