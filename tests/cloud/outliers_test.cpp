#include "inspect3d/cloud/outliers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "cloud/synthetic_clouds.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d::cloud {
namespace {

// A noisy plane with 40 far-away outliers mixed in at known indices (every 50th point).
PointCloud plane_with_outliers(std::vector<std::uint32_t>& outliers) {
  PointCloud c = test::plane_points(2000, {0, 0, 50}, {0, 0, 1}, 50.0f, 0.05f, 11);
  std::mt19937 rng(12);
  std::uniform_real_distribution<float> u(-50.0f, 50.0f);
  for (std::uint32_t i = 0; i < c.size(); i += 50) {
    c.positions[i] = {u(rng), u(rng), 50.0f + (u(rng) > 0 ? 20.0f : -20.0f) + u(rng) * 0.2f};
    outliers.push_back(i);
  }
  return c;
}

// Brute-force oracle of PCL's definition: d_i = mean distance to the k nearest others,
// kept when d_i <= mean + ratio * sample stddev.
std::vector<std::uint32_t> brute_sor(const PointCloud& c, int k, double ratio) {
  std::vector<double> d(c.size());
  for (size_t i = 0; i < c.size(); ++i) {
    std::vector<double> all;
    for (size_t j = 0; j < c.size(); ++j) {
      if (j != i) all.push_back((c.positions[j] - c.positions[i]).norm());
    }
    std::partial_sort(all.begin(), all.begin() + k, all.end());
    d[i] = std::accumulate(all.begin(), all.begin() + k, 0.0) / k;
  }
  const double mu = std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size());
  double sq = 0.0;
  for (double v : d) sq += (v - mu) * (v - mu);
  const double thr = mu + ratio * std::sqrt(sq / static_cast<double>(d.size() - 1));
  std::vector<std::uint32_t> kept;
  for (size_t i = 0; i < c.size(); ++i) {
    if (d[i] <= thr) kept.push_back(static_cast<std::uint32_t>(i));
  }
  return kept;
}

TEST(Outliers, StatisticalMatchesBruteForceAndRemovesPlantedOutliers) {
  std::vector<std::uint32_t> planted;
  const PointCloud c = plane_with_outliers(planted);
  const OutlierResult r = statistical_outlier_removal(c, {.k = 10, .std_ratio = 1.0});
  EXPECT_EQ(r.kept, brute_sor(c, 10, 1.0));
  for (std::uint32_t i : planted) {
    EXPECT_TRUE(std::binary_search(r.removed.begin(), r.removed.end(), i)) << i;
  }
  EXPECT_EQ(r.kept.size() + r.removed.size(), c.size());
  EXPECT_EQ(r.cloud.size(), r.kept.size());
  EXPECT_GT(r.kept.size(), c.size() * 8 / 10);  // the plane itself mostly stays
}

TEST(Outliers, RadiusMatchesBruteForce) {
  std::vector<std::uint32_t> planted;
  PointCloud c = plane_with_outliers(planted);
  c.valid.assign(c.size(), 1);
  c.valid[1] = 0;
  const OutlierResult r = radius_outlier_removal(c, {.radius_mm = 2.5, .min_neighbors = 3});
  std::vector<std::uint32_t> kept;
  for (size_t i = 0; i < c.size(); ++i) {
    if (!c.valid[i]) continue;
    int n = 0;
    for (size_t j = 0; j < c.size(); ++j) {
      n += (j != i && c.valid[j] && (c.positions[j] - c.positions[i]).squaredNorm() <= 6.25f);
    }
    if (n >= 3) kept.push_back(static_cast<std::uint32_t>(i));
  }
  EXPECT_EQ(r.kept, kept);
  EXPECT_EQ(r.kept.size() + r.removed.size(), c.size() - 1);  // the invalid point is in neither
  for (std::uint32_t i : planted) {
    EXPECT_TRUE(std::binary_search(r.removed.begin(), r.removed.end(), i)) << i;
  }
}

// The statistics only see offsets between points: 10 km away the same points are kept.
TEST(Outliers, FarOriginSameResult) {
  std::vector<std::uint32_t> planted;
  PointCloud c = plane_with_outliers(planted);
  PointCloud far = c;
  far.origin = Eigen::Vector3d(1e7, 1e7, 1e7);
  EXPECT_EQ(statistical_outlier_removal(c).kept, statistical_outlier_removal(far).kept);
  EXPECT_EQ(statistical_outlier_removal(far).cloud.origin, far.origin);
}

TEST(Outliers, BadInputThrows) {
  PointCloud empty;
  EXPECT_THROW((void)statistical_outlier_removal(empty), InputError);
  EXPECT_THROW((void)radius_outlier_removal(empty), InputError);
  PointCloud c = test::sphere_points(30, {0, 0, 0}, 1.0f);
  EXPECT_THROW((void)statistical_outlier_removal(c, {.k = 0}), InputError);
  EXPECT_THROW((void)statistical_outlier_removal(c, {.std_ratio = NAN}), InputError);
  EXPECT_THROW((void)radius_outlier_removal(c, {.radius_mm = -1.0}), InputError);
  EXPECT_THROW((void)radius_outlier_removal(c, {.radius_mm = INFINITY}), InputError);
  c.normals.resize(2);
  EXPECT_THROW((void)radius_outlier_removal(c), InputError);
}

}  // namespace
}  // namespace inspect3d::cloud
