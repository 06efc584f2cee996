// Pictures of the colour-mapped part: the reference mesh ray-cast with Embree (each hit coloured
// by the nearest measured point), or, for a cloud reference, the measured points splatted into a
// z-buffer. Orthographic cameras (OrthoView), Lambert shading with a light at the camera.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "inspect/report_painter.hpp"

namespace inspect3d::inspect {
namespace {

constexpr Rgb kBackground{255, 255, 255};
constexpr float kInf = std::numeric_limits<float>::infinity();
/// Lambert with a headlight: ambient share so faces seen edge-on stay readable.
constexpr double kAmbient = 0.3;

Rgb shade(const Rgb& c, double cos_angle) {
  const double f = kAmbient + (1.0 - kAmbient) * std::clamp(std::abs(cos_angle), 0.0, 1.0);
  return {std::uint8_t(std::lround(c[0] * f)), std::uint8_t(std::lround(c[1] * f)),
          std::uint8_t(std::lround(c[2] * f))};
}

Eigen::Vector3d right_of(const OrthoView& v) { return v.direction.cross(v.up).normalized(); }

/// Median nearest-neighbour distance over up to 2000 evenly strided points with a deviation.
double median_spacing(const PointCloud& cloud, const std::vector<std::uint8_t>& mask,
                      const cloud::KdTree& tree) {
  if (tree.size() < 2) return 1.0;
  std::vector<double> d;
  const size_t stride = std::max<size_t>(1, cloud.size() / 2000);
  cloud::Neighbor nb[2];
  for (size_t i = 0; i < cloud.size(); i += stride) {
    if (!mask[i] || tree.knn(cloud.positions[i], 2, nb) < 2) continue;
    d.push_back(std::sqrt(double(nb[1].dist_sq)));
  }
  if (d.empty()) return 1.0;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return std::max(d[d.size() / 2], 1e-6);
}

}  // namespace

Eigen::Vector2d OrthoView::project(const Eigen::Vector3d& p, int size_px) const {
  const double pix = 2.0 * half_width_mm / size_px;
  const Eigen::Vector3d q = p - centre;
  const double half = (size_px - 1) / 2.0;
  return {half + q.dot(right_of(*this)) / pix, half - q.dot(up) / pix};
}

DeviationPainter::Impl::Impl(const InspectionResult& r, const InspectionReference& ref,
                             const InspectParams& p, const ColourMap& c)
    : result(r), params(p), colours(c) {
  const PointCloud& cloud = r.combined;
  const ScalarField* dev = cloud.scalar("deviation");
  with_deviation.assign(cloud.size(), 0);
  point_colour.assign(cloud.size(), ColourMap::kNoDeviation);
  abs_deviation.assign(cloud.size(), 0.0f);
  Eigen::AlignedBox3d box;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.is_valid(i)) continue;
    const Eigen::Vector3d w = cloud.origin + cloud.positions[i].cast<double>();
    box.extend(w);
    if (dev == nullptr || !std::isfinite(dev->values[i])) continue;
    with_deviation[i] = 1;
    abs_deviation[i] = std::abs(dev->values[i]);
    point_colour[i] = colours(dev->values[i], band_at(p, w));
  }
  tree = std::make_unique<cloud::KdTree>(cloud.positions, with_deviation);
  spacing_mm = median_spacing(cloud, with_deviation, *tree);
  if (ref.mesh && !ref.mesh->empty()) {
    scene.meshes.push_back({"reference", *ref.mesh, sim::Material{}});
    caster = std::make_unique<sim::Raycaster>(scene);
    box = ref.mesh->bounds().cast<double>();
  }
  if (!box.isEmpty()) {
    centre = box.center();
    radius_mm = std::max(0.5 * box.diagonal().norm(), 1e-3);
  }
}

