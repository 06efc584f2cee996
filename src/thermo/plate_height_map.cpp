// Height map of a simulated plate with its fiducial rings (plate_height_map.hpp).
#include "inspect3d/thermo/plate_height_map.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/format.hpp"

namespace inspect3d::thermo {
namespace {

/// Height above the table of the plate at plate point (x, y): front face plus foil.
double plate_height(const Plate& plate, double x, double y) {
  if (x < 0.0 || y < 0.0 || x > plate.width_mm || y > plate.height_mm) return 0.0;
  for (const Fiducial& f : plate.fiducials)
    if (f.covers(x, y)) return plate.thickness_mm + f.thickness_mm;
  return plate.thickness_mm;
}

void check(const Plate& plate, const HeightMapParams& p) {
  const std::string where = "plate height map";
  validate(plate, where + ": plate");
  if (!(p.pixel_mm >= 0.01 && p.pixel_mm <= 10.0))
    throw input_error(where, "pixel_mm", format_number(p.pixel_mm) + " not in 0.01 .. 10");
  if (!(p.margin_mm >= 0.0 && p.margin_mm < 1000.0) || !(p.noise_mm >= 0.0) ||
      !std::isfinite(p.rotation_rad) || !p.plate_origin_mm.allFinite())
    throw input_error(where, "margin_mm/noise_mm/pose", "must be finite, >= 0");
  if (p.samples_per_axis < 1 || p.samples_per_axis > 16)
    throw input_error(where, "samples_per_axis", "must be in 1 .. 16");
}

}  // namespace

Eigen::Vector2d PlateHeightMap::px_from_plate(const Eigen::Vector2d& plate_mm) const {
  return (scan_from_plate * plate_mm - origin_mm) / pixel_mm;
}

Eigen::Vector2d PlateHeightMap::plate_from_px(const Eigen::Vector2d& px) const {
  return scan_from_plate.inverse() * (origin_mm + pixel_mm * px);
}

Eigen::Vector3d PlateHeightMap::scan_point(const Eigen::Vector2d& px) const {
  const double x = std::clamp(px.x(), 0.0, height_mm.width - 1.0);
  const double y = std::clamp(px.y(), 0.0, height_mm.height - 1.0);
  const int x0 = std::min(static_cast<int>(x), std::max(0, height_mm.width - 2));
  const int y0 = std::min(static_cast<int>(y), std::max(0, height_mm.height - 2));
  const int x1 = std::min(x0 + 1, height_mm.width - 1), y1 = std::min(y0 + 1, height_mm.height - 1);
  const double ax = x - x0, ay = y - y0;
  const double z = (1 - ay) * ((1 - ax) * height_mm(x0, y0) + ax * height_mm(x1, y0)) +
                   ay * ((1 - ax) * height_mm(x0, y1) + ax * height_mm(x1, y1));
  const Eigen::Vector2d xy = origin_mm + pixel_mm * px;
  return {xy.x(), xy.y(), z};
}

PlateHeightMap plate_height_map(const Plate& plate, const HeightMapParams& p) {
  check(plate, p);
  PlateHeightMap m;
  m.pixel_mm = p.pixel_mm;
  m.scan_from_plate = Eigen::Translation2d(p.plate_origin_mm) * Eigen::Rotation2Dd(p.rotation_rad);
  Eigen::Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  for (const Eigen::Vector2d& corner :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(plate.width_mm, 0),
        Eigen::Vector2d(0, plate.height_mm), Eigen::Vector2d(plate.width_mm, plate.height_mm)}) {
    const Eigen::Vector2d s = m.scan_from_plate * corner;
    lo = lo.cwiseMin(s), hi = hi.cwiseMax(s);
  }
  m.origin_mm = lo - Eigen::Vector2d::Constant(p.margin_mm);
  const Eigen::Vector2d span = (hi - lo + Eigen::Vector2d::Constant(2 * p.margin_mm)) / p.pixel_mm;
  if (span.maxCoeff() > 20000.0)
    throw input_error("plate height map", "pixel_mm", "grid over 20000 px a side");
  const int w = static_cast<int>(std::ceil(span.x())) + 1,
            h = static_cast<int>(std::ceil(span.y())) + 1;
  m.height_mm = ImageF(w, h, 0.0f);
  m.plate_x_mm = ImageF(w, h, NAN);
  m.plate_y_mm = ImageF(w, h, NAN);
  const int s = p.samples_per_axis;
  tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y < r.end(); ++y) {
      // Per row its own generator (seed, row): the map does not depend on threads.
      std::seed_seq seq{p.seed, static_cast<unsigned>(y), 0x4d41u};
      std::mt19937_64 rng(seq);
      std::normal_distribution<double> noise(0.0, p.noise_mm);
      for (int x = 0; x < w; ++x) {
        double sum = 0.0;
        for (int j = 0; j < s; ++j)
          for (int i = 0; i < s; ++i) {
            const Eigen::Vector2d q =
                m.plate_from_px({x - 0.5 + (i + 0.5) / s, y - 0.5 + (j + 0.5) / s});
            sum += plate_height(plate, q.x(), q.y());
          }
        m.height_mm(x, y) = static_cast<float>(sum / (s * s) + (p.noise_mm > 0 ? noise(rng) : 0.0));
        const Eigen::Vector2d q = m.plate_from_px({double(x), double(y)});
        if (q.x() >= 0 && q.y() >= 0 && q.x() <= plate.width_mm && q.y() <= plate.height_mm)
          m.plate_x_mm(x, y) = static_cast<float>(q.x()),
                          m.plate_y_mm(x, y) = static_cast<float>(q.y());
      }
    }
  });
  for (const Fiducial& f : plate.fiducials)
    m.fiducial_px.push_back(m.px_from_plate({f.x_mm, f.y_mm}));
  return m;
}

}  // namespace inspect3d::thermo
