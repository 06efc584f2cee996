// Camera-projector triangulation of a whole ProjectorMap: the pixel loop (oneTBB over rows) and
// the organized output cloud. The per-ray math is in triangulation_solver.hpp.
#include "inspect3d/sl/triangulation.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "sl/triangulation_solver.hpp"

namespace inspect3d::sl {

namespace {

template <typename Body>
void for_each_row(int height, int threads, const Body& body) {
  const auto loop = [&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& r) {
      for (int y = r.begin(); y != r.end(); ++y) body(y);
    });
  };
  if (threads > 0) {
    tbb::task_arena arena(threads);
    arena.execute(loop);
  } else {
    loop();
  }
}

// Per-row counters, indexed by RayReject (None = triangulated), plus decoded pixels.
using RowCounts = std::array<size_t, 6>;
constexpr size_t kDecoded = 5;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();

struct OutputFields {
  Eigen::Vector3f* positions;
  std::uint8_t* valid;
  float* uncertainty;
  float* texture;
  float* sigma_up;
  float* sigma_vp;  // nullptr when vp is not used
};

// Sizes `cloud` as an organized w x h grid with exactly the fields triangulate() fills, keeping
// its buffers when they already have the right size: the pixel loop writes every element, so a
// reused cloud costs no allocation, page faults or clearing.
OutputFields prepare_cloud(PointCloud& cloud, int w, int h, bool with_vp) {
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
  cloud.width = w;
  cloud.height = h;
  cloud.positions.resize(n);
  cloud.valid.resize(n);
  cloud.normals.clear();
  cloud.colors.clear();
  std::vector<std::string> names{"uncertainty", "texture", "sigma_up_px"};
  if (with_vp) names.push_back("sigma_vp_px");
  std::vector<ScalarField> fields(names.size());
  for (size_t k = 0; k < names.size(); ++k) {
    fields[k].name = names[k];
    if (ScalarField* old = cloud.scalar(names[k])) fields[k].values.swap(old->values);
    fields[k].values.resize(n);
  }
  cloud.scalars = std::move(fields);
  return {cloud.positions.data(),         cloud.valid.data(),
          cloud.scalars[0].values.data(), cloud.scalars[1].values.data(),
          cloud.scalars[2].values.data(), with_vp ? cloud.scalars[3].values.data() : nullptr};
}

template <typename T>
bool usable(const Image<T>& img, int w, int h) {
  return img.same_size(w, h);
}

std::string status_of(const TriangulationStats& s, const ProjectorMap& map) {
  if (s.triangulated > 0) return {};
  if (s.decoded == 0) return map.empty_reason();
  return "no pixel triangulated (" + std::to_string(s.decoded) +
         " decoded: " + std::to_string(s.parallel) + " rays parallel to the coded planes, " +
         std::to_string(s.out_of_range) + " out of range, " + std::to_string(s.not_converged) +
         " not converged, " + std::to_string(s.too_uncertain) + " too uncertain)";
}

}  // namespace

CameraRays make_camera_rays(const PinholeModel& camera, int threads) {
  CameraRays rays;
  rays.model = camera;
  const size_t n = static_cast<size_t>(camera.width) * static_cast<size_t>(camera.height);
  rays.dx.resize(n);
  rays.dy.resize(n);
  rays.dz.resize(n);
  for_each_row(camera.height, threads, [&](int y) {
    for (int x = 0; x < camera.width; ++x) {
      const size_t i = static_cast<size_t>(y) * camera.width + x;
      const Eigen::Vector3d d = camera.ray({x, y}).normalized();
      rays.dx[i] = d.x();
      rays.dy[i] = d.y();
      rays.dz[i] = d.z();
    }
  });
  return rays;
}

