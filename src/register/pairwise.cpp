#include "inspect3d/register/pairwise.hpp"

#include <chrono>

#include "inspect3d/core/error.hpp"

namespace inspect3d::reg {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void ensure_normals(View& v, const cloud::NormalParams& base) {
  if (v.cloud.has_normals()) return;
  cloud::NormalParams p = base;
  p.viewpoint = v.viewpoint();
  cloud::estimate_normals(v.cloud, p);
}

double bbox_diagonal(const PointCloud& c) {
  Eigen::AlignedBox3f box;
  for (size_t i = 0; i < c.size(); ++i)
    if (c.is_valid(i) && c.positions[i].allFinite()) box.extend(c.positions[i]);
  return box.isEmpty() ? 0.0 : static_cast<double>(box.diagonal().norm());
}

RegistrationResult texture_coarse(const View& source, const View& target, const PairwiseParams& p) {
  const ViewFeatures fs = extract_features(source.cloud, p.features);
  const ViewFeatures ft = extract_features(target.cloud, p.features);
  TextureCoarseParams tp = p.texture;
  if (tp.method == TexturePoseMethod::Epnp && !target.camera)
    tp.method = TexturePoseMethod::Kabsch3d;
  const PosedDevice cam = target.camera ? *target.camera : PosedDevice{};
  return coarse_from_texture(fs, ft, cam, tp).registration;
}

RegistrationResult geometry_coarse(View& source, View& target, const PairwiseParams& p) {
  ensure_normals(source, p.normals);
  ensure_normals(target, p.normals);
  GeometryCoarseParams gp = p.geometry;
  if (!(gp.voxel_mm > 0.0f)) {
    const double d = bbox_diagonal(source.cloud);
    if (!(d > 0.0)) throw InputError(source.name + ": the cloud has no extent for the FPFH voxel");
    gp.voxel_mm = static_cast<float>(d * p.geometry_voxel_fraction);
  }
  return coarse_from_geometry(source.cloud, target.cloud, gp).registration;
}

}  // namespace

const char* to_string(CoarseMethod m) {
  switch (m) {
    case CoarseMethod::Auto:
      return "auto";
    case CoarseMethod::Texture:
      return "texture";
    case CoarseMethod::Geometry:
      return "geometry";
    case CoarseMethod::None:
      return "none";
  }
  return "unknown";
}

CoarseMethod coarse_method_from_string(const std::string& s, const std::string& where) {
  for (CoarseMethod m :
       {CoarseMethod::Auto, CoarseMethod::Texture, CoarseMethod::Geometry, CoarseMethod::None})
    if (s == to_string(m)) return m;
  throw InputError(where + ": unknown coarse method '" + s +
                   "' (expected auto, texture, geometry or none)");
}

PairwiseResult register_views(View& source, View& target, const PairwiseParams& p,
                              const std::optional<Eigen::Isometry3d>& init) {
  PairwiseResult out;
  auto t0 = Clock::now();
  if (init || p.coarse == CoarseMethod::None) {
    out.coarse.target_from_source = init.value_or(Eigen::Isometry3d::Identity());
    out.coarse.status = RegistrationStatus::Ok;
    out.coarse_method = "init";
  } else {
    const bool textured = source.has_texture() && target.has_texture();
    if (p.coarse == CoarseMethod::Texture && !textured)
      throw InputError(
          "coarse method 'texture' needs two organized views with a 'texture' field (" +
          source.name + ", " + target.name + ")");
    if (p.coarse == CoarseMethod::Texture || (p.coarse == CoarseMethod::Auto && textured)) {
      out.coarse = texture_coarse(source, target, p);
      out.coarse_method = "texture";
    }
    if (p.coarse == CoarseMethod::Geometry ||
        (p.coarse == CoarseMethod::Auto && out.coarse.status != RegistrationStatus::Ok)) {
      out.coarse = geometry_coarse(source, target, p);
      out.coarse_method = "geometry";
    }
  }
  out.coarse_ms = ms_since(t0);
  t0 = Clock::now();
  if (out.coarse.status == RegistrationStatus::Failed || !p.fine) {
    out.result = out.coarse;
    out.fine_ms = 0.0;
    return out;
  }
  out.result = icp(source.cloud, target.cloud, out.coarse.target_from_source, p.icp);
  out.fine_ms = ms_since(t0);
  if (out.coarse.status == RegistrationStatus::Ambiguous && out.result.trustworthy()) {
    out.result.status = RegistrationStatus::Ambiguous;
    out.result.reason = "coarse pose ambiguous (symmetric part?): " + out.coarse.reason;
  }
  return out;
}

}  // namespace inspect3d::reg
