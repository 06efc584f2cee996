#include "cloud/cloud_checks.hpp"

#include <sstream>

namespace inspect3d::cloud::detail {
namespace {

void check_size(const std::string& where, const std::string& field, size_t got, size_t want) {
  if (got != 0 && got != want) {
    throw InputError(where + ": " + field + " has " + std::to_string(got) + " entries for " +
                     std::to_string(want) + " points");
  }
}

}  // namespace

void check_cloud(const PointCloud& cloud, const std::string& where) {
  if (cloud.empty()) throw InputError(where + ": the point cloud is empty");
  const size_t n = cloud.size();
  if (cloud.width < 0 || cloud.height < 1 ||
      static_cast<size_t>(cloud.width) * static_cast<size_t>(cloud.height) != n) {
    throw InputError(where + ": width x height = " + std::to_string(cloud.width) + " x " +
                     std::to_string(cloud.height) + " does not match " + std::to_string(n) +
                     " positions");
  }
  check_size(where, "valid", cloud.valid.size(), n);
  check_size(where, "normals", cloud.normals.size(), n);
  check_size(where, "colors", cloud.colors.size(), n);
  for (const auto& s : cloud.scalars) {
    if (s.values.size() != n) {
      throw InputError(where + ": scalar '" + s.name + "' has " + std::to_string(s.values.size()) +
                       " entries for " + std::to_string(n) + " points");
    }
  }
  if (!cloud.origin.allFinite()) throw InputError(where + ": origin is not finite");
}

void check_param(const std::string& where, const std::string& field, double value, double min) {
  if (std::isfinite(value) && value >= min) return;
  std::ostringstream os;
  os << where << ": " << field << " = " << value << " (must be finite and >= " << min << ")";
  throw InputError(os.str());
}

size_t count_usable(const PointCloud& cloud) {
  size_t n = 0;
  for (size_t i = 0; i < cloud.size(); ++i) n += usable(cloud, i) ? 1 : 0;
  return n;
}

Eigen::Vector3d mean_position(const PointCloud& cloud) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  size_t n = 0;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!usable(cloud, i)) continue;
    sum += cloud.positions[i].cast<double>();
    ++n;
  }
  return n == 0 ? sum : Eigen::Vector3d(sum / static_cast<double>(n));
}

}  // namespace inspect3d::cloud::detail
