// PCD reader: turns the three DATA kinds into one addressable layout, then copies fields.
#include "inspect3d/core/pcd.hpp"

#include <climits>
#include <cmath>
#include <limits>

#include "core/io_detail.hpp"
#include "core/lzf.hpp"
#include "core/pcd_detail.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d {

namespace {

using io_detail::load;
using pcd_detail::PcdField;
using pcd_detail::PcdHeader;

/// Value c of field f of point i lives at base + offset[f] + i * stride[f] + c * size_f.
/// Binary data is point-major (offset = byte offset in the record, stride = record size);
/// binary_compressed is field-major (offset = start of the field's block, stride = size * count).
struct Layout {
  const char* base = nullptr;
  std::vector<size_t> offset, stride;
};

Layout point_major(const PcdHeader& h, const char* base) {
  Layout l{base, {}, {}};
  size_t off = 0;
  for (const auto& f : h.fields) {
    l.offset.push_back(off);
    l.stride.push_back(h.record_size());
    off += f.size * f.count;
  }
  return l;
}

Layout field_major(const PcdHeader& h, const char* base) {
  Layout l{base, {}, {}};
  size_t off = 0;
  for (const auto& f : h.fields) {
    l.offset.push_back(off);
    l.stride.push_back(f.size * f.count);
    off += f.size * f.count * h.points;
  }
  return l;
}

/// Stores the ASCII value v as the field's binary type; integers must be exact and in range.
void store_typed(double v, const PcdField& f, char* dst, const std::string& file, size_t line) {
  io_detail::with_type(f.scalar_type, [&](auto tag) {
    using T = decltype(tag);
    if constexpr (std::is_integral_v<T>) {
      // Bounds as double: 2^63 and 2^64 are exact, so 64-bit fields are checked correctly.
      const double lo = static_cast<double>(std::numeric_limits<T>::min());
      const double hi = static_cast<double>(std::numeric_limits<T>::max());
      if (!(v >= lo && v <= hi) || v != std::floor(v) || (sizeof(T) == 8 && v == hi))
        throw input_error(file, io_detail::line_field(line),
                          "value " + std::to_string(v) + " is not a valid " + f.type +
                              std::to_string(f.size) + " for field " + f.name);
    }
    const T t = static_cast<T>(v);
    std::memcpy(dst, &t, sizeof(T));
  });
}

bool is_packed_color(const PcdField& f) {
  return (f.name == "rgb" || f.name == "rgba") && f.size == 4 && f.count == 1;
}

/// PCL's ASCII writer prints a float rgb field as the integer value of its packed bits (floats
/// of packed colours are denormal or NaN, so printing them as floats would lose them). Integral
/// values are taken as that integer; anything else as a float whose bits are the colour.
void store_packed_color(double v, char* dst) {
  std::uint32_t bits = 0;
  if (v >= 0 && v <= 4294967295.0 && v == std::floor(v)) {
    bits = static_cast<std::uint32_t>(v);
  } else {
    const float f = static_cast<float>(v);
    std::memcpy(&bits, &f, 4);
  }
  std::memcpy(dst, &bits, 4);
}

/// ASCII data converted to point-major binary records of the declared types.
std::vector<char> ascii_records(const PcdHeader& h, std::string_view bytes,
                                const std::string& file) {
  const size_t values = h.values_per_point(), rec = h.record_size();
  // Each value takes at least one character and one separator: a POINTS count the data cannot
  // hold is rejected before allocating.
  if (h.points > (bytes.size() - h.data_offset) / values)
    throw input_error(file, "POINTS",
                      std::to_string(h.points) + " points cannot fit in the " +
                          std::to_string(bytes.size() - h.data_offset) +
                          " data bytes (truncated or bad count)");
  std::vector<char> out(rec * h.points);
  io_detail::LineCursor cursor(bytes.data(), bytes.size(), h.data_offset, h.data_line);
  std::string_view line;
  char* dst = out.data();
  for (size_t i = 0; i < h.points; ++i) {
    if (!cursor.next_nonblank(line))
      throw input_error(file, "DATA",
                        "ends after " + std::to_string(i) + " of " + std::to_string(h.points) +
                            " points (truncated)");
    const size_t ln = cursor.line_number();
    for (const auto& f : h.fields)
      for (size_t c = 0; c < f.count; ++c, dst += f.size) {
        const std::string_view tok = io_detail::next_token(line);
        double v = 0;
        if (!io_detail::parse_number(tok, v))
          throw input_error(
              file, io_detail::line_field(ln),
              (tok.empty() ? std::string("missing value")
                           : "non-numeric value '" + std::string(tok.substr(0, 40)) + "'") +
                  " for field " + f.name);
        if (f.type == 'F' && f.size == 4 && is_packed_color(f))
          store_packed_color(v, dst);
        else
          store_typed(v, f, dst, file, ln);
      }
    if (!io_detail::next_token(line).empty())
      throw input_error(file, io_detail::line_field(ln),
                        "more than the " + std::to_string(values) + " values of a point");
  }
  return out;
}

std::vector<char> decompress(const PcdHeader& h, std::string_view bytes, const std::string& file) {
  const size_t avail = bytes.size() - h.data_offset;
  if (avail < 8) throw input_error(file, "DATA", "truncated: no binary_compressed sizes");
  const auto comp = load<std::uint32_t>(bytes.data() + h.data_offset, io_detail::needs_swap(true));
  const auto raw =
      load<std::uint32_t>(bytes.data() + h.data_offset + 4, io_detail::needs_swap(true));
  // Divided first so that a bogus POINTS count cannot overflow the product.
  if (h.points > io_detail::lzf_max_output(comp) / h.record_size())
    throw input_error(file, "DATA",
                      std::to_string(h.points) + " points cannot come from " +
                          std::to_string(comp) + " compressed bytes (bad POINTS or sizes)");
  const size_t expected = h.record_size() * h.points;
  if (comp > avail - 8)
    throw input_error(file, "DATA",
                      "truncated: compressed size " + std::to_string(comp) + " but only " +
                          std::to_string(avail - 8) + " bytes left");
  if (raw != expected)
    throw input_error(file, "DATA",
                      "uncompressed size " + std::to_string(raw) + " but POINTS x " +
                          "record size = " + std::to_string(expected) + " (from " +
                          std::to_string(comp) + " compressed bytes)");
  std::vector<char> out(expected);
  const auto* in = reinterpret_cast<const unsigned char*>(bytes.data() + h.data_offset + 8);
  const auto got =
      io_detail::lzf_decompress(in, comp, reinterpret_cast<unsigned char*>(out.data()), expected);
  if (!got || *got != expected)
    throw input_error(file, "DATA", "corrupt LZF data in binary_compressed block");
  return out;
}

/// Copies value c of field f of every point to dst[i * dst_stride], converted to float.
void copy_column(const PcdHeader& h, const Layout& l, size_t f, size_t c, float* dst,
                 size_t dst_stride) {
  const PcdField& field = h.fields[f];
  const char* src = l.base + l.offset[f] + c * field.size;
  const bool swap = io_detail::needs_swap(true);  // PCL writes little-endian (x86) data
  io_detail::with_type(field.scalar_type, [&](auto tag) {
    using T = decltype(tag);
    for (size_t i = 0; i < h.points; ++i)
      dst[i * dst_stride] = static_cast<float>(load<T>(src + i * l.stride[f], swap));
  });
}

/// Packed 0x00RRGGBB (alpha in the top byte for rgba); PCL stores it as float or uint32 bits.
void copy_colors(const PcdHeader& h, const Layout& l, size_t f, PointCloud& cloud) {
  cloud.colors.resize(h.points);
  const char* src = l.base + l.offset[f];
  for (size_t i = 0; i < h.points; ++i) {
    const auto rgb = load<std::uint32_t>(src + i * l.stride[f], io_detail::needs_swap(true));
    cloud.colors[i] = {static_cast<std::uint8_t>(rgb >> 16), static_cast<std::uint8_t>(rgb >> 8),
                       static_cast<std::uint8_t>(rgb)};
  }
}

int field_index(const PcdHeader& h, const std::string& name) {
  for (size_t f = 0; f < h.fields.size(); ++f)
    if (h.fields[f].name == name && h.fields[f].count == 1) return static_cast<int>(f);
  return -1;
}

void mark_validity(PointCloud& cloud) {
  cloud.valid.resize(cloud.size());
  bool all_finite = true;
  for (size_t i = 0; i < cloud.size(); ++i) {
    cloud.valid[i] = cloud.positions[i].allFinite() ? 1 : 0;
    all_finite = all_finite && cloud.valid[i];
  }
  if (all_finite && !cloud.organized()) cloud.valid.clear();
}

PointCloud to_cloud(const PcdHeader& h, const Layout& l, const std::string& file) {
  const int xyz[3] = {field_index(h, "x"), field_index(h, "y"), field_index(h, "z")};
  if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0)
    throw input_error(file, "FIELDS", "needs fields x, y and z");
  const int nrm[3] = {field_index(h, "normal_x"), field_index(h, "normal_y"),
                      field_index(h, "normal_z")};
  const bool has_normals = nrm[0] >= 0 && nrm[1] >= 0 && nrm[2] >= 0;
  PointCloud cloud;
  cloud.width = static_cast<int>(h.width);
  cloud.height = static_cast<int>(h.height);
  if (h.points == 0) return cloud;
  cloud.positions.resize(h.points);
  if (has_normals) cloud.normals.resize(h.points);
  std::vector<bool> used(h.fields.size(), false);
  for (int k = 0; k < 3; ++k) {
    copy_column(h, l, xyz[k], 0, cloud.positions.data()->data() + k, 3);
    used[xyz[k]] = true;
    if (!has_normals) continue;
    copy_column(h, l, nrm[k], 0, cloud.normals.data()->data() + k, 3);
    used[nrm[k]] = true;
  }
  for (size_t f = 0; f < h.fields.size(); ++f) {
    const PcdField& field = h.fields[f];
    if (used[f] || field.name == "_") continue;
    if (is_packed_color(field) && !cloud.has_colors()) {
      copy_colors(h, l, f, cloud);
      continue;
    }
    for (size_t c = 0; c < field.count; ++c) {
      const std::string name = field.count == 1 ? field.name : field.name + "_" + std::to_string(c);
      copy_column(h, l, f, c, cloud.add_scalar(name).values.data(), 1);
    }
  }
  mark_validity(cloud);
  return cloud;
}

