#include "inspect3d/sim/mesh_distance.hpp"

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "inspect3d/core/error.hpp"

namespace inspect3d::sim {

TrianglePoint closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                  const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Voronoi regions of the vertices, then edges, then the face (Ericson 5.1.5).
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {a, 4};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {b, 5};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return {a + d1 / (d1 - d3) * ab, 1};
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {c, 6};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return {a + d2 / (d2 - d6) * ac, 3};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return {b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b), 2};
  const double denom = 1.0 / (va + vb + vc);
  return {a + ab * (vb * denom) + ac * (vc * denom), 0};
}

struct MeshDistance::Impl {
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> tri;
  std::vector<Eigen::Vector3d> face_normal;    ///< unit (zero for degenerate faces)
  std::vector<Eigen::Vector3d> vertex_normal;  ///< angle-weighted pseudo-normals
  std::unordered_map<std::uint64_t, Eigen::Vector3d> edge_normal;  ///< sum of adjacent faces
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
  static std::uint64_t edge_key(int i, int j) {
    const auto lo = static_cast<std::uint64_t>(std::min(i, j)),
               hi = static_cast<std::uint64_t>(std::max(i, j));
    return lo << 32 | hi;
  }
};

namespace {

struct QueryState {
  const MeshDistance::Impl* impl = nullptr;
  Eigen::Vector3d p;
  ClosestPoint best;
  int feature = 0;
  double slack = 0.0;
};

bool query_triangle(RTCPointQueryFunctionArguments* args) {
  auto* s = static_cast<QueryState*>(args->userPtr);
  const auto& t = s->impl->tri[args->primID];
  const auto& v = s->impl->v;
  const TrianglePoint c = closest_on_triangle(s->p, v[t[0]], v[t[1]], v[t[2]]);
  const double d = (c.point - s->p).norm();
  if (!(d < s->best.distance)) return false;
  s->best.distance = d;
  s->best.point = c.point;
  s->best.triangle = args->primID;
  s->feature = c.feature;
  // Embree culls in float: keep a margin of a few float steps of the query point, so a triangle
  // that is closer in double but a rounding step farther in float is still visited.
  args->query->radius = static_cast<float>(d * (1.0 + 1e-6) + s->slack);
  return true;
}

Eigen::Vector3d pseudo_normal(const MeshDistance::Impl& m, std::uint32_t tri, int feature) {
  const auto& t = m.tri[tri];
  if (feature == 0) return m.face_normal[tri];
  if (feature >= 4) return m.vertex_normal[static_cast<size_t>(t[feature - 4])];
  const int i = t[feature - 1], j = t[feature % 3];
  const auto it = m.edge_normal.find(MeshDistance::Impl::edge_key(i, j));
  return it == m.edge_normal.end() ? m.face_normal[tri] : it->second;
}

}  // namespace

MeshDistance::MeshDistance(const TriangleMesh& mesh, const RaycasterOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  if (mesh.triangles.empty()) throw InputError("mesh distance: the mesh has no triangles");
  m.v.reserve(mesh.vertices.size());
  for (const auto& x : mesh.vertices) m.v.push_back(x.cast<double>());
  m.tri = mesh.triangles;
  m.face_normal.assign(m.tri.size(), Eigen::Vector3d::Zero());
  m.vertex_normal.assign(m.v.size(), Eigen::Vector3d::Zero());
  for (size_t f = 0; f < m.tri.size(); ++f) {
    const auto& t = m.tri[f];
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || static_cast<size_t>(t[k]) >= m.v.size())
        throw InputError("mesh distance: triangle " + std::to_string(f) + " references vertex " +
                         std::to_string(t[k]) + " of " + std::to_string(m.v.size()));
    const Eigen::Vector3d n = (m.v[t[1]] - m.v[t[0]]).cross(m.v[t[2]] - m.v[t[0]]);
    if (n.norm() > 0) m.face_normal[f] = n.normalized();
    for (int k = 0; k < 3; ++k) {
      // Angle-weighted vertex pseudo-normal: each face contributes its normal times its angle
      // at the vertex (Baerentzen & Aanaes 2005, eq. 3).
      const Eigen::Vector3d e1 = m.v[t[(k + 1) % 3]] - m.v[t[k]];
      const Eigen::Vector3d e2 = m.v[t[(k + 2) % 3]] - m.v[t[k]];
      const double angle = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
      m.vertex_normal[static_cast<size_t>(t[k])] += angle * m.face_normal[f];
      // try_emplace with an explicit zero: operator[] would leave an Eigen vector uninitialized.
      m.edge_normal.try_emplace(Impl::edge_key(t[k], t[(k + 1) % 3]), Eigen::Vector3d::Zero())
          .first->second += m.face_normal[f];
    }
  }
  const std::string config = embree_device_config(options);
  m.device = rtcNewDevice(config.empty() ? nullptr : config.c_str());
  if (m.device == nullptr) throw Error("Embree: cannot create a device");
  m.scene = rtcNewScene(m.device);
  RTCGeometry g = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.v.size()));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), m.tri.size()));
  if (vb == nullptr || ib == nullptr) throw Error("Embree: buffer allocation failed");
  for (size_t i = 0; i < mesh.vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) vb[3 * i + k] = mesh.vertices[i][k];
  for (size_t i = 0; i < m.tri.size(); ++i)
    for (int k = 0; k < 3; ++k) ib[3 * i + k] = static_cast<unsigned>(m.tri[i][k]);
  rtcCommitGeometry(g);
  rtcAttachGeometry(m.scene, g);
  rtcReleaseGeometry(g);
  rtcCommitScene(m.scene);
  if (rtcGetDeviceError(m.device) != RTC_ERROR_NONE) throw Error("Embree: scene build failed");
}