Rgb DeviationPainter::Impl::colour_near(const Eigen::Vector3d& p) const {
  // A measured point lies |deviation| off the nominal surface, so it still represents p when it
  // is within 2 spacings laterally plus its own deviation; among the 6 nearest the one with the
  // least excess distance wins (a dent's floor, not its rim, colours the dent).
  constexpr int kK = 6;
  cloud::Neighbor nb[kK];
  const Eigen::Vector3f q = (p - result.combined.origin).cast<float>();
  const int n = tree->knn(q, kK, nb);
  double best = std::numeric_limits<double>::infinity();
  Rgb colour = ColourMap::kNoDeviation;
  for (int k = 0; k < n; ++k) {
    const double excess = std::sqrt(double(nb[k].dist_sq)) - abs_deviation[nb[k].index];
    if (excess <= 2.0 * spacing_mm && excess < best) {
      best = excess;
      colour = point_colour[nb[k].index];
    }
  }
  return colour;
}

RenderedPicture DeviationPainter::Impl::render(const OrthoView& view, int size_px) const {
  return caster ? raycast(view, size_px) : splat(view, size_px);
}

RenderedPicture DeviationPainter::Impl::raycast(const OrthoView& view, int size) const {
  RenderedPicture out;
  out.picture.width = out.picture.height = size;
  out.picture.pixels.assign(size_t(size) * size, kBackground);
  out.depth.assign(size_t(size) * size, kInf);
  const Eigen::Vector3d right = right_of(view);
  const double pix = 2.0 * view.half_width_mm / size, half = (size - 1) / 2.0;
  tbb::parallel_for(tbb::blocked_range<int>(0, size), [&](const tbb::blocked_range<int>& rows) {
    Eigen::Vector3d origins[sim::kPacketSize], dirs[sim::kPacketSize];
    sim::SurfaceHit hits[sim::kPacketSize];
    for (int y = rows.begin(); y < rows.end(); ++y) {
      for (int x0 = 0; x0 < size; x0 += sim::kPacketSize) {
        const int count = std::min(sim::kPacketSize, size - x0);
        for (int k = 0; k < count; ++k) {
          origins[k] = view.centre + right * ((x0 + k - half) * pix) +
                       view.up * ((half - y) * pix) - view.direction * view.near_mm;
          dirs[k] = view.direction;
        }
        caster->intersect_packet(count, origins, dirs, hits, true);
        for (int k = 0; k < count; ++k) {
          if (!hits[k].hit()) continue;
          const size_t i = size_t(y) * size + x0 + k;
          out.picture.pixels[i] =
              shade(colour_near(hits[k].point), hits[k].normal.dot(view.direction));
          out.depth[i] = float(hits[k].t - view.near_mm);
        }
      }
    }
  });
  return out;
}

RenderedPicture DeviationPainter::Impl::splat(const OrthoView& view, int size) const {
  RenderedPicture out;
  out.picture.width = out.picture.height = size;
  out.picture.pixels.assign(size_t(size) * size, kBackground);
  out.depth.assign(size_t(size) * size, kInf);
  const PointCloud& cloud = result.combined;
  const double pix = 2.0 * view.half_width_mm / size;
  // Discs of ~1.5 spacings close the gaps between neighbours without blurring small defects.
  const int r = std::clamp(int(std::ceil(0.75 * spacing_mm / pix)), 0, 6);
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.is_valid(i)) continue;
    const Eigen::Vector3d w = cloud.origin + cloud.positions[i].cast<double>();
    const float depth = float((w - view.centre).dot(view.direction));
    if (depth < -view.near_mm) continue;  // behind the camera's start plane
    const Eigen::Vector2d uv = view.project(w, size);
    const int cx = int(std::lround(uv.x())), cy = int(std::lround(uv.y()));
    const double cos_angle =
        cloud.has_normals() ? cloud.normals[i].cast<double>().dot(view.direction) : 1.0;
    const Rgb c = shade(point_colour[i], cos_angle);
    for (int y = std::max(0, cy - r); y <= std::min(size - 1, cy + r); ++y) {
      for (int x = std::max(0, cx - r); x <= std::min(size - 1, cx + r); ++x) {
        const size_t k = size_t(y) * size + x;
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) > r * r || depth >= out.depth[k]) continue;
        out.depth[k] = depth;
        out.picture.pixels[k] = c;
      }
    }
  }
  return out;
}

}  // namespace inspect3d::inspect
