// XYZ and CSV point clouds (cloud_io.hpp): valid points only, one text line each.
#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "core/cloud_checks.hpp"
#include "core/io_detail.hpp"
#include "core/text_blocks.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/cloud_io.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d {

namespace {

using io_detail::TextBlocks;

/// Runs body(text) on a temporary file that replaces `path` once complete.
template <typename Body>
void write_text(const std::filesystem::path& path, char separator, Body&& body) {
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    io_detail::FileWriter out(tmp, path);
    TextBlocks text(out, separator);
    body(text);
    text.flush();
    out.close();
  });
}

/// World coordinates: the float itself when the cloud has no origin (shortest text of the float
/// reads back as exactly that float), else origin + position in double.
void write_position(TextBlocks& text, const PointCloud& c, size_t i) {
  for (int k = 0; k < 3; ++k) {
    if (c.origin.isZero(0.0))
      text.number(c.positions[i][k]);
    else
      text.number(c.origin[k] + static_cast<double>(c.positions[i][k]));
  }
}

/// The comma-separated values of a CSV line, blanks around each trimmed ("a, b" -> a, b).
void split_csv(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  while (true) {
    const size_t end = line.find(',');
    std::string_view v = line.substr(0, end);
    while (!v.empty() && (v.front() == ' ' || v.front() == '\t')) v.remove_prefix(1);
    while (!v.empty() && (v.back() == ' ' || v.back() == '\t')) v.remove_suffix(1);
    out.push_back(v);
    if (end == line.npos) return;
    line.remove_prefix(end + 1);
  }
}

double number(std::string_view token, const std::string& file, size_t line,
              const std::string& column) {
  double v = 0;
  if (!io_detail::parse_number(token, v))
    throw input_error(
        file, io_detail::line_field(line),
        (token.empty() ? std::string("missing value")
                       : "non-numeric value '" + std::string(token.substr(0, 40)) + "'") +
            " for column " + column);
  return v;
}

/// Unorganized clouds: a validity array only when some point has a non-finite coordinate.
void finish_unorganized(PointCloud& c, const std::string& file) {
  if (c.positions.size() > static_cast<size_t>(INT_MAX))
    throw input_error(file, "points", "too many points: " + std::to_string(c.positions.size()));
  c.width = static_cast<int>(c.positions.size());
  c.height = 1;
  bool all_finite = true;
  for (const auto& p : c.positions) all_finite = all_finite && p.allFinite();
  if (all_finite) return;
  c.valid.resize(c.size());
  for (size_t i = 0; i < c.size(); ++i) c.valid[i] = c.positions[i].allFinite() ? 1 : 0;
}

PointCloud read_xyz_unguarded(const std::filesystem::path& path, const std::string& file) {
  const io_detail::MappedFile mapped(path);
  io_detail::LineCursor cursor(mapped.bytes().data(), mapped.bytes().size());
  PointCloud c;
  std::string_view line;
  while (cursor.next_nonblank(line)) {
    std::string_view rest = line;
    const std::string_view first = io_detail::next_token(rest);
    if (first.front() == '#') continue;
    Eigen::Vector3f p;
    p.x() = static_cast<float>(number(first, file, cursor.line_number(), "x"));
    p.y() =
        static_cast<float>(number(io_detail::next_token(rest), file, cursor.line_number(), "y"));
    p.z() =
        static_cast<float>(number(io_detail::next_token(rest), file, cursor.line_number(), "z"));
    c.positions.push_back(p);
  }
  finish_unorganized(c, file);
  return c;
}

/// What each CSV column holds: a position, normal or colour component, or a scalar field.
struct CsvColumns {
  enum class Kind { Position, Normal, Color, Scalar };
  std::vector<std::string> names;
  std::vector<Kind> kind;
  std::vector<int> index;  ///< component 0..2, or the scalar field's index
  size_t scalar_count = 0;
};

/// Columns from the header line; x, y and z are required, nx ny nz and red green blue are used
/// only as complete triples (otherwise they are scalar fields like any other name).
CsvColumns csv_columns(std::string_view header, const std::string& file) {
  std::vector<std::string_view> fields;
  split_csv(header, fields);
  CsvColumns cols;
  for (const auto f : fields) {
    if (f.empty()) throw input_error(file, "line 1", "empty column name in the header");
    for (const auto& n : cols.names)
      if (n == f) throw input_error(file, "line 1", "column '" + n + "' appears twice");
    cols.names.emplace_back(f);
  }
  cols.kind.assign(cols.names.size(), CsvColumns::Kind::Scalar);
  cols.index.assign(cols.names.size(), -1);
  auto triple = [&](std::initializer_list<const char*> names, CsvColumns::Kind kind) {
    std::vector<int> at;
    for (const char* n : names)
      for (size_t c = 0; c < cols.names.size(); ++c)
        if (cols.names[c] == n) at.push_back(static_cast<int>(c));
    if (at.size() != 3) return false;
    for (int k = 0; k < 3; ++k) cols.kind[at[k]] = kind, cols.index[at[k]] = k;
    return true;
  };
  if (!triple({"x", "y", "z"}, CsvColumns::Kind::Position))
    throw input_error(file, "line 1", "the header needs columns x, y and z");
  triple({"nx", "ny", "nz"}, CsvColumns::Kind::Normal);
  triple({"red", "green", "blue"}, CsvColumns::Kind::Color);
  for (size_t c = 0; c < cols.names.size(); ++c)
    if (cols.kind[c] == CsvColumns::Kind::Scalar)
      cols.index[c] = static_cast<int>(cols.scalar_count++);
  return cols;
}

