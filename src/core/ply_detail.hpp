#pragma once
// PLY header model shared by the reader's header parser and its data decoders (internal).
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/io_detail.hpp"
#include "inspect3d/core/ply.hpp"

namespace inspect3d::ply_detail {

using io_detail::ScalarType;

struct PlyProperty {
  std::string name;
  ScalarType type = ScalarType::Float32;  ///< value type (list: item type)
  bool is_list = false;
  ScalarType count_type = ScalarType::UInt8;  ///< list only
};

struct PlyElement {
  std::string name;
  size_t count = 0;
  std::vector<PlyProperty> properties;
  size_t header_line = 0;

  [[nodiscard]] bool has_lists() const;
  /// Bytes of one binary record; for elements with lists, the size when every list is empty.
  [[nodiscard]] size_t min_binary_record_size() const;
  /// Index of the property called `name`, or -1.
  [[nodiscard]] int find(const std::string& name) const;
};

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::Ascii;
  std::vector<PlyElement> elements;
  size_t data_offset = 0;                   ///< first byte after the end_header line
  size_t data_first_line = 0;               ///< line number of the first data line (ASCII messages)
  std::optional<std::pair<int, int>> grid;  ///< from `obj_info inspect3d_grid W H`
  size_t grid_line = 0;

  [[nodiscard]] const PlyElement* element(const std::string& name) const;
};

/// Parses and validates the header: known keywords and types, integer list counts, every element
/// with at least one property, and element counts that the bytes after the header can hold.
/// InputError names `file`, the line and the element.
[[nodiscard]] PlyHeader parse_header(std::string_view bytes, const std::string& file);

}  // namespace inspect3d::ply_detail