namespace {

// What the pixel loop needs, resolved once per call.
struct LoopSetup {
  bool use_u, use_v, have_sigma_u, have_sigma_v, have_texture, to_world;
  Eigen::Matrix3d R_pc;  // proj_from_cam rotation
  Eigen::Vector3d o;     // camera centre in the projector frame
  Eigen::Matrix3d R_wc;  // world_from_cam
  Eigen::Vector3d c_w;
};

LoopSetup setup_loop(const ProjectorMap& map, const PosedDevice& camera,
                     const PosedDevice& projector, const TriangulationParams& params) {
  const int w = map.width, h = map.height;
  LoopSetup s;
  s.use_u = map.has_up && usable(map.up, w, h);
  s.use_v = map.has_vp && params.use_vp && usable(map.vp, w, h);
  s.have_sigma_u = usable(map.sigma_up, w, h);
  s.have_sigma_v = usable(map.sigma_vp, w, h);
  s.have_texture = usable(map.texture, w, h);
  s.to_world = params.frame == CloudFrame::World;
  const Eigen::Isometry3d world_from_cam = camera.dev_from_world.inverse();
  const Eigen::Isometry3d proj_from_cam = projector.dev_from_world * world_from_cam;
  s.R_pc = proj_from_cam.linear();
  s.o = proj_from_cam.translation();
  s.R_wc = world_from_cam.linear();
  s.c_w = world_from_cam.translation();
  return s;
}

void clear_row(const OutputFields& out, size_t begin, size_t end) {
  std::fill(out.positions + begin, out.positions + end, Eigen::Vector3f::Zero());
  std::fill(out.valid + begin, out.valid + end, std::uint8_t{0});
  std::fill(out.uncertainty + begin, out.uncertainty + end, 0.0f);
  std::fill(out.texture + begin, out.texture + end, 0.0f);
  std::fill(out.sigma_up + begin, out.sigma_up + end, 0.0f);
  if (out.sigma_vp) std::fill(out.sigma_vp + begin, out.sigma_vp + end, 0.0f);
}

// Solves a full batch and writes its points.
void flush(detail::RayBatch& b, const ProjectorMap& map, const CameraRays& rays, const LoopSetup& s,
           const detail::ProjectorIntrinsics& P, const detail::SolverLimits& L,
           const OutputFields& out, RowCounts& c) {
  if (b.n == 0) return;
  detail::solve_batch(s.o, P, L, b);
  for (int k = 0; k < b.n; ++k) {
    ++c[static_cast<size_t>(b.reject[k])];
    if (b.reject[k] != RayReject::None) continue;
    const size_t i = b.index[k];
    const Eigen::Vector3d p_cam = b.t[k] * Eigen::Vector3d(rays.dx[i], rays.dy[i], rays.dz[i]);
    out.positions[i] = (s.to_world ? Eigen::Vector3d(s.R_wc * p_cam + s.c_w) : p_cam).cast<float>();
    out.valid[i] = 1;
    out.uncertainty[i] = static_cast<float>(b.sigma_t[k]);
    out.sigma_up[i] = s.have_sigma_u ? map.sigma_up.pixels[i] : kNaNf;
    if (out.sigma_vp) out.sigma_vp[i] = s.have_sigma_v ? map.sigma_vp.pixels[i] : kNaNf;
    if (s.have_texture) out.texture[i] = map.texture.pixels[i];
  }
  b.n = 0;
}

// One row of the map: valid pixels are gathered into batches; every element of the row is
// written (zeros where no point), so reused buffers need no clearing.
void triangulate_row(int y, const ProjectorMap& map, const CameraRays& rays, const LoopSetup& s,
                     const detail::ProjectorIntrinsics& P, const detail::SolverLimits& L,
                     const OutputFields& out, RowCounts& c) {
  const size_t row0 = static_cast<size_t>(y) * map.width, row1 = row0 + map.width;
  clear_row(out, row0, row1);
  detail::RayBatch b;
  for (size_t i = row0; i < row1; ++i) {
    if (!map.valid.pixels[i]) continue;
    ++c[kDecoded];
    ProjectorObservation obs;
    if (s.use_u) {
      obs.up = map.up.pixels[i];
      obs.sigma_up = s.have_sigma_u ? map.sigma_up.pixels[i] : kNaN;
    }
    if (s.use_v) {
      obs.vp = map.vp.pixels[i];
      obs.sigma_vp = s.have_sigma_v ? map.sigma_vp.pixels[i] : kNaN;
    }
    const Eigen::Vector3d d_cam(rays.dx[i], rays.dy[i], rays.dz[i]);
    if (!b.push(s.R_pc * d_cam, obs, i)) {
      ++c[static_cast<size_t>(RayReject::Parallel)];  // no usable coordinate: no constraint
      continue;
    }
    if (b.n == detail::kBatch) flush(b, map, rays, s, P, L, out, c);
  }
  flush(b, map, rays, s, P, L, out, c);
}

// Up only (the common one-axis capture): the ray meets the plane n_up . X = 0 of triangulation.hpp
// in closed form, exact for a distortion-free projector; with distortion that is the start of a
// 1-D Newton (refine_up_distorted). The RayBatch solver, built for two axes, was mostly overhead
// here (2x slower; bench/triangulate_bench.cpp). Every output element is written once. The
// formulas are intersect_planes + finish with one axis, with the ray rotation folded into the
// plane: n . (R_pc d) = (R_pc^T n) . d and
// R_pc^T n = g - up h (g = R_pc^T (fx, s, cx), h = R_pc^T e_z), so per pixel
//   b = n.d = g.d - up h.d,  t = -(n.o) / b,  z = o_z + t h.d,
//   sigma_t = 1 / sqrt(w b^2 / z^2) = sigma_up |z| / |b|   (w = 1 / sigma_up^2).
struct UpPlane {
  Eigen::Vector3d g, h;
  double no0, o_z, nu_xy2, cx;  // n.o = no0 - up o_z; |n|^2 = nu_xy2 + (cx - up)^2
  UpPlane(const LoopSetup& s, const detail::ProjectorIntrinsics& P)
      : g(s.R_pc.transpose() * Eigen::Vector3d(P.fx, P.skew, P.cx)),
        h(s.R_pc.row(2).transpose()),
        no0(P.fx * s.o.x() + P.skew * s.o.y() + P.cx * s.o.z()),
        o_z(s.o.z()),
        nu_xy2(P.fx * P.fx + P.skew * P.skew),
        cx(P.cx) {}
};

// Pass 1 of triangulate_row_up_only over pixels [i0, i0 + n): the arithmetic only, branch-free
// so that it vectorizes (two divisions per pixel dominate; a scalar loop ran into their latency).
void solve_up_plane_chunk(size_t i0, int n, const ProjectorMap& map, const CameraRays& rays,
                          const UpPlane& pl, double sin2_min, detail::UpChunk& ch) {
  const float* up_row = map.up.pixels.data() + i0;
  const double *dx = rays.dx.data() + i0, *dy = rays.dy.data() + i0, *dz = rays.dz.data() + i0;
  // Locals, so the compiler need not reload them after each store into `ch` (aliasing).
  const double hx = pl.h.x(), hy = pl.h.y(), hz = pl.h.z(), gx = pl.g.x(), gy = pl.g.y();
  const double gz = pl.g.z(), cx = pl.cx, nu_xy2 = pl.nu_xy2, no0 = pl.no0, o_z = pl.o_z;
  for (int k = 0; k < n; ++k) {
    const double up = up_row[k];
    const double hd = hx * dx[k] + hy * dy[k] + hz * dz[k];
    const double b = gx * dx[k] + gy * dy[k] + gz * dz[k] - up * hd;
    const double nz = cx - up;
    ch.angle_ok[k] = b * b >= sin2_min * (nu_xy2 + nz * nz);  // 0 for NaN up
    const double t = -(no0 - up * o_z) / b;
    const double z = o_z + t * hd;
    ch.t[k] = t;
    ch.z[k] = z;
    ch.dt_du[k] = std::abs(z) / std::abs(b);
    ch.converged[k] = 1.0;  // exact without distortion
  }
}

// Projector-frame directions of the chunk's rays, for the distortion Newton.
void rotate_chunk(size_t i0, int n, const CameraRays& rays, const Eigen::Matrix3d& R, double* dx,
                  double* dy, double* dz) {
  const double *cx = rays.dx.data() + i0, *cy = rays.dy.data() + i0, *cz = rays.dz.data() + i0;
  const double r00 = R(0, 0), r01 = R(0, 1), r02 = R(0, 2), r10 = R(1, 0), r11 = R(1, 1);
  const double r12 = R(1, 2), r20 = R(2, 0), r21 = R(2, 1), r22 = R(2, 2);
  for (int k = 0; k < n; ++k) {
    dx[k] = r00 * cx[k] + r01 * cy[k] + r02 * cz[k];
    dy[k] = r10 * cx[k] + r11 * cy[k] + r12 * cz[k];
    dz[k] = r20 * cx[k] + r21 * cy[k] + r22 * cz[k];
  }
}

void triangulate_row_up_only(int y, const ProjectorMap& map, const CameraRays& rays,
                             const LoopSetup& s, const UpPlane& pl,
                             const detail::ProjectorIntrinsics& P, const detail::SolverLimits& L,
                             const OutputFields& out, RowCounts& c) {
  const size_t row0 = static_cast<size_t>(y) * map.width, row1 = row0 + map.width;
  const float* sig = s.have_sigma_u ? map.sigma_up.pixels.data() : nullptr;
  detail::UpChunk ch;
  double dx[detail::UpChunk::kSize], dy[detail::UpChunk::kSize], dz[detail::UpChunk::kSize];
  for (size_t i0 = row0; i0 < row1; i0 += detail::UpChunk::kSize) {
    const int n = static_cast<int>(std::min<size_t>(detail::UpChunk::kSize, row1 - i0));
    solve_up_plane_chunk(i0, n, map, rays, pl, L.sin2_min_angle, ch);
    if (P.distorted) {
      rotate_chunk(i0, n, rays, s.R_pc, dx, dy, dz);
      detail::refine_up_distorted(s.o, P, L, n, dx, dy, dz, map.up.pixels.data() + i0, ch);
    }
    // Pass 2: classification (as finish() does) and the outputs, every element written once.
    for (int k = 0; k < n; ++k) {
      const size_t i = i0 + k;
      const bool decoded = map.valid.pixels[i] != 0;
      RayReject why = RayReject::Parallel;
      const double t = ch.t[k], z = ch.z[k];
      // No sigma map or a non-finite sigma: weight 1, uncertainty unknown (weight_of()).
      const double sigma_t =
          sig && std::isfinite(sig[i])
              ? std::max(std::abs(static_cast<double>(sig[i])), 1e-12) * ch.dt_du[k]
              : kNaN;
      if (ch.angle_ok[k] != 0.0)
        why = ch.converged[k] == 0.0                                ? RayReject::NotConverged
              : !(z > 1e-9 && t >= L.min_range && t <= L.max_range) ? RayReject::OutOfRange
              : sigma_t > L.max_sigma                               ? RayReject::TooUncertain
                                                                    : RayReject::None;
      c[kDecoded] += decoded;
      if (decoded) ++c[static_cast<size_t>(why)];
      const bool ok = decoded && why == RayReject::None;
      const Eigen::Vector3d p_cam = t * Eigen::Vector3d(rays.dx[i], rays.dy[i], rays.dz[i]);
      const Eigen::Vector3d p = s.to_world ? Eigen::Vector3d(s.R_wc * p_cam + s.c_w) : p_cam;
      out.positions[i] = ok ? Eigen::Vector3f(p.cast<float>()) : Eigen::Vector3f::Zero();
      out.valid[i] = ok;
      out.uncertainty[i] = ok ? static_cast<float>(sigma_t) : 0.0f;
      out.sigma_up[i] = ok ? (sig ? sig[i] : kNaNf) : 0.0f;
      out.texture[i] = ok && s.have_texture ? map.texture.pixels[i] : 0.0f;
    }
  }
}

TriangulationStats sum_counts(const std::vector<RowCounts>& counts) {
  TriangulationStats st;
  for (const RowCounts& c : counts) {
    st.decoded += c[kDecoded];
    st.triangulated += c[static_cast<size_t>(RayReject::None)];
    st.parallel += c[static_cast<size_t>(RayReject::Parallel)];
    st.out_of_range += c[static_cast<size_t>(RayReject::OutOfRange)];
    st.not_converged += c[static_cast<size_t>(RayReject::NotConverged)];
    st.too_uncertain += c[static_cast<size_t>(RayReject::TooUncertain)];
  }
  return st;
}

}  // namespace

