#include "core/cloud_checks.hpp"

#include "inspect3d/core/error.hpp"

namespace inspect3d::io_detail {

void check_cloud_sizes(const PointCloud& c, const std::string& file) {
  const size_t n = c.size();
  auto sized = [&](size_t got, const std::string& field) {
    if (got != 0 && got != n)
      throw input_error(
          file, field,
          "has " + std::to_string(got) + " entries for " + std::to_string(n) + " points");
  };
  sized(c.normals.size(), "normals");
  sized(c.colors.size(), "colors");
  sized(c.valid.size(), "valid");
  if (c.organized() && static_cast<size_t>(c.width) * static_cast<size_t>(c.height) != n)
    throw input_error(file, "grid",
                      std::to_string(c.width) + " x " + std::to_string(c.height) +
                          " does not match " + std::to_string(n) + " points");
  for (const auto& s : c.scalars)
    if (s.values.size() != n)
      throw input_error(file, "scalar field '" + s.name + "'",
                        "has " + std::to_string(s.values.size()) + " values for " +
                            std::to_string(n) + " points");
}

void check_scalar_names(const PointCloud& c, const std::string& file,
                        std::initializer_list<std::string_view> reserved,
                        std::string_view forbidden_chars) {
  for (size_t k = 0; k < c.scalars.size(); ++k) {
    const std::string& name = c.scalars[k].name;
    bool ok = !name.empty();
    for (char ch : name) ok = ok && ch > 32 && ch < 127 && forbidden_chars.find(ch) == name.npos;
    for (auto r : reserved) ok = ok && name != r;
    for (size_t j = 0; j < k; ++j) ok = ok && c.scalars[j].name != name;
    if (!ok)
      throw input_error(file, "scalar field '" + name + "'",
                        "name is empty, reserved, repeated or has whitespace or a separator");
  }
}

}  // namespace inspect3d::io_detail
