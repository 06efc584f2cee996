// Preparing the ICP target (centred copy, normals, kd-tree) and the source (centred, subsampled).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <utility>

#include "inspect3d/cloud/normals.hpp"
#include "inspect3d/core/error.hpp"
#include "register/icp_internal.hpp"

namespace inspect3d::reg {
namespace {

// Mean of the listed positions, in double (relative to the cloud's origin).
Eigen::Vector3d local_mean(const PointCloud& cloud, const std::vector<size_t>& idx) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (size_t i : idx) sum += cloud.positions[i].cast<double>();
  return sum / static_cast<double>(idx.size());
}

// The cloud's own normals when it has them, else PCA normals (cloud module). Orientation does not
// matter to ICP (every normal term is squared or enters a covariance).
std::vector<Eigen::Vector3f> normals_of(const PointCloud& cloud, int neighbours) {
  if (cloud.has_normals()) return cloud.normals;
  PointCloud copy = cloud;
  cloud::NormalParams np;
  np.k = neighbours;
  cloud::estimate_normals(copy, np);
  return std::move(copy.normals);
}

// Deterministic pseudo-random subset of `count` of the indices (partial Fisher-Yates with
// splitmix64, so it is the same on every platform and standard library).
std::vector<size_t> subsample(std::vector<size_t> idx, size_t count, std::uint64_t seed) {
  if (count == 0 || count >= idx.size()) return idx;
  std::uint64_t state = seed;
  auto next = [&state]() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  };
  for (size_t i = 0; i < count; ++i) {
    const size_t j = i + static_cast<size_t>(next() % (idx.size() - i));
    std::swap(idx[i], idx[j]);
  }
  idx.resize(count);
  return idx;
}

// Spreads the low 21 bits of v to every third bit (Morton / Z-order interleaving).
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1FFFFF;
  v = (v | v << 32) & 0x1F00000000FFFFull;
  v = (v | v << 16) & 0x1F0000FF0000FFull;
  v = (v | v << 8) & 0x100F00F00F00F00Full;
  v = (v | v << 4) & 0x10C30C30C30C30C3ull;
  v = (v | v << 2) & 0x1249249249249249ull;
  return v;
}

// Sorts the indices along a Z-order curve of their positions. Neighbouring points then lie
// close in memory, in the target copy and in the query order, so the kd-tree walks of successive
// queries share cache lines: several times faster on 1 M-point targets than random order.
void morton_sort(const PointCloud& cloud, std::vector<size_t>& idx) {
  Eigen::AlignedBox3f box;
  for (size_t i : idx) box.extend(cloud.positions[i]);
  const Eigen::Vector3f scale =
      (2097151.0f / box.sizes().cwiseMax(1e-30f).array()).matrix();  // 2^21 - 1 cells per axis
  std::vector<std::pair<std::uint64_t, size_t>> keyed;
  keyed.reserve(idx.size());
  for (size_t i : idx) {
    const Eigen::Vector3f q =
        (cloud.positions[i] - box.min()).cwiseProduct(scale).cwiseMin(2097151.0f);
    keyed.emplace_back(spread_bits(static_cast<std::uint64_t>(q.x())) |
                           spread_bits(static_cast<std::uint64_t>(q.y())) << 1 |
                           spread_bits(static_cast<std::uint64_t>(q.z())) << 2,
                       i);
  }
  std::sort(keyed.begin(), keyed.end());  // ties broken by index: deterministic
  for (size_t k = 0; k < idx.size(); ++k) idx[k] = keyed[k].second;
}

// GICP normals of the chosen source points: the cloud's own, else PCA on the full cloud when all
// points are used (organized fast path), else PCA on the subset alone (estimating on all 300 k
// points of a view to use 5 k of them would cost more than the registration).
std::vector<Eigen::Vector3f> source_normals(const PointCloud& source,
                                            const std::vector<size_t>& idx, size_t usable,
                                            int neighbours) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(idx.size());
  if (source.has_normals() || idx.size() == usable) {
    const std::vector<Eigen::Vector3f> all = normals_of(source, neighbours);
    for (size_t i : idx) out.push_back(all[i]);
    return out;
  }
  PointCloud subset;
  subset.origin = source.origin;
  for (size_t i : idx) subset.positions.push_back(source.positions[i]);
  subset.width = static_cast<int>(subset.size());
  return normals_of(subset, neighbours);
}

// Median nearest-neighbour distance of up to ~1000 evenly spread target points (mm).
float sample_spacing(const IcpTarget::Data& d) {
  const size_t step = std::max<size_t>(1, d.points.size() / 1000);
  std::vector<float> nn;
  cloud::Neighbor nb[2];
  for (size_t i = 0; i < d.points.size(); i += step)
    if (d.tree->knn(d.points[i], 2, nb) == 2 && nb[1].dist_sq > 0.0f)
      nn.push_back(std::sqrt(nb[1].dist_sq));
  if (nn.empty()) return 0.0f;
  std::nth_element(nn.begin(), nn.begin() + static_cast<std::ptrdiff_t>(nn.size() / 2), nn.end());
  return nn[nn.size() / 2];
}

// Cells of a side of ~6 spacings hold ~30 points of a surface: the 2 x 2 x 2 block then answers
// every search within 3 spacings, which covers the residual of a settled ICP (noise ~1 spacing),
// and the cells farther than the previous match are skipped, so ~1-3 cells are scanned.
// Measured on the bunny view pairs (bench/pairwise_bench.cpp): 4 and 6 spacings ~1.3-1.6x
// faster than the kd-tree alone, 3 and 8 spacings less.
constexpr float kCellSpacings = 6.0f;

}  // namespace

