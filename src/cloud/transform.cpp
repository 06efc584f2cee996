#include "inspect3d/cloud/transform.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "cloud/cloud_checks.hpp"

namespace inspect3d::cloud {

PointCloud transformed(const PointCloud& cloud, const Eigen::Isometry3d& b_from_a) {
  detail::check_cloud(cloud, "transformed");
  if (!b_from_a.matrix().allFinite()) throw InputError("transformed: b_from_a is not finite");
  // b_from_a * (o + p) = (R o + t) + R p: the new origin takes the translation, the offsets
  // are only rotated and so stay as small as they were.
  PointCloud out = cloud;
  out.origin = b_from_a * cloud.origin;
  const Eigen::Matrix3d rot = b_from_a.linear();
  tbb::parallel_for(tbb::blocked_range<size_t>(0, cloud.size(), 4096),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t i = r.begin(); i < r.end(); ++i) {
                        out.positions[i] = (rot * cloud.positions[i].cast<double>()).cast<float>();
                        if (cloud.has_normals()) {
                          out.normals[i] = (rot * cloud.normals[i].cast<double>()).cast<float>();
                        }
                      }
                    });
  return out;
}

std::vector<std::uint32_t> crop_box_indices(const PointCloud& cloud, const CropBox& box) {
  detail::check_cloud(cloud, "crop_box");
  if (!box.box_from_world.matrix().allFinite() || box.min.hasNaN() || box.max.hasNaN()) {
    throw InputError("crop_box: box_from_world, min or max is not finite");
  }
  // box_from_world * (o + p) = (box_from_world * o) + R p, evaluated in double.
  const Eigen::Vector3d box_origin = box.box_from_world * cloud.origin;
  const Eigen::Matrix3d rot = box.box_from_world.linear();
  std::vector<std::uint32_t> kept;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!detail::usable(cloud, i)) continue;
    const Eigen::Vector3d q = box_origin + rot * cloud.positions[i].cast<double>();
    const bool inside =
        (q.array() >= box.min.array()).all() && (q.array() <= box.max.array()).all();
    if (inside != box.invert) kept.push_back(static_cast<std::uint32_t>(i));
  }
  return kept;
}

PointCloud crop_box(const PointCloud& cloud, const CropBox& box) {
  return select(cloud, crop_box_indices(cloud, box));
}

PointCloud select(const PointCloud& cloud, std::span<const std::uint32_t> indices) {
  detail::check_cloud(cloud, "select");
  PointCloud out;
  out.origin = cloud.origin;
  out.width = static_cast<int>(indices.size());
  out.positions.reserve(indices.size());
  if (cloud.has_normals()) out.normals.reserve(indices.size());
  if (cloud.has_colors()) out.colors.reserve(indices.size());
  if (!cloud.valid.empty()) out.valid.reserve(indices.size());
  for (const auto& s : cloud.scalars) out.scalars.push_back({s.name, {}});
  for (const std::uint32_t i : indices) {
    if (i >= cloud.size()) {
      throw InputError("select: index " + std::to_string(i) + " out of range for " +
                       std::to_string(cloud.size()) + " points");
    }
    out.positions.push_back(cloud.positions[i]);
    if (cloud.has_normals()) out.normals.push_back(cloud.normals[i]);
    if (cloud.has_colors()) out.colors.push_back(cloud.colors[i]);
    if (!cloud.valid.empty()) out.valid.push_back(cloud.valid[i]);
    for (size_t k = 0; k < cloud.scalars.size(); ++k) {
      out.scalars[k].values.push_back(cloud.scalars[k].values[i]);
    }
  }
  return out;
}

namespace {

// The attributes every input carries (normals, colours, scalar names present in all).
struct SharedAttributes {
  bool normals = true, colors = true;
  std::vector<std::string> scalars;
};

SharedAttributes shared_attributes(std::span<const PointCloud> clouds) {
  SharedAttributes a;
  for (const auto& s : clouds[0].scalars) a.scalars.push_back(s.name);
  for (const auto& c : clouds) {
    detail::check_cloud(c, "merge");
    a.normals = a.normals && c.has_normals();
    a.colors = a.colors && c.has_colors();
    std::erase_if(a.scalars, [&](const std::string& n) { return c.scalar(n) == nullptr; });
  }
  return a;
}

}  // namespace

PointCloud merge(std::span<const PointCloud> clouds) {
  if (clouds.empty()) throw InputError("merge: no clouds given");
  const SharedAttributes attr = shared_attributes(clouds);
  PointCloud out;
  out.origin = clouds[0].origin;
  for (const auto& name : attr.scalars) out.scalars.push_back({name, {}});
  for (const auto& c : clouds) {
    const Eigen::Vector3d shift = c.origin - out.origin;  // exact enough in double
    std::vector<const ScalarField*> fields;
    for (const auto& name : attr.scalars) fields.push_back(c.scalar(name));
    for (size_t i = 0; i < c.size(); ++i) {
      if (!detail::usable(c, i)) continue;
      out.positions.push_back((shift + c.positions[i].cast<double>()).cast<float>());
      if (attr.normals) out.normals.push_back(c.normals[i]);
      if (attr.colors) out.colors.push_back(c.colors[i]);
      for (size_t k = 0; k < fields.size(); ++k)
        out.scalars[k].values.push_back(fields[k]->values[i]);
    }
  }
  if (out.positions.empty()) throw InputError("merge: the clouds have no valid point");
  out.width = static_cast<int>(out.positions.size());
  return out;
}

Eigen::Vector3d centroid(const PointCloud& cloud) {
  detail::check_cloud(cloud, "centroid");
  if (detail::count_usable(cloud) == 0) throw InputError("centroid: the cloud has no valid point");
  return cloud.origin + detail::mean_position(cloud);
}

}  // namespace inspect3d::cloud
