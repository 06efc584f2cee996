#pragma once
// A hand-built InspectionResult for the report tests and bench: a 40 x 30 x 20 mm box (the
// reference mesh), its surface sampled on a grid as the combined deviation cloud, with a known
// deviation everywhere: a small wave inside the +-0.05 mm band, a 0.3 mm plateau bump (disc of
// radius 3 mm on the top face at x=5, y=3), a -0.2 mm plateau dent (radius 2 mm on the front face
// y=-15 at x=-8, z=0), and no deviation (NaN) on the bottom face for x > 15. Points are displaced
// along the face normal by their deviation, as a measured surface is.
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <numbers>

#include "inspect3d/inspect/pipeline.hpp"
#include "inspect3d/sim/primitives.hpp"

namespace inspect3d::inspect::report_fixture {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline const Eigen::Vector3d kBumpCentre{5, 3, 10}, kDentCentre{-8, -15, 0};
inline constexpr double kBumpRadius = 3.0, kBumpHeight = 0.3;
inline constexpr double kDentRadius = 2.0, kDentDepth = -0.2;
inline constexpr double kSigma = 0.01;

/// The known deviation at a point of the box surface with outward normal n.
inline double true_deviation(const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  if (n.z() > 0.5 && (p - kBumpCentre).norm() < kBumpRadius) return kBumpHeight;
  if (n.y() < -0.5 && (p - kDentCentre).norm() < kDentRadius) return kDentDepth;
  if (n.z() < -0.5 && p.x() > 15) return kNaN;
  return 0.02 * std::sin(0.7 * p.x() + 0.3 * p.y() + 0.5 * p.z());
}

/// Grid samples (spacing mm) of the six faces of the box [-20,20]x[-15,15]x[-10,10].
inline PointCloud sample_box(double spacing) {
  const Eigen::Vector3d half(20, 15, 10);
  PointCloud c;
  std::vector<float> dev, sig;
  for (int axis = 0; axis < 3; ++axis) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    const int na = int(std::floor(2 * half[a] / spacing)),
              nb = int(std::floor(2 * half[b] / spacing));
    for (int side = -1; side <= 1; side += 2) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[axis] = side;
      for (int i = 0; i < na; ++i)
        for (int j = 0; j < nb; ++j) {
          Eigen::Vector3d p;
          p[axis] = side * half[axis];
          p[a] = -half[a] + (i + 0.5) * 2 * half[a] / na;
          p[b] = -half[b] + (j + 0.5) * 2 * half[b] / nb;
          const double d = true_deviation(p, n);
          c.positions.push_back((p + (std::isfinite(d) ? d : 0.0) * n).cast<float>());
          c.normals.push_back(n.cast<float>());
          dev.push_back(float(d));
          sig.push_back(std::isfinite(d) ? float(kSigma) : float(kNaN));
        }
    }
  }
  c.width = int(c.positions.size());
  c.add_scalar("deviation").values = dev;  // add both before holding a reference to either
  c.add_scalar("deviation_sigma").values = sig;
  return c;
}

inline PartDefect make_defect(int id, DefectKind kind, const Eigen::Vector3d& centre, double r,
                              double peak, Verdict verdict, std::vector<int> views) {
  PartDefect pd;
  Defect& d = pd.defect;
  d.id = id;
  d.kind = kind;
  d.centroid = centre;
  d.area_mm2 = std::numbers::pi * r * r;
  d.peak_deviation = {peak, 0.004};
  d.mean_deviation = {peak * 0.98, 0.001};
  d.volume_mm3 = {peak * d.area_mm2, 0.05};
  d.bounds = Eigen::AlignedBox3d(centre - Eigen::Vector3d::Constant(r),
                                 centre + Eigen::Vector3d::Constant(r));
  d.point_count = 1000 + size_t(id);
  pd.views = std::move(views);
  pd.tolerance = ToleranceBand::symmetric(0.05);
  pd.verdict = verdict;
  return pd;
}

struct Synthetic {
  InspectionResult result;
  InspectionReference reference;
  InspectParams params;
};

inline Synthetic make_synthetic(double spacing, bool mesh_reference) {
  Synthetic s;
  s.params.tolerance = ToleranceBand::symmetric(0.05);
  s.reference.kind = mesh_reference ? "mesh" : "cloud";
  s.reference.source = "box <test>.ply";
  if (mesh_reference) s.reference.mesh = sim::make_box(Eigen::Vector3d(40, 30, 20));
  s.reference.chordal_tolerance_mm = mesh_reference ? 0.01 : 0.0;
  s.result.combined = sample_box(spacing);
  s.result.defects.push_back(make_defect(1, DefectKind::Bump, kBumpCentre, kBumpRadius, kBumpHeight,
                                         Verdict::DoesNotConform, {0, 1}));
  s.result.defects.push_back(make_defect(2, DefectKind::Dent, kDentCentre, kDentRadius, kDentDepth,
                                         Verdict::Undecided, {1}));
  s.result.defects[1].region = "front";
  s.result.defects[1].tolerance = ToleranceBand::symmetric(0.08);
  // The front face (y = -15) has a wider band of its own.
  s.params.regions.push_back(
      {"front", Eigen::AlignedBox3d(Eigen::Vector3d(-21, -16, -11), Eigen::Vector3d(21, -14.5, 11)),
       ToleranceBand::symmetric(0.08)});
  for (int k = 0; k < 2; ++k) {
    ViewInspection v;
    v.index = k;
    v.name = k == 0 ? "view_000" : "view <1> & \"quoted\"";
    v.alignment.method = "geometry";
    v.alignment.result.status =
        k == 0 ? reg::RegistrationStatus::Ok : reg::RegistrationStatus::LowOverlap;
    v.alignment.result.reason = k == 0 ? "" : "fitness 0.12 below 0.3";
    v.alignment.result.fitness = k == 0 ? 0.93 : 0.12;
    v.alignment.result.inlier_rmse_mm = k == 0 ? 0.021 : kNaN;
    v.alignment.result.condition_ratio = 0.2 + k;
    v.alignment.coarse_ms = 10 + k;
    v.alignment.fine_ms = 20 + k;
    v.points = 5000 + size_t(k);
    v.matched = 4000 + size_t(k);
    v.deviation_ms = 3.5;
    v.defects.resize(size_t(k) + 1);
    if (k == 0) {
      v.true_rotation_error_deg = 0.01;
      v.true_translation_error_mm = 0.002;
    }
    s.result.views.push_back(std::move(v));
  }
  // A third sighting, contradicted by view 0: an artefact, listed but not judged.
  s.result.view_artefacts.push_back(
      make_defect(3, DefectKind::Bump, {-15, 0, 10}, 1.0, 0.12, Verdict::Undecided, {1}));
  s.result.view_artefacts[0].contradicting_views = {0};
  s.result.defects[0].contradicting_views = {};
  s.result.views_used = 1;
  s.result.coverage = 0.87;
  s.result.alignment = reg::RegistrationStatus::LowOverlap;
  s.result.verdict.verdict = Verdict::DoesNotConform;
  s.result.verdict.reason = "defect 1 (bump, 0.3 mm) is outside [-0.05, 0.05] mm";
  s.result.verdict.defects = {Verdict::DoesNotConform, Verdict::Undecided};
  s.result.wall_ms = 1234.5;
  s.result.views_per_second = 1.62;
  return s;
}

}  // namespace inspect3d::inspect::report_fixture