void build_cell_grid(IcpTarget::Data& d) {
  const float spacing = sample_spacing(d);
  CellGrid& g = d.grid;
  g = CellGrid{};
  if (!(spacing > 0.0f)) return;
  g.cell = kCellSpacings * spacing;
  g.inv_cell = 1.0f / g.cell;
  // Centred points lie within extent of 0; keep their cells far inside the 21-bit range.
  if (d.extent_mm * g.inv_cell > static_cast<double>(CellGrid::kOffset / 4)) return;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(d.points.size());
  for (size_t i = 0; i < d.points.size(); ++i) {
    const Eigen::Vector3f c = (d.points[i] * g.inv_cell).array().floor().matrix();
    keyed[i] = {CellGrid::pack(static_cast<std::int64_t>(c.x()) + CellGrid::kOffset,
                               static_cast<std::int64_t>(c.y()) + CellGrid::kOffset,
                               static_cast<std::int64_t>(c.z()) + CellGrid::kOffset),
                static_cast<std::uint32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());  // by cell, then index: deterministic
  size_t cells = 0;
  for (size_t i = 0; i < keyed.size(); ++i) cells += i == 0 || keyed[i].first != keyed[i - 1].first;
  size_t size = 1;
  int bits = 0;
  while (size < 2 * cells) size <<= 1, ++bits;
  g.shift = 64 - std::max(bits, 1);
  g.table.assign(std::max<size_t>(size, 2), CellGrid::Entry{});
  g.points.reserve(keyed.size());
  for (size_t i = 0; i < keyed.size(); ++i) {
    const Eigen::Vector3f& p = d.points[keyed[i].second];
    g.points.push_back({p.x(), p.y(), p.z(), keyed[i].second});
    if (i > 0 && keyed[i].first == keyed[i - 1].first) continue;
    size_t h = static_cast<size_t>((keyed[i].first * 0x9E3779B97F4A7C15ull) >> g.shift);
    while (g.table[h].key != CellGrid::kEmpty) h = (h + 1) & (g.table.size() - 1);
    size_t end = i;
    while (end < keyed.size() && keyed[end].first == keyed[i].first) ++end;
    g.table[h] = {keyed[i].first, static_cast<std::uint32_t>(i),
                  static_cast<std::uint32_t>(end - i)};
  }
}

IcpTarget::IcpTarget(const PointCloud& target, int normal_neighbours, bool neighbour_graph) {
  if (normal_neighbours < 3) {
    throw InputError("IcpTarget: normal_neighbours = " + std::to_string(normal_neighbours) +
                     " must be >= 3");
  }
  if (target.has_normals() && target.normals.size() != target.size()) {
    throw InputError("icp: target cloud has " + std::to_string(target.normals.size()) +
                     " normals for " + std::to_string(target.size()) + " points");
  }
  std::vector<size_t> idx = usable_indices(target, "target");
  morton_sort(target, idx);
  auto d = std::make_shared<Data>();
  const Eigen::Vector3d mean = local_mean(target, idx);
  d->centre = target.origin + mean;
  d->extent_mm = extent_of(target, idx);
  const std::vector<Eigen::Vector3f> normals = normals_of(target, normal_neighbours);
  d->points.reserve(idx.size());
  d->normals.reserve(idx.size());
  for (size_t i : idx) {
    d->points.push_back((target.positions[i].cast<double>() - mean).cast<float>());
    const Eigen::Vector3f& n = normals[i];
    d->normals.push_back(n.allFinite() && n.norm() > 0.5f ? n.normalized()
                                                          : Eigen::Vector3f::Constant(NAN));
  }
  d->tree = std::make_unique<cloud::KdTree>(std::span<const Eigen::Vector3f>(d->points));
  if (neighbour_graph) build_neighbour_graph(*d);
  build_cell_grid(*d);
  data_ = std::move(d);
}

const Eigen::Vector3d& IcpTarget::centre() const { return data_->centre; }
size_t IcpTarget::size() const { return data_->points.size(); }
double IcpTarget::extent_mm() const { return data_->extent_mm; }

IcpSource prepare_source(const PointCloud& source, const Eigen::Vector3d& centre,
                         const IcpParams& p) {
  if (source.has_normals() && source.normals.size() != source.size()) {
    throw InputError("icp: source cloud has " + std::to_string(source.normals.size()) +
                     " normals for " + std::to_string(source.size()) + " points");
  }
  std::vector<size_t> idx = usable_indices(source, "source");
  IcpSource s;
  s.usable = idx.size();
  s.extent_mm = extent_of(source, idx);
  idx = subsample(std::move(idx), p.max_source_points, p.seed);
  morton_sort(source, idx);
  // origin - centre first: both may be ~1e7 mm, their difference is small and exact enough.
  const Eigen::Vector3d offset = source.origin - centre;
  s.points.reserve(idx.size());
  for (size_t i : idx) s.points.push_back(offset + source.positions[i].cast<double>());
  if (p.method == IcpMethod::Gicp) {
    const std::vector<Eigen::Vector3f> normals =
        source_normals(source, idx, s.usable, p.normal_neighbours);
    s.normals.reserve(idx.size());
    for (const Eigen::Vector3f& nf : normals) {
      const Eigen::Vector3d n = nf.cast<double>();
      s.normals.push_back(n.allFinite() && n.norm() > 0.5 ? n.normalized()
                                                          : Eigen::Vector3d::Constant(NAN));
    }
  }
  return s;
}

}  // namespace inspect3d::reg
