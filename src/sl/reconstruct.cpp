// Capture -> per-camera organized point clouds: decode, then triangulate (sl/reconstruct.hpp).
#include "inspect3d/sl/reconstruct.hpp"

#include <algorithm>
#include <cmath>

#include "inspect3d/core/error.hpp"

namespace inspect3d::sl {

namespace {

std::vector<size_t> selected_cameras(const Capture& cap, const ReconstructParams& p) {
  const auto& cams = cap.manifest.rig.cameras;
  std::vector<size_t> out;
  if (p.cameras.empty()) {
    for (size_t c = 0; c < cams.size(); ++c) out.push_back(c);
    return out;
  }
  for (const std::string& name : p.cameras) {
    const auto it = std::find_if(cams.begin(), cams.end(), [&](auto& c) { return c.name == name; });
    if (it == cams.end()) {
      std::string names;
      for (const auto& c : cams) names += (names.empty() ? "" : ", ") + c.name;
      throw input_error((cap.dir / "manifest.json").string(), "rig.cameras",
                        "no camera named \"" + name + "\" (the rig has: " + names + ")");
    }
    out.push_back(static_cast<size_t>(it - cams.begin()));
  }
  return out;
}

bool same_model(const PinholeModel& a, const PinholeModel& b) {
  return a.width == b.width && a.height == b.height && a.K == b.K && a.distortion == b.distortion;
}

const CameraRays& rays_for(RayCache& cache, size_t cam, const PinholeModel& model, int threads) {
  if (cache.cameras.size() <= cam) cache.cameras.resize(cam + 1);
  CameraRays& r = cache.cameras[cam];
  if (r.size() == 0 || !same_model(r.model, model)) r = make_camera_rays(model, threads);
  return r;
}

// Gray colours from the texture field, so viewers show the scene's albedo.
void add_gray_colors(PointCloud& cloud, double dn_max) {
  const ScalarField* tex = cloud.scalar("texture");
  cloud.colors.assign(cloud.size(), {0, 0, 0});
  if (!tex || !(dn_max > 0)) return;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.is_valid(i)) continue;
    const double g = std::clamp(tex->values[i] / dn_max * 255.0, 0.0, 255.0);
    const auto v = static_cast<std::uint8_t>(std::lround(g));
    cloud.colors[i] = {v, v, v};
  }
}

std::string no_map_reason(const ProjectorMap& map) {
  return "no valid pixels in the projector map" + (map.status.empty() ? "" : ": " + map.status);
}

CameraCloud reconstruct_camera(const Capture& cap, size_t c, const ReconstructParams& p,
                               RayCache& cache) {
  const RigCamera& rc = cap.manifest.rig.cameras[c];
  const PinholeModel& model = rc.device.model;
  CameraCloud out;
  out.camera = rc.name;
  ProjectorMap map = decode(cap.frames[c], cap.manifest.sequence, decode_params_for(cap, c, p));
  if (!map.valid.same_size(model.width, model.height) || map.width != model.width ||
      map.height != model.height) {
    out.status = no_map_reason(map);  // the decoder gave up before producing a map
    out.cloud.resize_organized(model.width, model.height);
  } else {
    const CameraRays& rays = rays_for(cache, c, model, p.triangulation.threads);
    TriangulationResult tri;
    triangulate(map, rc.device, cap.manifest.rig.projector.device, rays, p.triangulation, tri);
    out.cloud = std::move(tri.cloud);
    out.stats = tri.stats;
    out.status = tri.status;
  }
  if (p.colors) add_gray_colors(out.cloud, std::ldexp(1.0, cap.manifest.cameras[c].bit_depth) - 1);
  if (p.keep_maps) out.map = std::move(map);
  return out;
}

}  // namespace

size_t ReconstructResult::point_count() const {
  size_t n = 0;
  for (const CameraCloud& c : cameras) n += c.cloud.count_valid();
  return n;
}

DecodeParams decode_params_for(const Capture& capture, size_t cam, const ReconstructParams& p) {
  DecodeParams d = p.decode;
  const int bits = capture.manifest.cameras.at(cam).bit_depth;
  if (p.thresholds_for_8bit) {
    const double scale = (std::ldexp(1.0, bits) - 1.0) / 255.0;
    d.min_modulation_dn *= scale;
    d.gray_min_diff_dn *= scale;
  }
  d.bit_depth = bits;
  if (p.noise_from_rig_sensor && d.noise_sigma_dn == 0.0 && !d.sensor)
    d.sensor = capture.manifest.rig.cameras.at(cam).sensor;
  return d;
}

ReconstructResult reconstruct(const Capture& capture, const ReconstructParams& params,
                              RayCache& cache) {
  // Camera-projector triangulation needs the projector's K, R, t; an uncalibrated projector's
  // are placeholders (core/rig.hpp), and pairing cameras by their codes is not implemented.
  if (!capture.manifest.rig.projector.calibrated)
    throw InputError(capture.dir.string() +
                     ": rig.projector is not calibrated, so camera-projector triangulation is "
                     "impossible (camera-camera matching of decoded codes is not implemented)");
  ReconstructResult result;
  for (size_t c : selected_cameras(capture, params))
    result.cameras.push_back(reconstruct_camera(capture, c, params, cache));
  const bool any = std::any_of(result.cameras.begin(), result.cameras.end(),
                               [](const CameraCloud& c) { return c.ok(); });
  if (!any)
    for (const CameraCloud& c : result.cameras)
      result.status += (result.status.empty() ? "" : "; ") + c.camera + ": " + c.status;
  return result;
}

ReconstructResult reconstruct(const Capture& capture, const ReconstructParams& params) {
  RayCache cache;
  return reconstruct(capture, params, cache);
}

}  // namespace inspect3d::sl