PointCloud read_pcd_unguarded(const std::filesystem::path& path, const std::string& file) {
  const io_detail::MappedFile mapped(path);
  const std::string_view bytes = mapped.bytes();
  const PcdHeader h = pcd_detail::parse_header(bytes, file);
  if (h.points > static_cast<size_t>(INT_MAX))
    throw input_error(file, "POINTS", "too many points: " + std::to_string(h.points));
  std::vector<char> records;
  Layout layout;
  switch (h.data) {
    case PcdHeader::Data::Ascii:
      records = ascii_records(h, bytes, file);
      layout = point_major(h, records.data());
      break;
    case PcdHeader::Data::Binary: {
      const size_t avail = bytes.size() - h.data_offset;
      if (h.points > avail / h.record_size())
        throw input_error(file, "DATA",
                          "truncated binary data: " + std::to_string(h.points) + " points of " +
                              std::to_string(h.record_size()) + " bytes need more than the " +
                              std::to_string(avail) + " bytes left");
      layout = point_major(h, bytes.data() + h.data_offset);
      break;
    }
    case PcdHeader::Data::BinaryCompressed:
      records = decompress(h, bytes, file);
      layout = field_major(h, records.data());
      break;
  }
  return to_cloud(h, layout, file);
}

}  // namespace

PointCloud read_pcd(const std::filesystem::path& path) {
  const std::string file = path.string();
  return io_detail::reader_boundary(file, [&] { return read_pcd_unguarded(path, file); });
}

}  // namespace inspect3d