MeshDistance::~MeshDistance() = default;

ClosestPoint MeshDistance::closest(const Eigen::Vector3d& p, double max_distance) const {
  QueryState s;
  s.impl = impl_.get();
  s.p = p;
  if (!p.allFinite()) return s.best;
  s.slack = 4.0 * std::numeric_limits<float>::epsilon() * std::max(1.0, p.cwiseAbs().maxCoeff());
  RTCPointQuery q;
  q.x = static_cast<float>(p.x());
  q.y = static_cast<float>(p.y());
  q.z = static_cast<float>(p.z());
  q.time = 0.0f;
  q.radius = std::isfinite(max_distance) ? static_cast<float>(max_distance + s.slack)
                                         : std::numeric_limits<float>::infinity();
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  rtcPointQuery(impl_->scene, &q, &ctx, query_triangle, &s);
  if (!s.best.found() || s.best.distance > max_distance) return ClosestPoint{};
  const Eigen::Vector3d n = pseudo_normal(*impl_, s.best.triangle, s.feature);
  s.best.signed_distance = (p - s.best.point).dot(n) >= 0.0 ? s.best.distance : -s.best.distance;
  return s.best;
}

namespace {

// Z-order key of a point quantized to 2^21 steps per axis of the box [lo, lo + extent].
std::uint64_t z_order_key(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, double extent) {
  auto spread = [](double t) {
    auto x = static_cast<std::uint64_t>(std::clamp(t, 0.0, 1.0) * 2097151.0);
    x = (x | x << 32) & 0x1f00000000ffffULL;
    x = (x | x << 16) & 0x1f0000ff0000ffULL;
    x = (x | x << 8) & 0x100f00f00f00f00fULL;
    x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
    return (x | x << 2) & 0x1249249249249249ULL;
  };
  const Eigen::Vector3d t = (p - lo) / extent;
  return spread(t.x()) | spread(t.y()) << 1 | spread(t.z()) << 2;
}

// The indices of the finite points in Z-order (ties by index, so deterministic).
std::vector<std::uint32_t> z_order(std::span<const Eigen::Vector3d> points) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const auto& p : points)
    if (p.allFinite()) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double extent = std::max((hi - lo).maxCoeff(), 1e-9);
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
  keyed.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    if (points[i].allFinite())
      keyed.emplace_back(z_order_key(points[i], lo, extent), static_cast<std::uint32_t>(i));
  tbb::parallel_sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> order(keyed.size());
  for (size_t i = 0; i < keyed.size(); ++i) order[i] = keyed[i].second;
  return order;
}

}  // namespace

std::vector<ClosestPoint> MeshDistance::closest_all(std::span<const Eigen::Vector3d> points,
                                                    double max_distance,
                                                    QueryOrder query_order) const {
  std::vector<ClosestPoint> out(points.size());
  std::vector<std::uint32_t> order;
  if (query_order == QueryOrder::ZOrder) {
    order = z_order(points);
  } else {
    order.resize(points.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<std::uint32_t>(i);
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, order.size(), 1024),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t k = r.begin(); k != r.end(); ++k)
                        out[order[k]] = closest(points[order[k]], max_distance);
                    });
  return out;
}

}  // namespace inspect3d::sim
