#pragma once
// The RANSAC loop shared by the shape fits (private header).
//
// A Shape provides: `using Model`, `static constexpr int kSample`,
//   std::optional<Model> hypothesis(const CentredPoints&, const size_t* sample) const;
//   double residual(const Model&, const CentredPoints&, size_t i) const;  // inf: not an inlier
//   std::optional<Model> refit(const Model&, const CentredPoints&, const std::vector<size_t>&)
//   const;
// Models live in the centred frame (world = shift + p).
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <cmath>
#include <optional>
#include <random>
#include <vector>

#include "inspect3d/cloud/ransac.hpp"

namespace inspect3d::cloud::detail {

struct CentredPoints {
  std::vector<Eigen::Vector3d> p;  ///< usable points minus their mean (double)
  std::vector<Eigen::Vector3d> n;  ///< their normals, or empty
  std::vector<std::uint32_t> ids;  ///< input index of each
  Eigen::Vector3d shift;           ///< world = shift + p
  [[nodiscard]] size_t size() const { return p.size(); }
};

/// The usable points (and finite normals, when `with_normals`) centred on their mean.
CentredPoints centred_points(const PointCloud& cloud, bool with_normals);

/// Throws InputError on bad params (see ransac.hpp).
void check_ransac_params(const RansacParams& p, const std::string& where);

template <class Model>
struct LoopResult {
  bool found = false;
  Model model;
  std::vector<size_t> inliers;  ///< into CentredPoints
  double rms = 0.0;
  int iterations = 0;
};

template <class Shape>
size_t count_inliers(const Shape& shape, const typename Shape::Model& m, const CentredPoints& pts,
                     double thr) {
  return tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, pts.size(), 4096), size_t{0},
      [&](const tbb::blocked_range<size_t>& r, size_t n) {
        for (size_t i = r.begin(); i < r.end(); ++i) n += shape.residual(m, pts, i) <= thr;
        return n;
      },
      [](size_t a, size_t b) { return a + b; });
}

template <class Shape>
std::vector<size_t> collect_inliers(const Shape& shape, const typename Shape::Model& m,
                                    const CentredPoints& pts, double thr, double& rms) {
  std::vector<size_t> in;
  double sq = 0.0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const double r = shape.residual(m, pts, i);
    if (r <= thr) in.push_back(i), sq += r * r;
  }
  rms = in.empty() ? 0.0 : std::sqrt(sq / static_cast<double>(in.size()));
  return in;
}

// Draws kSample distinct indices (rng() % n: portable across standard libraries).
inline void draw_sample(std::mt19937_64& rng, size_t n, int k, size_t* out) {
  for (int j = 0; j < k; ++j) {
    bool fresh = false;
    while (!fresh) {
      out[j] = static_cast<size_t>(rng() % n);
      fresh = true;
      for (int q = 0; q < j; ++q) fresh = fresh && out[q] != out[j];
    }
  }
}

// Hypothesize-and-verify with the adaptive bound log(1 - confidence) / log(1 - w^s)
// (Fischler & Bolles 1981; Hartley & Zisserman sec. 4.7.1), then refit_rounds of least squares.
// Samples are drawn from `pool` (indices into pts; empty = all points) and w is the inlier
// fraction of the pool, while hypotheses are scored on all points.
template <class Shape>
LoopResult<typename Shape::Model> run_ransac(const CentredPoints& pts, const RansacParams& prm,
                                             const Shape& shape,
                                             const std::vector<size_t>& pool = {}) {
  LoopResult<typename Shape::Model> best;
  const size_t pool_size = pool.empty() ? pts.size() : pool.size();
  if (pool_size < static_cast<size_t>(Shape::kSample)) return best;
  std::mt19937_64 rng(prm.seed);
  size_t best_count = 0, sample[8];
  double needed = prm.max_iterations;
  while (best.iterations < prm.max_iterations && best.iterations < needed) {
    ++best.iterations;
    draw_sample(rng, pool_size, Shape::kSample, sample);
    if (!pool.empty()) {
      for (int j = 0; j < Shape::kSample; ++j) sample[j] = pool[sample[j]];
    }
    const auto m = shape.hypothesis(pts, sample);
    if (!m) continue;
    const size_t count = count_inliers(shape, *m, pts, prm.threshold_mm);
    if (count <= best_count) continue;
    best_count = count;
    best.model = *m;
    best.found = true;
    size_t in_pool = count;
    if (!pool.empty()) {
      in_pool = 0;
      for (const size_t i : pool) in_pool += shape.residual(*m, pts, i) <= prm.threshold_mm;
    }
    const double w = static_cast<double>(in_pool) / static_cast<double>(pool_size);
    const double miss = 1.0 - std::pow(w, Shape::kSample);
    needed = miss <= 0.0 ? 0.0 : std::log(1.0 - prm.confidence) / std::log(miss);
  }
  if (!best.found) return best;
  best.inliers = collect_inliers(shape, best.model, pts, prm.threshold_mm, best.rms);
  for (int round = 0; round < prm.refit_rounds; ++round) {
    const auto refined = shape.refit(best.model, pts, best.inliers);
    if (!refined) break;
    double rms = 0.0;
    auto in = collect_inliers(shape, *refined, pts, prm.threshold_mm, rms);
    if (in.size() < best.inliers.size()) break;  // keep the refit only when it does not lose
    best.model = *refined;
    best.inliers = std::move(in);
    best.rms = rms;
  }
  return best;
}

}  // namespace inspect3d::cloud::detail
