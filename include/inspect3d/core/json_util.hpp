#pragma once
// Typed JSON field access with error messages that name the file and the field path.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace inspect3d::json_util {

/// Parses a JSON file; malformed JSON -> InputError naming the file and the byte offset.
[[nodiscard]] nlohmann::json load_file(const std::filesystem::path& path);

/// Required member `key` of object `j` (field path `path` for messages).
[[nodiscard]] const nlohmann::json& member(const nlohmann::json& j, const std::string& key,
                                           const std::string& where, const std::string& path);

[[nodiscard]] double finite_number(const nlohmann::json& j, const std::string& where,
                                   const std::string& path);
/// An integer that fits in int; larger values are InputErrors naming the value (never wrapped).
[[nodiscard]] int integer(const nlohmann::json& j, const std::string& where,
                          const std::string& path);
[[nodiscard]] std::string string(const nlohmann::json& j, const std::string& where,
                                 const std::string& path);
[[nodiscard]] bool boolean(const nlohmann::json& j, const std::string& where,
                           const std::string& path);

/// Optional members with defaults.
[[nodiscard]] double number_or(const nlohmann::json& j, const std::string& key, double fallback,
                               const std::string& where, const std::string& path);
[[nodiscard]] int integer_or(const nlohmann::json& j, const std::string& key, int fallback,
                             const std::string& where, const std::string& path);
[[nodiscard]] bool boolean_or(const nlohmann::json& j, const std::string& key, bool fallback,
                              const std::string& where, const std::string& path);
[[nodiscard]] std::string string_or(const nlohmann::json& j, const std::string& key,
                                    const std::string& fallback, const std::string& where,
                                    const std::string& path);

/// Fixed-size matrices/vectors given as nested arrays (row-major), all elements finite.
[[nodiscard]] Eigen::Matrix3d matrix3(const nlohmann::json& j, const std::string& where,
                                      const std::string& path);
[[nodiscard]] Eigen::Vector3d vector3(const nlohmann::json& j, const std::string& where,
                                      const std::string& path);
[[nodiscard]] nlohmann::json to_json(const Eigen::Matrix3d& m);
[[nodiscard]] nlohmann::json to_json(const Eigen::Vector3d& v);

/// A rigid transform as a 4x4 row-major nested array (or 16 numbers): the last row must be
/// 0 0 0 1 and the rotation orthonormal with determinant +1 to 1e-6 (printed matrices carry ~7
/// digits); it is re-orthonormalized so later products stay rigid.
[[nodiscard]] Eigen::Isometry3d rigid_transform(const nlohmann::json& j, const std::string& where,
                                                const std::string& path);
/// 4x4 row-major nested array, 17 significant digits (nlohmann's double output).
[[nodiscard]] nlohmann::json to_json(const Eigen::Isometry3d& T);

}  // namespace inspect3d::json_util
