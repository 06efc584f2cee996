#include "inspect3d/cloud/kdtree.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace inspect3d::cloud {
namespace {

std::vector<Eigen::Vector3f> random_points(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-50.0f, 50.0f);
  std::vector<Eigen::Vector3f> p(n);
  for (auto& q : p) q = {u(rng), u(rng), u(rng)};
  return p;
}

// Brute force is the oracle: the tree must return exactly the same neighbours.
TEST(KdTree, KnnMatchesBruteForce) {
  auto pts = random_points(2000, 1);
  std::vector<std::uint8_t> valid(pts.size(), 1);
  for (size_t i = 0; i < pts.size(); i += 7) valid[i] = 0;
  pts[3] = Eigen::Vector3f(NAN, 0, 0);
  const KdTree tree(pts, valid);
  EXPECT_EQ(tree.size(), std::count(valid.begin(), valid.end(), 1) - 1);
  const auto queries = random_points(50, 2);
  for (const auto& q : queries) {
    std::vector<std::pair<float, std::uint32_t>> brute;
    for (size_t i = 0; i < pts.size(); ++i) {
      if (valid[i] && pts[i].allFinite()) {
        brute.emplace_back((pts[i] - q).squaredNorm(), static_cast<std::uint32_t>(i));
      }
    }
    std::sort(brute.begin(), brute.end());
    const auto nn = tree.knn(q, 8);
    ASSERT_EQ(nn.size(), 8u);
    for (size_t j = 0; j < nn.size(); ++j) {
      EXPECT_EQ(nn[j].index, brute[j].second);
      EXPECT_FLOAT_EQ(nn[j].dist_sq, brute[j].first);
    }
    std::vector<Neighbor> in_r;
    tree.radius(q, 6.0f, in_r);
    const auto expected =
        std::count_if(brute.begin(), brute.end(), [](const auto& b) { return b.first <= 36.0f; });
    EXPECT_EQ(static_cast<long>(in_r.size()), expected);
  }
}

TEST(KdTree, EmptyAndMismatchedInputs) {
  const std::vector<Eigen::Vector3f> none;
  const KdTree empty(none);
  Neighbor n;
  EXPECT_FALSE(empty.nearest(Eigen::Vector3f::Zero(), n));
  EXPECT_TRUE(empty.knn(Eigen::Vector3f::Zero(), 3).empty());
  const std::vector<Eigen::Vector3f> two(2, Eigen::Vector3f::Zero());
  const std::vector<std::uint8_t> one(1, 1);
  EXPECT_ANY_THROW(KdTree(two, one));
}

}  // namespace
}  // namespace inspect3d::cloud
