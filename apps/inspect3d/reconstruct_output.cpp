#include "reconstruct_output.hpp"

#include <cmath>

#include "inspect3d/cloud/normals.hpp"
#include "inspect3d/core/cloud_io.hpp"

namespace inspect3d::cli {

namespace {

Eigen::Vector3d camera_centre(const Rig& rig, const std::string& name, sl::CloudFrame frame) {
  const RigCamera* cam = rig.camera(name);
  if (!cam || frame == sl::CloudFrame::Camera) return Eigen::Vector3d::Zero();
  return cam->device.dev_from_world.inverse().translation();
}

size_t camera_pixels(const Rig& rig, const std::string& name) {
  const RigCamera* cam = rig.camera(name);
  if (!cam) return 0;
  return static_cast<size_t>(cam->device.model.width) *
         static_cast<size_t>(cam->device.model.height);
}

/// Appends `part`'s points and attributes to `all` (same attribute layout, else NaN-filled).
void append_cloud(PointCloud& all, const PointCloud& part) {
  all.positions.insert(all.positions.end(), part.positions.begin(), part.positions.end());
  all.normals.insert(all.normals.end(), part.normals.begin(), part.normals.end());
  all.colors.insert(all.colors.end(), part.colors.begin(), part.colors.end());
  for (ScalarField& s : all.scalars) {
    const ScalarField* src = part.scalar(s.name);
    if (src)
      s.values.insert(s.values.end(), src->values.begin(), src->values.end());
    else
      s.values.resize(all.positions.size(), NAN);
  }
}

}  // namespace

void add_normals(sl::ReconstructResult& r, const Rig& rig, sl::CloudFrame frame) {
  for (sl::CameraCloud& c : r.cameras) {
    if (!c.ok()) continue;
    cloud::NormalParams p;
    p.viewpoint = camera_centre(rig, c.camera, frame);
    cloud::estimate_normals(c.cloud, p);
  }
}

PointCloud output_cloud(const sl::ReconstructResult& r, bool valid_only) {
  if (r.cameras.size() == 1)
    return valid_only ? r.cameras.front().cloud.valid_points() : r.cameras.front().cloud;
  PointCloud all;
  bool first = true;
  for (size_t c = 0; c < r.cameras.size(); ++c) {
    if (!r.cameras[c].ok()) continue;
    PointCloud part = r.cameras[c].cloud.valid_points();
    part.add_scalar("camera", static_cast<float>(c));
    if (first) {
      all = std::move(part);
      first = false;
    } else {
      append_cloud(all, part);
    }
  }
  all.width = static_cast<int>(all.positions.size());
  all.height = 1;
  return all;
}

nlohmann::json reconstruct_summary(const sl::ReconstructResult& r, const Rig& rig,
                                   const PointCloud* written, const std::string& output,
                                   const ReconstructTimings& t) {
  nlohmann::json cams = nlohmann::json::array();
  size_t valid = 0, pixels = 0;
  for (const sl::CameraCloud& c : r.cameras) {
    const size_t n = c.ok() ? c.cloud.count_valid() : 0;
    valid += n;
    pixels += camera_pixels(rig, c.camera);
    nlohmann::json j{{"camera", c.camera}, {"points", n}, {"status", c.ok() ? "ok" : c.status}};
    if (!c.partner.empty()) j["partner"] = c.partner;
    cams.push_back(j);
  }
  nlohmann::json j;
  j["status"] = r.ok() ? "ok" : "no valid points: " + r.status;
  j["output"] = written ? nlohmann::json(output) : nlohmann::json(nullptr);
  const CloudFormat format = cloud_format_of(output);
  // XYZ and CSV hold the valid points only: no grid even when the cloud has one.
  const bool grid =
      written && written->organized() && (format == CloudFormat::Ply || format == CloudFormat::Pcd);
  j["format"] = std::string(cloud_format_name(format));
  j["points"] = written ? written->count_valid() : 0;
  j["organized"] = grid;
  if (grid) j["grid"] = {written->width, written->height};
  j["valid_fraction"] = pixels ? static_cast<double>(valid) / static_cast<double>(pixels) : 0.0;
  j["cameras"] = cams;
  j["timings_ms"] = {{"load", t.load_ms},
                     {"reconstruct", t.reconstruct_ms},
                     {"normals", t.normals_ms},
                     {"write", t.write_ms},
                     {"total", t.total_ms}};
  return j;
}

}  // namespace inspect3d::cli
