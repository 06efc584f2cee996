#include "inspect3d/cloud/outliers.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

#include "cloud/cloud_checks.hpp"
#include "inspect3d/cloud/kdtree.hpp"
#include "inspect3d/cloud/transform.hpp"

namespace inspect3d::cloud {
namespace {

constexpr size_t kGrain = 1024;

// Mean distance to the k nearest points other than i itself (by index, so duplicates of i
// count as neighbours at distance 0, as in PCL). NaN when there is no other point.
float mean_neighbour_distance(const PointCloud& cloud, const KdTree& tree, size_t i, int k,
                              std::vector<Neighbor>& nn) {
  const int found = tree.knn(cloud.positions[i], k + 1, nn.data());
  double sum = 0.0;
  int n = 0;
  for (int j = 0; j < found && n < k; ++j) {
    if (nn[j].index == i) continue;
    sum += std::sqrt(static_cast<double>(nn[j].dist_sq));
    ++n;
  }
  return n == 0 ? std::nanf("") : static_cast<float>(sum / n);
}

// Splits the usable points by `keep` and fills the kept cloud.
void split(const PointCloud& cloud, OutlierResult& r, auto keep) {
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!detail::usable(cloud, i)) continue;
    (keep(i) ? r.kept : r.removed).push_back(static_cast<std::uint32_t>(i));
  }
  r.cloud = select(cloud, r.kept);
}

}  // namespace

OutlierResult statistical_outlier_removal(const PointCloud& cloud,
                                          const StatisticalOutlierParams& params) {
  const std::string where = "statistical_outlier_removal";
  detail::check_cloud(cloud, where);
  detail::check_param(where, "k", params.k, 1);
  detail::check_param(where, "std_ratio", params.std_ratio, -1e300);
  const KdTree tree(cloud.positions, cloud.valid);
  OutlierResult r;
  r.score.assign(cloud.size(), std::nanf(""));
  tbb::parallel_for(tbb::blocked_range<size_t>(0, cloud.size(), kGrain),
                    [&](const tbb::blocked_range<size_t>& range) {
                      std::vector<Neighbor> nn(static_cast<size_t>(params.k) + 1);
                      for (size_t i = range.begin(); i < range.end(); ++i) {
                        if (!detail::usable(cloud, i)) continue;
                        r.score[i] = mean_neighbour_distance(cloud, tree, i, params.k, nn);
                      }
                    });
  // mu and the sample sigma of the finite d_i, in double (two passes for precision).
  double sum = 0.0, sq = 0.0;
  size_t n = 0;
  for (const float d : r.score) {
    if (std::isfinite(d)) sum += d, ++n;
  }
  const double mu = n ? sum / static_cast<double>(n) : 0.0;
  for (const float d : r.score) {
    if (std::isfinite(d)) sq += (d - mu) * (d - mu);
  }
  const double sigma = n > 1 ? std::sqrt(sq / static_cast<double>(n - 1)) : 0.0;
  r.threshold = mu + params.std_ratio * sigma;
  split(cloud, r, [&](size_t i) { return std::isfinite(r.score[i]) && r.score[i] <= r.threshold; });
  return r;
}

OutlierResult radius_outlier_removal(const PointCloud& cloud, const RadiusOutlierParams& params) {
  const std::string where = "radius_outlier_removal";
  detail::check_cloud(cloud, where);
  detail::check_param(where, "radius_mm", params.radius_mm, 0.0);
  if (params.radius_mm == 0.0) throw InputError(where + ": radius_mm = 0 (must be > 0)");
  detail::check_param(where, "min_neighbors", params.min_neighbors, 1);
  const KdTree tree(cloud.positions, cloud.valid);
  OutlierResult r;
  r.score.assign(cloud.size(), 0.0f);
  r.threshold = params.min_neighbors;
  // k nearest with k = min_neighbors + 1 decides it without listing dense neighbourhoods: the
  // point has enough neighbours when its min_neighbors-th other point lies within the radius.
  const float r2 = static_cast<float>(params.radius_mm * params.radius_mm);
  const int k = params.min_neighbors + 1;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, cloud.size(), kGrain),
                    [&](const tbb::blocked_range<size_t>& range) {
                      std::vector<Neighbor> nn(static_cast<size_t>(k));
                      for (size_t i = range.begin(); i < range.end(); ++i) {
                        if (!detail::usable(cloud, i)) continue;
                        const int found = tree.knn(cloud.positions[i], k, nn.data());
                        int count = 0;
                        for (int j = 0; j < found; ++j) {
                          count += (nn[j].index != i && nn[j].dist_sq <= r2) ? 1 : 0;
                        }
                        r.score[i] = static_cast<float>(count);
                      }
                    });
  split(cloud, r, [&](size_t i) { return r.score[i] >= params.min_neighbors; });
  return r;
}

}  // namespace inspect3d::cloud
