#include "inspect3d/cloud/voxel.hpp"

#include <gtest/gtest.h>

#include <map>
#include <tuple>

#include "cloud/synthetic_clouds.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d::cloud {
namespace {

using Cell = std::tuple<long long, long long, long long>;

// Brute-force oracle: voxel cells as integer triples in an ordered map (no packing, no sort).
std::map<Cell, std::vector<size_t>> brute_cells(const PointCloud& c, double voxel) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300);
  for (size_t i = 0; i < c.size(); ++i) {
    if (c.is_valid(i)) lo = lo.cwiseMin(c.positions[i].cast<double>());
  }
  std::map<Cell, std::vector<size_t>> cells;
  for (size_t i = 0; i < c.size(); ++i) {
    if (!c.is_valid(i)) continue;
    const Eigen::Vector3d q = (c.positions[i].cast<double>() - lo) / voxel;
    cells[{static_cast<long long>(std::floor(q.x())), static_cast<long long>(std::floor(q.y())),
           static_cast<long long>(std::floor(q.z()))}]
        .push_back(i);
  }
  return cells;
}

Eigen::Vector3d mean_of(const PointCloud& c, const std::vector<size_t>& idx) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (size_t i : idx) m += c.positions[i].cast<double>();
  return m / static_cast<double>(idx.size());
}

// Centroid mode against the oracle: same voxels (ascending (z, y, x) order), same means
// (float output of a double mean of ~100 mm coordinates: 1e-4 mm).
TEST(Voxel, CentroidMatchesBruteForce) {
  PointCloud c = test::sphere_points(20000, {0, 0, 100}, 50.0f);
  c.valid.assign(c.size(), 1);
  for (size_t i = 0; i < c.size(); i += 13) c.valid[i] = 0;
  const auto cells = brute_cells(c, 4.0);
  const VoxelResult r = voxel_downsample(c, {.voxel_mm = 4.0});
  ASSERT_EQ(r.cloud.size(), cells.size());
  std::vector<std::pair<Cell, const std::vector<size_t>*>> ordered;
  for (const auto& [cell, idx] : cells) {
    ordered.emplace_back(Cell{std::get<2>(cell), std::get<1>(cell), std::get<0>(cell)}, &idx);
  }
  std::sort(ordered.begin(), ordered.end());
  for (size_t v = 0; v < ordered.size(); ++v) {
    EXPECT_LT((r.cloud.positions[v].cast<double>() - mean_of(c, *ordered[v].second)).norm(), 1e-4);
    EXPECT_EQ(r.count[v], ordered[v].second->size());
  }
}

// Barycentric mode: every output is the real input point nearest its voxel's centroid.
TEST(Voxel, BarycentricKeepsNearestRealPoint) {
  PointCloud c = test::sphere_points(5000, {0, 0, 0}, 30.0f, 4);
  c.add_scalar("id");
  for (size_t i = 0; i < c.size(); ++i) c.scalars[0].values[i] = static_cast<float>(i);
  const auto cells = brute_cells(c, 5.0);
  const VoxelResult r = voxel_downsample(c, {.voxel_mm = 5.0, .mode = VoxelMode::kBarycentric});
  ASSERT_EQ(r.cloud.size(), cells.size());
  std::map<size_t, const std::vector<size_t>*> cell_of;
  for (const auto& [cell, idx] : cells) {
    for (size_t i : idx) cell_of[i] = &idx;
  }
  for (size_t v = 0; v < r.cloud.size(); ++v) {
    const size_t rep = r.representative[v];
    EXPECT_EQ(r.cloud.positions[v], c.positions[rep]);                 // a real point, bit for bit
    EXPECT_EQ(r.cloud.scalars[0].values[v], static_cast<float>(rep));  // with its attributes
    const auto& members = *cell_of.at(rep);
    const Eigen::Vector3d m = mean_of(c, members);
    for (size_t i : members) {
      EXPECT_LE((c.positions[rep].cast<double>() - m).norm(),
                (c.positions[i].cast<double>() - m).norm() + 1e-12);
    }
  }
}