std::uint8_t color_value(double v, const std::string& file, size_t line, const std::string& col) {
  if (!(v >= 0 && v <= 255) || v != std::floor(v))
    throw input_error(file, io_detail::line_field(line),
                      "colour " + col + " = " + std::to_string(v) + " is not an integer 0..255");
  return static_cast<std::uint8_t>(v);
}

PointCloud read_csv_unguarded(const std::filesystem::path& path, const std::string& file) {
  const io_detail::MappedFile mapped(path);
  io_detail::LineCursor cursor(mapped.bytes().data(), mapped.bytes().size());
  std::string_view line;
  if (!cursor.next(line)) throw input_error(file, "line 1", "empty file: no header line");
  const CsvColumns cols = csv_columns(line, file);
  const auto has = [&](CsvColumns::Kind k) {
    return std::find(cols.kind.begin(), cols.kind.end(), k) != cols.kind.end();
  };
  const bool with_normals = has(CsvColumns::Kind::Normal),
             with_colors = has(CsvColumns::Kind::Color);
  PointCloud c;
  std::vector<std::vector<float>> scalars(cols.scalar_count);
  std::vector<std::string_view> fields;
  while (cursor.next_nonblank(line)) {
    const size_t ln = cursor.line_number();
    split_csv(line, fields);
    if (fields.size() != cols.names.size())
      throw input_error(file, io_detail::line_field(ln),
                        std::to_string(fields.size()) + " values for the " +
                            std::to_string(cols.names.size()) + " columns of the header");
    Eigen::Vector3f p, n;
    std::array<std::uint8_t, 3> rgb{};
    for (size_t k = 0; k < fields.size(); ++k) {
      const double v = number(fields[k], file, ln, cols.names[k]);
      const int i = cols.index[k];
      switch (cols.kind[k]) {
        case CsvColumns::Kind::Position:
          p[i] = static_cast<float>(v);
          break;
        case CsvColumns::Kind::Normal:
          n[i] = static_cast<float>(v);
          break;
        case CsvColumns::Kind::Color:
          rgb[i] = color_value(v, file, ln, cols.names[k]);
          break;
        case CsvColumns::Kind::Scalar:
          scalars[i].push_back(static_cast<float>(v));
          break;
      }
    }
    c.positions.push_back(p);
    if (with_normals) c.normals.push_back(n);
    if (with_colors) c.colors.push_back(rgb);
  }
  for (size_t k = 0; k < cols.names.size(); ++k)
    if (cols.kind[k] == CsvColumns::Kind::Scalar)
      c.scalars.push_back({cols.names[k], std::move(scalars[cols.index[k]])});
  finish_unorganized(c, file);
  return c;
}

}  // namespace

void write_xyz(const std::filesystem::path& path, const PointCloud& cloud) {
  io_detail::check_cloud_sizes(cloud, path.string());
  const PointCloud c = cloud.valid_points();
  write_text(path, ' ', [&](TextBlocks& text) {
    for (size_t i = 0; i < c.size(); ++i) {
      write_position(text, c, i);
      text.end_line();
    }
  });
}

void write_csv(const std::filesystem::path& path, const PointCloud& cloud) {
  io_detail::check_cloud_sizes(cloud, path.string());
  io_detail::check_scalar_names(cloud, path.string(),
                                {"x", "y", "z", "nx", "ny", "nz", "red", "green", "blue"}, ",\"");
  const PointCloud c = cloud.valid_points();
  std::string header = "x,y,z";
  if (c.has_normals()) header += ",nx,ny,nz";
  if (c.has_colors()) header += ",red,green,blue";
  for (const auto& s : c.scalars) header += "," + s.name;
  write_text(path, ',', [&](TextBlocks& text) {
    text.text(header + "\n");
    for (size_t i = 0; i < c.size(); ++i) {
      write_position(text, c, i);
      if (c.has_normals())
        for (int k = 0; k < 3; ++k) text.number(c.normals[i][k]);
      if (c.has_colors())
        for (int k = 0; k < 3; ++k) text.integer(c.colors[i][k]);
      for (const auto& s : c.scalars) text.number(s.values[i]);
      text.end_line();
    }
  });
}

PointCloud read_xyz(const std::filesystem::path& path) {
  const std::string file = path.string();
  return io_detail::reader_boundary(file, [&] { return read_xyz_unguarded(path, file); });
}

PointCloud read_csv(const std::filesystem::path& path) {
  const std::string file = path.string();
  return io_detail::reader_boundary(file, [&] { return read_csv_unguarded(path, file); });
}

}  // namespace inspect3d
