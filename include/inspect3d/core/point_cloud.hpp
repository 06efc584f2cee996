#pragma once
// Point clouds: unorganized (height == 1) or organized on a camera pixel grid (height > 1,
// index = y * width + x). Optional per-point normals, colours, validity and any number of named
// float scalar fields (deviation, uncertainty, texture, ...).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace inspect3d {

struct ScalarField {
  std::string name;
  std::vector<float> values;  ///< one per point
};

struct PointCloud {
  int width = 0;   ///< number of points when unorganized, grid width when organized
  int height = 1;  ///< 1 when unorganized
  std::vector<Eigen::Vector3f> positions;  ///< mm, relative to `origin`
  /// World position (mm) of the positions' zero: world point i = origin + positions[i]. Floats
  /// hold ~7 digits, so data far from the world origin (a part 10 km away in site coordinates)
  /// keeps its detail as small float offsets from a double origin. Readers set it to zero;
  /// cloud and register functions honour it and do their arithmetic in double around it.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3f> normals;             ///< empty or one unit vector per point
  std::vector<std::array<std::uint8_t, 3>> colors;  ///< empty or RGB per point
  std::vector<std::uint8_t> valid;                  ///< empty (all valid) or 0/1 per point
  std::vector<ScalarField> scalars;

  [[nodiscard]] size_t size() const { return positions.size(); }
  [[nodiscard]] bool empty() const { return positions.empty(); }
  [[nodiscard]] bool organized() const { return height > 1; }
  [[nodiscard]] bool has_normals() const { return !normals.empty(); }
  [[nodiscard]] bool has_colors() const { return !colors.empty(); }
  [[nodiscard]] bool is_valid(size_t i) const { return valid.empty() || valid[i] != 0; }
  [[nodiscard]] size_t count_valid() const;

  /// Resizes to an unorganized cloud of n points (keeps existing optional arrays sized to n).
  void resize(size_t n);
  /// Resizes to an organized w x h grid, all points invalid.
  void resize_organized(int w, int h);

  /// Returns the field or nullptr.
  [[nodiscard]] const ScalarField* scalar(const std::string& name) const;
  [[nodiscard]] ScalarField* scalar(const std::string& name);
  /// Returns the field, creating it (filled with `fill`) if absent. Creating one may move the
  /// others: references to fields taken before do not survive it.
  ScalarField& add_scalar(const std::string& name, float fill = 0.0f);

  /// Copies of the valid points only, as an unorganized cloud with all attributes.
  [[nodiscard]] PointCloud valid_points() const;
};

}  // namespace inspect3d