// A 1 m part with 0.01 mm voxels: 1e5 cells per axis (1e15 keys) must work. Two points 3 um
// apart inside one voxel merge, a point 2 voxels away does not; the voxel count of 200k random
// points over the whole metre equals the oracle's (float ulp at 1000 mm is 6e-5 mm << 0.01).
TEST(Voxel, OneMetrePartWithTenMicronVoxels) {
  PointCloud c;
  c.positions = {
      {0, 0, 0}, {1000, 1000, 1000}, {500.005f, 0, 0}, {500.008f, 0, 0}, {500.025f, 0, 0}};
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1000.0f);
  for (int i = 0; i < 200000; ++i) c.positions.emplace_back(u(rng), u(rng), u(rng));
  c.width = static_cast<int>(c.positions.size());
  const VoxelResult r = voxel_downsample(c, {.voxel_mm = 0.01});
  EXPECT_EQ(r.cloud.size(), brute_cells(c, 0.01).size());
  size_t near_500 = 0;
  for (const auto& p : r.cloud.positions) {
    if (p.y() == 0.0f && p.z() == 0.0f && p.x() > 500.0f && p.x() < 500.03f) ++near_500;
  }
  EXPECT_EQ(near_500, 2u);
  // 1e-9 mm voxels on 1 m: 1e36 cells cannot be keyed in 64 bits -> refused, clearly.
  try {
    (void)voxel_downsample(c, {.voxel_mm = 1e-9});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("2^64"), std::string::npos) << e.what();
  }
}

// The grid follows the cloud: 10 km away (origin 1e7 mm) gives the same points in the same order.
TEST(Voxel, FarOriginSameResult) {
  PointCloud c = test::sphere_points(4000, {3, 2, 1}, 25.0f, 8);
  PointCloud far = c;
  far.origin = Eigen::Vector3d(1e7, 1e7, -1e7);
  for (const auto mode : {VoxelMode::kCentroid, VoxelMode::kBarycentric}) {
    const VoxelResult a = voxel_downsample(c, {.voxel_mm = 3.0, .mode = mode});
    const VoxelResult b = voxel_downsample(far, {.voxel_mm = 3.0, .mode = mode});
    EXPECT_EQ(a.cloud.positions, b.cloud.positions);
    EXPECT_EQ(b.cloud.origin, far.origin);
  }
}

// Centroid mode averages attributes: normals renormalized, colours rounded, scalars (NaN
// ignored); min_points drops sparse voxels.
TEST(Voxel, AttributesAndMinPoints) {
  PointCloud c;
  c.positions = {{0.1f, 0.1f, 0.1f}, {0.3f, 0.1f, 0.1f}, {5.1f, 0.1f, 0.1f}};
  c.width = 3;
  c.normals = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  c.colors = {{{10, 20, 30}}, {{20, 41, 50}}, {{0, 0, 0}}};
  c.scalars.push_back({"s", {1.0f, NAN, 7.0f}});
  const VoxelResult r = voxel_downsample(c, {.voxel_mm = 1.0});
  ASSERT_EQ(r.cloud.size(), 2u);
  EXPECT_LT((r.cloud.normals[0] - Eigen::Vector3f(1, 1, 0).normalized()).norm(), 1e-6f);
  EXPECT_EQ(r.cloud.colors[0], (std::array<std::uint8_t, 3>{15, 31, 40}));  // 30.5 rounds up
  EXPECT_EQ(r.cloud.scalars[0].values[0], 1.0f);
  EXPECT_EQ(r.cloud.scalars[0].values[1], 7.0f);
  EXPECT_EQ(voxel_downsample(c, {.voxel_mm = 1.0, .min_points = 2}).cloud.size(), 1u);
}

TEST(Voxel, BadInputThrows) {
  PointCloud empty;
  EXPECT_THROW((void)voxel_downsample(empty), InputError);
  PointCloud c = test::sphere_points(10, {0, 0, 0}, 1.0f);
  EXPECT_THROW((void)voxel_downsample(c, {.voxel_mm = 0.0}), InputError);
  EXPECT_THROW((void)voxel_downsample(c, {.voxel_mm = NAN}), InputError);
  EXPECT_THROW((void)voxel_downsample(c, {.voxel_mm = 1.0, .min_points = 0}), InputError);
  c.valid.assign(10, 0);
  EXPECT_THROW((void)voxel_downsample(c), InputError);  // no valid point
  c.valid.assign(4, 1);
  EXPECT_THROW((void)voxel_downsample(c), InputError);
}

}  // namespace
}  // namespace inspect3d::cloud
