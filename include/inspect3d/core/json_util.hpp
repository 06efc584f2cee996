#pragma once
// Typed JSON field access with error messages that name the file and the field path.
#include <Eigen/Core>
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

}  // namespace inspect3d::json_util