void triangulate(const ProjectorMap& map, const PosedDevice& camera, const PosedDevice& projector,
                 const CameraRays& rays, const TriangulationParams& params,
                 TriangulationResult& result) {
  const int w = map.width, h = map.height;
  if (rays.model.width != w || rays.model.height != h || camera.model.width != w ||
      camera.model.height != h || rays.size() != static_cast<size_t>(w) * h)
    throw std::invalid_argument("triangulate: projector map, camera and rays differ in size");
  if (!usable(map.valid, w, h)) throw std::invalid_argument("triangulate: map.valid has no pixels");
  const LoopSetup s = setup_loop(map, camera, projector, params);
  const OutputFields out = prepare_cloud(result.cloud, w, h, s.use_v);
  result.stats = {};
  if (!s.use_u && !s.use_v) {
    std::fill(result.cloud.valid.begin(), result.cloud.valid.end(), 0);
    result.stats.decoded = map.count_valid();
    result.status = "the projector map has no decoded axis to triangulate with";
    return;
  }
  const detail::ProjectorIntrinsics P(projector.model);
  const detail::SolverLimits L(params);
  std::vector<RowCounts> counts(static_cast<size_t>(h), RowCounts{});
  if (s.use_u && !s.use_v) {  // one axis: closed form, plus a 1-D Newton with distortion
    const UpPlane plane(s, P);
    for_each_row(h, params.threads, [&](int y) {
      triangulate_row_up_only(y, map, rays, s, plane, P, L, out, counts[static_cast<size_t>(y)]);
    });
  } else {
    for_each_row(h, params.threads, [&](int y) {
      triangulate_row(y, map, rays, s, P, L, out, counts[static_cast<size_t>(y)]);
    });
  }
  result.stats = sum_counts(counts);
  result.status = status_of(result.stats, map);
}

TriangulationResult triangulate(const ProjectorMap& map, const PosedDevice& camera,
                                const PosedDevice& projector, const CameraRays& rays,
                                const TriangulationParams& params) {
  TriangulationResult result;
  triangulate(map, camera, projector, rays, params, result);
  return result;
}

TriangulationResult triangulate(const ProjectorMap& map, const PosedDevice& camera,
                                const PosedDevice& projector, const TriangulationParams& params) {
  return triangulate(map, camera, projector, make_camera_rays(camera.model, params.threads),
                     params);
}

}  // namespace inspect3d::sl
