#include "inspect3d/core/json_util.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d::json_util {

using nlohmann::json;

json load_file(const std::filesystem::path& path) {
  const std::string text = read_text_file(path);
  try {
    return json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e400 and the like
    throw input_error(path.string(), "", std::string("malformed JSON: ") + e.what());
  }
}

const json& member(const json& j, const std::string& key, const std::string& where,
                   const std::string& path) {
  if (!j.is_object()) throw input_error(where, path, "expected an object");
  auto it = j.find(key);
  if (it == j.end()) throw input_error(where, path.empty() ? key : path + "." + key, "missing");
  return *it;
}

double finite_number(const json& j, const std::string& where, const std::string& path) {
  if (!j.is_number()) throw input_error(where, path, "expected a number, got " + j.dump());
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw input_error(where, path, "not finite");
  return v;
}

int integer(const json& j, const std::string& where, const std::string& path) {
  if (!j.is_number_integer())
    throw input_error(where, path, "expected an integer, got " + j.dump());
  // get<int>() would wrap: 4294967456 would become 160. Compare in the stored 64-bit type.
  constexpr auto lo = std::numeric_limits<int>::min(), hi = std::numeric_limits<int>::max();
  const bool in_range = j.is_number_unsigned()
                            ? j.get<std::uint64_t>() <= static_cast<std::uint64_t>(hi)
                            : j.get<std::int64_t>() >= lo && j.get<std::int64_t>() <= hi;
  if (!in_range)
    throw input_error(where, path,
                      "integer " + j.dump() + " is outside the range " + std::to_string(lo) + ".." +
                          std::to_string(hi));
  return static_cast<int>(j.get<std::int64_t>());
}

std::string string(const json& j, const std::string& where, const std::string& path) {
  if (!j.is_string()) throw input_error(where, path, "expected a string, got " + j.dump());
  return j.get<std::string>();
}

bool boolean(const json& j, const std::string& where, const std::string& path) {
  if (!j.is_boolean()) throw input_error(where, path, "expected true/false, got " + j.dump());
  return j.get<bool>();
}

namespace {
std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
}  // namespace

double number_or(const json& j, const std::string& key, double fallback, const std::string& where,
                 const std::string& path) {
  auto it = j.find(key);
  return it == j.end() ? fallback : finite_number(*it, where, join(path, key));
}

int integer_or(const json& j, const std::string& key, int fallback, const std::string& where,
               const std::string& path) {
  auto it = j.find(key);
  return it == j.end() ? fallback : integer(*it, where, join(path, key));
}

bool boolean_or(const json& j, const std::string& key, bool fallback, const std::string& where,
                const std::string& path) {
  auto it = j.find(key);
  return it == j.end() ? fallback : boolean(*it, where, join(path, key));
}

std::string string_or(const json& j, const std::string& key, const std::string& fallback,
                      const std::string& where, const std::string& path) {
  auto it = j.find(key);
  return it == j.end() ? fallback : string(*it, where, join(path, key));
}

Eigen::Matrix3d matrix3(const json& j, const std::string& where, const std::string& path) {
  if (!j.is_array() || j.size() != 3) throw input_error(where, path, "expected a 3x3 array");
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    const auto& row = j[r];
    if (!row.is_array() || row.size() != 3) throw input_error(where, path, "expected a 3x3 array");
    for (int c = 0; c < 3; ++c)
      m(r, c) = finite_number(row[c], where,
                              path + "[" + std::to_string(r) + "][" + std::to_string(c) + "]");
  }
  return m;
}

Eigen::Vector3d vector3(const json& j, const std::string& where, const std::string& path) {
  if (!j.is_array() || j.size() != 3) throw input_error(where, path, "expected 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i)
    v[i] = finite_number(j[i], where, path + "[" + std::to_string(i) + "]");
  return v;
}

json to_json(const Eigen::Matrix3d& m) {
  json j = json::array();
  for (int r = 0; r < 3; ++r) j.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return j;
}

json to_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

Eigen::Isometry3d rigid_transform(const json& j, const std::string& where,
                                  const std::string& path) {
  std::vector<double> v;
  const bool flat = j.is_array() && j.size() == 16;
  if (!flat && !(j.is_array() && j.size() == 4))
    throw input_error(where, path, "expected a 4x4 array (row-major) or 16 numbers");
  for (size_t r = 0; r < 4 && !flat; ++r) {
    if (!j[r].is_array() || j[r].size() != 4)
      throw input_error(where, path, "expected a 4x4 array (row-major)");
    for (size_t c = 0; c < 4; ++c)
      v.push_back(finite_number(j[r][c], where,
                                path + "[" + std::to_string(r) + "][" + std::to_string(c) + "]"));
  }
  for (size_t i = 0; i < 16 && flat; ++i)
    v.push_back(finite_number(j[i], where, path + "[" + std::to_string(i) + "]"));
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = v[static_cast<size_t>(4 * r + c)];
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
    throw input_error(where, path, "last row must be 0 0 0 1 (a rigid transform)");
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      R.determinant() < 0.0)
    throw input_error(where, path, "rotation part is not a rotation (orthonormal, det +1)");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  T.translation() = m.topRightCorner<3, 1>();
  return T;
}

json to_json(const Eigen::Isometry3d& T) {
  const Eigen::Matrix4d m = T.matrix();
  json j = json::array();
  for (int r = 0; r < 4; ++r) j.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return j;
}

}  // namespace inspect3d::json_util
