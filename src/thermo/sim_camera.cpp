// The simulated IR camera (sim_camera.hpp).
#include "inspect3d/thermo/sim_camera.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>

namespace inspect3d::thermo {
namespace {

using Weights = std::vector<std::pair<std::uint32_t, float>>;

double emissivity_at(const Plate& plate, double x, double y) {
  for (const Fiducial& f : plate.fiducials)
    if (f.covers(x, y)) return f.emissivity;
  return plate.emissivity;
}

/// Bilinear weights of the cell centres around (x, y), scaled by w, appended to `out`.
void bilinear(const ConductionGrid& g, double x, double y, double w, Weights& out) {
  const double fx = std::clamp(x / g.dx_mm - 0.5, 0.0, g.nx - 1.0);
  const double fy = std::clamp(y / g.dy_mm - 0.5, 0.0, g.ny - 1.0);
  const int x0 = std::min(static_cast<int>(fx), std::max(0, g.nx - 2));
  const int y0 = std::min(static_cast<int>(fy), std::max(0, g.ny - 2));
  const int x1 = std::min(x0 + 1, g.nx - 1), y1 = std::min(y0 + 1, g.ny - 1);
  const double ax = fx - x0, ay = fy - y0;
  const auto col = [&](int ix, int iy) { return static_cast<std::uint32_t>(iy * g.nx + ix); };
  out.push_back({col(x0, y0), static_cast<float>(w * (1 - ax) * (1 - ay))});
  out.push_back({col(x1, y0), static_cast<float>(w * ax * (1 - ay))});
  out.push_back({col(x0, y1), static_cast<float>(w * (1 - ax) * ay)});
  out.push_back({col(x1, y1), static_cast<float>(w * ax * ay)});
}

/// One pixel's weights, duplicates merged.
Weights pixel_weights(const ConductionGrid& g, const Plate& plate, const PosedDevice& cam, int u,
                      int v, int samples) {
  Weights w;
  const double share = 1.0 / (samples * samples);
  for (int j = 0; j < samples; ++j)
    for (int i = 0; i < samples; ++i) {
      double x = 0.0, y = 0.0;
      const double su = u - 0.5 + (i + 0.5) / samples, sv = v - 0.5 + (j + 0.5) / samples;
      if (!hit_front_plane(cam, su, sv, x, y)) continue;
      if (x < 0.0 || y < 0.0 || x > plate.width_mm || y > plate.height_mm) continue;
      bilinear(g, x, y, share * emissivity_at(plate, x, y) / plate.emissivity, w);
    }
  std::sort(w.begin(), w.end());
  Weights merged;
  for (const auto& e : w) {
    if (!merged.empty() && merged.back().first == e.first)
      merged.back().second += e.second;
    else if (e.second != 0.0f)
      merged.push_back(e);
  }
  return merged;
}

}  // namespace

PosedDevice ir_camera(const Plate& plate, const IrCameraParams& p) {
  if (p.use_device) return p.device;
  PosedDevice cam;
  cam.model.width = p.width;
  cam.model.height = p.height;
  const double m = 2.0 * p.view_margin_mm;
  const double f =
      p.distance_mm * std::max(p.width / (plate.width_mm - m), p.height / (plate.height_mm - m));
  cam.model.K << f, 0, 0.5 * (p.width - 1), 0, f, 0.5 * (p.height - 1), 0, 0, 1;
  const Eigen::Vector3d target(0.5 * plate.width_mm, 0.5 * plate.height_mm, 0.0);
  cam.dev_from_world =
      look_at(target - Eigen::Vector3d(0, 0, p.distance_mm), target, Eigen::Vector3d(0, 1, 0));
  return cam;
}

bool hit_front_plane(const PosedDevice& cam, double u, double v, double& x, double& y) {
  Eigen::Vector3d origin, dir;
  cam.ray_world(Eigen::Vector2d(u, v), origin, dir);
  if (std::abs(dir.z()) < 1e-12) return false;
  const double s = -origin.z() / dir.z();
  if (s <= 0.0) return false;
  x = origin.x() + s * dir.x();
  y = origin.y() + s * dir.y();
  return true;
}

IrCameraSampler::IrCameraSampler(const ConductionGrid& grid, const Plate& plate,
                                 const PosedDevice& cam, int samples)
    : width_(cam.model.width), height_(cam.model.height) {
  std::vector<Weights> rows(static_cast<size_t>(width_) * height_);
  tbb::parallel_for(tbb::blocked_range<int>(0, height_), [&](const tbb::blocked_range<int>& r) {
    for (int v = r.begin(); v < r.end(); ++v)
      for (int u = 0; u < width_; ++u)
        rows[static_cast<size_t>(v) * width_ + u] = pixel_weights(grid, plate, cam, u, v, samples);
  });
  start_.reserve(rows.size() + 1);
  start_.push_back(0);
  for (const Weights& w : rows) {
    for (const auto& [c, wt] : w) columns_.push_back(c), weights_.push_back(wt);
    start_.push_back(static_cast<std::uint32_t>(columns_.size()));
  }
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  const double cu = 0.5 * (width_ - 1), cv = 0.5 * (height_ - 1);
  if (hit_front_plane(cam, cu, cv, x0, y0) && hit_front_plane(cam, cu + 1, cv, x1, y1))
    pixel_mm_ = std::hypot(x1 - x0, y1 - y0);
}

void IrCameraSampler::render(const std::vector<double>& rise, double ambient_k,
                             float* frame) const {
  tbb::parallel_for(tbb::blocked_range<int>(0, height_), [&](const tbb::blocked_range<int>& r) {
    for (size_t p = static_cast<size_t>(r.begin()) * width_;
         p < static_cast<size_t>(r.end()) * width_; ++p) {
      double sum = 0.0;
      for (std::uint32_t e = start_[p]; e < start_[p + 1]; ++e)
        sum += weights_[e] * rise[columns_[e]];
      frame[p] = static_cast<float>(ambient_k + sum);
    }
  });
}

void add_netd_noise(std::vector<float>& values, size_t frame_pixels, double netd_k, unsigned seed) {
  if (netd_k <= 0.0 || frame_pixels == 0) return;
  const size_t frames = values.size() / frame_pixels;
  tbb::parallel_for(size_t{0}, frames, [&](size_t k) {
    std::seed_seq seq{seed, static_cast<unsigned>(k), 0x7e1au};
    std::mt19937_64 rng(seq);
    std::normal_distribution<double> noise(0.0, netd_k);
    float* f = values.data() + k * frame_pixels;
    for (size_t p = 0; p < frame_pixels; ++p) f[p] += static_cast<float>(noise(rng));
  });
}

}  // namespace inspect3d::thermo
