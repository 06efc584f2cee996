#include "inspect3d/cloud/kdtree.hpp"

#include <nanoflann.hpp>

#include "inspect3d/core/error.hpp"

namespace inspect3d::cloud {
namespace {

// nanoflann's dataset adaptor: tree slot i is the caller's point ids[i] (or i when every point
// is usable, so the common case needs no index array).
struct Dataset {
  const Eigen::Vector3f* points = nullptr;
  std::vector<std::uint32_t> ids;  ///< empty = identity
  size_t count = 0;

  [[nodiscard]] size_t kdtree_get_point_count() const { return count; }
  [[nodiscard]] float kdtree_get_pt(size_t slot, size_t dim) const {
    return points[ids.empty() ? slot : ids[slot]][static_cast<Eigen::Index>(dim)];
  }
  template <class Box>
  bool kdtree_get_bbox(Box& /*unused*/) const {
    return false;  // let nanoflann compute it
  }
  [[nodiscard]] std::uint32_t id(std::uint32_t slot) const {
    return ids.empty() ? slot : ids[slot];
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Dataset>,
                                                 Dataset, 3, std::uint32_t>;

}  // namespace

struct KdTree::Impl {
  Dataset data;
  std::unique_ptr<Tree> tree;
};

KdTree::KdTree(std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> valid,
               int leaf_size)
    : impl_(std::make_unique<Impl>()) {
  if (!valid.empty() && valid.size() != points.size()) {
    throw InputError("KdTree: valid has " + std::to_string(valid.size()) + " entries for " +
                     std::to_string(points.size()) + " points");
  }
  if (points.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw InputError("KdTree: more than 2^32 - 1 points");
  }
  Dataset& d = impl_->data;
  d.points = points.data();
  bool all_usable = true;
  for (size_t i = 0; i < points.size() && all_usable; ++i) {
    all_usable = (valid.empty() || valid[i] != 0) && points[i].allFinite();
  }
  if (all_usable) {
    d.count = points.size();
  } else {
    for (size_t i = 0; i < points.size(); ++i) {
      if ((valid.empty() || valid[i] != 0) && points[i].allFinite()) {
        d.ids.push_back(static_cast<std::uint32_t>(i));
      }
    }
    d.count = d.ids.size();
  }
  if (d.count == 0) return;
  impl_->tree = std::make_unique<Tree>(
      3, d, nanoflann::KDTreeSingleIndexAdaptorParams(static_cast<size_t>(std::max(1, leaf_size))));
  impl_->tree->buildIndex();
}

KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

size_t KdTree::size() const { return impl_ ? impl_->data.count : 0; }

int KdTree::knn(const Eigen::Vector3f& query, int k, Neighbor* out) const {
  if (k <= 0 || size() == 0) return 0;
  constexpr int kStack = 64;
  std::uint32_t idx_stack[kStack];
  float d2_stack[kStack];
  std::vector<std::uint32_t> idx_heap;
  std::vector<float> d2_heap;
  std::uint32_t* idx = idx_stack;
  float* d2 = d2_stack;
  if (k > kStack) {
    idx_heap.resize(static_cast<size_t>(k));
    d2_heap.resize(static_cast<size_t>(k));
    idx = idx_heap.data();
    d2 = d2_heap.data();
  }
  const auto n =
      static_cast<int>(impl_->tree->knnSearch(query.data(), static_cast<size_t>(k), idx, d2));
  for (int i = 0; i < n; ++i) out[i] = {impl_->data.id(idx[i]), d2[i]};
  return n;
}

std::vector<Neighbor> KdTree::knn(const Eigen::Vector3f& query, int k) const {
  std::vector<Neighbor> out(static_cast<size_t>(std::max(0, k)));
  out.resize(static_cast<size_t>(knn(query, k, out.data())));
  return out;
}

bool KdTree::nearest(const Eigen::Vector3f& query, Neighbor& out) const {
  return knn(query, 1, &out) == 1;
}

void KdTree::radius(const Eigen::Vector3f& query, float radius, std::vector<Neighbor>& out) const {
  out.clear();
  if (size() == 0 || !(radius > 0.0f)) return;
  std::vector<std::pair<std::uint32_t, float>> found;
  impl_->tree->radiusSearch(query.data(), radius * radius, found,
                            nanoflann::SearchParams(32, 0.0f, true));
  out.reserve(found.size());
  for (const auto& [slot, d2] : found) out.push_back({impl_->data.id(slot), d2});
}

}  // namespace inspect3d::cloud
