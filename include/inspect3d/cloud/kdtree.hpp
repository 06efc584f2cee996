#pragma once
// kd-tree over 3D points it does not own (nanoflann 1.4.3, Debian 12). The points (and the
// validity array, when given) must outlive the tree and must not move or change while it is used.
// Invalid and non-finite points are left out; every index the tree returns is an index into the
// caller's array. Queries are const and thread-safe (the tree is read-only after construction).
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace inspect3d::cloud {

struct Neighbor {
  std::uint32_t index = 0;  ///< into the points the tree was built on
  float dist_sq = 0.0f;     ///< squared distance, mm^2
};

class KdTree {
 public:
  /// Builds over `points`, skipping points whose `valid` entry is 0 (when `valid` is not empty,
  /// it must have one entry per point) and points that are not finite. `leaf_size`: nanoflann's
  /// leaf_max_size; 10-20 is the usual sweet spot for 3D kNN.
  explicit KdTree(std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> valid = {},
                  int leaf_size = 12);
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  /// Number of points in the tree (valid, finite).
  [[nodiscard]] size_t size() const;
  [[nodiscard]] bool empty() const { return size() == 0; }

  /// The k nearest points, nearest first; writes min(k, size()) entries, returns that count.
  int knn(const Eigen::Vector3f& query, int k, Neighbor* out) const;
  [[nodiscard]] std::vector<Neighbor> knn(const Eigen::Vector3f& query, int k) const;
  /// The nearest point; false when the tree is empty.
  bool nearest(const Eigen::Vector3f& query, Neighbor& out) const;
  /// All points within `radius` (mm), nearest first, into `out` (cleared first).
  void radius(const Eigen::Vector3f& query, float radius, std::vector<Neighbor>& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace inspect3d::cloud
