#include "inspect3d/register/coarse_geometry.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "inspect3d/cloud/kdtree.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/register/kabsch.hpp"
#include "register/coarse_geometry_detail.hpp"

namespace inspect3d::reg {
namespace {

using detail::Hypothesis;
using detail::Samples;

// Samples per hypothesis for its ICP steps and for ranking: enough for a 6-DoF fit and for a
// fitness good to ~1 % (binomial sigma sqrt(f(1-f)/n) <= 0.013 at n = 1500).
constexpr size_t kIcpSamples = 300;
constexpr size_t kScoreSamples = 1500;

struct Scored {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< local (centred) frames
  double fitness = 0.0;
  double rmse = 0.0;
  size_t inliers = 0;
};

// Overlap score on the down-sampled clouds: the fraction of source samples with a target sample
// within the inlier distance (Open3D's RANSAC fitness) whose surfaces also agree: normals within
// 30 deg and the point within half a voxel of the target's tangent plane. Two voxel centroids of
// one surface lie up to ~0.7 voxel apart along it but almost on one plane, while a wrong partial
// fit (two smooth halves of a part) rarely matches both position and orientation.
// `stride` > 1 scores every stride-th sample only (ranking hypotheses; unbiased fraction).
Scored score(const Samples& s, const Samples& t, const cloud::KdTree& target_tree,
             const Eigen::Isometry3d& pose, const GeometryCoarseParams& p, size_t stride) {
  Scored out;
  out.pose = pose;
  const float thr = p.inlier_voxels * p.voxel_mm, plane_thr = 0.5f * p.voxel_mm;
  const Eigen::Matrix3f R = pose.linear().cast<float>();
  const Eigen::Vector3f tr = pose.translation().cast<float>();
  double sum_sq = 0.0;
  size_t scored = 0;
  for (size_t i = 0; i < s.points.size(); i += stride, ++scored) {
    const Eigen::Vector3f q = R * s.points[i] + tr;
    cloud::Neighbor nb;
    if (!target_tree.nearest(q, nb) || nb.dist_sq > thr * thr) continue;
    const Eigen::Vector3f& nt = t.normals[nb.index];
    if ((R * s.normals[i]).dot(nt) < 0.866f) continue;
    if (std::abs(nt.dot(q - t.points[nb.index])) > plane_thr) continue;
    ++out.inliers;
    sum_sq += nb.dist_sq;
  }
  out.fitness = static_cast<double>(out.inliers) / static_cast<double>(scored);
  out.rmse = out.inliers ? std::sqrt(sum_sq / static_cast<double>(out.inliers)) : 0.0;
  return out;
}

// Point-to-point ICP on a subset of the samples (pairs within 2x the inlier distance with
// compatible normals) until the step is below 0.01 voxel: the 3-point pose is noisy, and two
// hypotheses are only comparable once each sits in its own optimum.
Scored refine(const Samples& s, const Samples& t, const cloud::KdTree& target_tree,
              Eigen::Isometry3d pose, const GeometryCoarseParams& p) {
  const float max_d = 2.0f * p.inlier_voxels * p.voxel_mm;
  const size_t stride = std::max<size_t>(1, s.points.size() / kIcpSamples);
  for (int it = 0; it < p.refine_iterations; ++it) {
    std::vector<Eigen::Vector3d> a, b;
    for (size_t i = 0; i < s.points.size(); i += stride) {
      const Eigen::Vector3d q = pose * s.points[i].cast<double>();
      cloud::Neighbor nb;
      if (!target_tree.nearest(q.cast<float>(), nb) || nb.dist_sq > max_d * max_d) continue;
      if ((pose.linear().cast<float>() * s.normals[i]).dot(t.normals[nb.index]) < 0.5f) continue;
      a.push_back(s.points[i].cast<double>());
      b.push_back(t.points[nb.index].cast<double>());
    }
    const auto next = kabsch(a, b);
    if (!next) break;
    const double step = (next->translation() - pose.translation()).norm() +
                        rotation_difference_rad(*next, pose) * 100.0 * p.voxel_mm;
    pose = *next;
    if (step < 0.01 * p.voxel_mm) break;
  }
  return score(s, t, target_tree, pose, p, std::max<size_t>(1, s.points.size() / kScoreSamples));
}

Eigen::Isometry3d to_world(const Samples& s, const Samples& t, const Eigen::Isometry3d& local) {
  return Eigen::Translation3d(t.centre) * local * Eigen::Translation3d(-s.centre);
}

std::string fmt(const char* f, double a, double b) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

// Status from the best and the runner-up far from it (Ambiguous: a symmetric part).
void judge(GeometryCoarseResult& out, const GeometryCoarseParams& p) {
  RegistrationResult& r = out.registration;
  if (out.best_score < p.min_fitness) {
    r.status = RegistrationStatus::Failed;
    r.reason = fmt("best hypothesis overlaps only %.3f of the source (< %.3f): no common surface",
                   out.best_score, p.min_fitness);
  } else if (out.second_score >= p.ambiguity_ratio * out.best_score) {
    r.status = RegistrationStatus::Ambiguous;
    r.reason =
        fmt("a second pose far from the best scores %.3f against the best %.3f "
            "(symmetric part?)",
            out.second_score, out.best_score);
  } else {
    r.status = RegistrationStatus::Ok;
  }
}

// Best hypothesis and the best one far from it.
void choose(GeometryCoarseResult& out, std::vector<Scored>& scored, const Samples& s,
            const Samples& t, const cloud::KdTree& t_tree, const GeometryCoarseParams& params) {
  std::stable_sort(scored.begin(), scored.end(),
                   [](const Scored& a, const Scored& b) { return a.fitness > b.fitness; });
  const Scored& best = scored.front();
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const Eigen::Isometry3d best_world = to_world(s, t, best.pose);
  auto symmetric_twin = [&](const Scored& h) {
    return !params.target_symmetry.empty() &&
           params.target_symmetry.equivalent(best_world, to_world(s, t, h.pose), s.centre,
                                             params.ambiguity_rotation_deg * kDeg,
                                             params.ambiguity_translation_voxels * params.voxel_mm);
  };
  for (size_t i = 1; i < scored.size(); ++i) {
    if (detail::poses_differ(best.pose, scored[i].pose, params) && !symmetric_twin(scored[i])) {
      out.second_score = scored[i].fitness;
      out.second_target_from_source = to_world(s, t, scored[i].pose);
      break;
    }
  }
  RegistrationResult& r = out.registration;
  out.best_score = best.fitness;
  const Scored full = score(s, t, t_tree, best.pose, params, 1);  // all samples for the report
  r.target_from_source = to_world(s, t, best.pose);
  r.fitness = full.fitness;
  r.inlier_rmse_mm = full.rmse;
  r.correspondences = full.inliers;
  r.converged = true;
  judge(out, params);
}

double ms_since(std::chrono::steady_clock::time_point& t) {
  const auto now = std::chrono::steady_clock::now();
  const double ms = std::chrono::duration<double, std::milli>(now - t).count();
  t = now;
  return ms;
}

}  // namespace

GeometryFeatures geometry_features(const PointCloud& cloud, const GeometryCoarseParams& params) {
  auto t = std::chrono::steady_clock::now();
  GeometryFeatures f = detail::voxel_samples(cloud, params.voxel_mm, "cloud");
  f.downsample_ms = ms_since(t);
  const FpfhParams fp{params.feature_radius_voxels * params.voxel_mm, params.max_neighbors};
  f.descriptors = compute_fpfh(f.points, f.normals, fp);
  f.fpfh_ms = ms_since(t);
  return f;
}

GeometryCoarseResult coarse_from_geometry(const GeometryFeatures& s, const GeometryFeatures& t,
                                          const GeometryCoarseParams& params) {
  for (const GeometryFeatures* f : {&s, &t}) {
    if (f->points.empty() || f->normals.size() != f->points.size() ||
        f->descriptors.size() != f->points.size()) {
      throw InputError(
          "coarse_from_geometry: features need points, normals and descriptors of "
          "one size (got " +
          std::to_string(f->points.size()) + ", " + std::to_string(f->normals.size()) + ", " +
          std::to_string(f->descriptors.size()) + ")");
    }
  }
  const auto start = std::chrono::steady_clock::now();
  auto clock = start;
  GeometryCoarseResult out;
  out.source_samples = s.points.size();
  out.target_samples = t.points.size();
  const cloud::KdTree t_tree(t.points);
  const auto corr = detail::match_descriptors(s.descriptors, t.descriptors, params.mutual,
                                              params.max_match_points);
  out.feature_matches = corr.size();
  out.stage_ms.matching = ms_since(clock);
  RegistrationResult& r = out.registration;
  const std::vector<Hypothesis> hyps = detail::ransac_hypotheses(s, t, corr, params, r.iterations);
  out.stage_ms.ransac = ms_since(clock);
  if (hyps.empty()) {
    r.status = RegistrationStatus::Failed;
    r.reason = "no RANSAC hypothesis from " + std::to_string(corr.size()) + " feature matches";
  } else {
    std::vector<Scored> scored(hyps.size());
    tbb::parallel_for(size_t{0}, hyps.size(),
                      [&](size_t i) { scored[i] = refine(s, t, t_tree, hyps[i].pose, params); });
    choose(out, scored, s, t, t_tree, params);
  }
  out.stage_ms.refine = ms_since(clock);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

GeometryCoarseResult coarse_from_geometry(const PointCloud& source, const PointCloud& target,
                                          const GeometryCoarseParams& params) {
  const auto start = std::chrono::steady_clock::now();
  GeometryFeatures fs, ft;
  try {
    fs = geometry_features(source, params);
  } catch (const InputError& e) {
    throw InputError(std::string("source: ") + e.what());
  }
  try {
    ft = geometry_features(target, params);
  } catch (const InputError& e) {
    throw InputError(std::string("target: ") + e.what());
  }
  GeometryCoarseResult out = coarse_from_geometry(fs, ft, params);
  out.stage_ms.downsample = fs.downsample_ms + ft.downsample_ms;
  out.stage_ms.fpfh = fs.fpfh_ms + ft.fpfh_ms;
  out.registration.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace inspect3d::reg
