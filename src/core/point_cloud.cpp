#include "inspect3d/core/point_cloud.hpp"

#include <algorithm>

namespace inspect3d {

size_t PointCloud::count_valid() const {
  if (valid.empty()) return positions.size();
  return static_cast<size_t>(std::count_if(valid.begin(), valid.end(), [](auto v) { return v; }));
}

void PointCloud::resize(size_t n) {
  width = static_cast<int>(n);
  height = 1;
  positions.resize(n, Eigen::Vector3f::Zero());
  if (!normals.empty()) normals.resize(n, Eigen::Vector3f::Zero());
  if (!colors.empty()) colors.resize(n, {0, 0, 0});
  if (!valid.empty()) valid.resize(n, 1);
  for (auto& s : scalars) s.values.resize(n, 0.0f);
}

void PointCloud::resize_organized(int w, int h) {
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
  width = w;
  height = h;
  positions.assign(n, Eigen::Vector3f::Zero());
  valid.assign(n, 0);
  if (!normals.empty()) normals.assign(n, Eigen::Vector3f::Zero());
  if (!colors.empty()) colors.assign(n, {0, 0, 0});
  for (auto& s : scalars) s.values.assign(n, 0.0f);
}

const ScalarField* PointCloud::scalar(const std::string& name) const {
  for (const auto& s : scalars)
    if (s.name == name) return &s;
  return nullptr;
}

ScalarField* PointCloud::scalar(const std::string& name) {
  for (auto& s : scalars)
    if (s.name == name) return &s;
  return nullptr;
}

ScalarField& PointCloud::add_scalar(const std::string& name, float fill) {
  if (auto* s = scalar(name)) return *s;
  scalars.push_back({name, std::vector<float>(positions.size(), fill)});
  return scalars.back();
}

PointCloud PointCloud::valid_points() const {
  PointCloud out;
  out.origin = origin;
  for (const auto& s : scalars) out.scalars.push_back({s.name, {}});
  for (size_t i = 0; i < positions.size(); ++i) {
    if (!is_valid(i)) continue;
    out.positions.push_back(positions[i]);
    if (has_normals()) out.normals.push_back(normals[i]);
    if (has_colors()) out.colors.push_back(colors[i]);
    for (size_t k = 0; k < scalars.size(); ++k)
      out.scalars[k].values.push_back(scalars[k].values[i]);
  }
  out.width = static_cast<int>(out.positions.size());
  out.height = 1;
  return out;
}

}  // namespace inspect3d
