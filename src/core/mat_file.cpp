// MAT v5 reader (include/inspect3d/core/mat_file.hpp). Format: MathWorks "MAT-File Format"
// (level 5): tags are {uint32 type, uint32 bytes}, data padded to 8 bytes; a tag whose upper
// 16 bits are non-zero is a "small element" {uint16 type, uint16 bytes, 4 data bytes}.
#include "inspect3d/core/mat_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>

#include "core/io_detail.hpp"
#include "core/zlib_inflate.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d {

namespace {

using io_detail::ScalarType;

constexpr size_t kHeaderBytes = 128;
constexpr std::uint32_t miMATRIX = 14, miCOMPRESSED = 15, miINT8 = 1, miINT32 = 5, miUINT32 = 6;
constexpr std::uint32_t mxDOUBLE = 6, mxUINT8 = 9;
constexpr std::uint32_t kComplexFlag = 0x800, kLogicalFlag = 0x200;

/// One data element located in a byte range.
struct Element {
  std::uint32_t type = 0;
  size_t bytes = 0;
  const std::uint8_t* data = nullptr;
};

/// Walks the data elements of a byte range; `where` names the file (and variable) for errors.
class ElementReader {
 public:
  ElementReader(const std::uint8_t* data, size_t size, std::string where)
      : data_(data), size_(size), where_(std::move(where)) {}
  [[nodiscard]] bool done() const { return pos_ >= size_; }
  [[nodiscard]] size_t position() const { return pos_; }
  /// Type of the next element without consuming it.
  std::uint32_t peek_type(const std::string& what) const {
    if (size_ - pos_ < 8) fail(what, "tag truncated (" + std::to_string(size_ - pos_) + " bytes)");
    return load32(pos_);
  }

  /// Next element; `padded` = its data is followed by padding to 8 bytes (all elements except
  /// top-level miCOMPRESSED ones, whose byte count is exact).
  Element next(const std::string& what, bool padded = true) {
    if (size_ - pos_ < 8) fail(what, "tag truncated (" + std::to_string(size_ - pos_) + " bytes)");
    Element e;
    const std::uint32_t word = load32(pos_);
    if (word >> 16) {  // small element: type and size share the first word, data in the second
      e.type = word & 0xffff, e.bytes = word >> 16, e.data = data_ + pos_ + 4;
      if (e.bytes > 4) fail(what, "small element of " + std::to_string(e.bytes) + " bytes");
      pos_ += 8;
      return e;
    }
    e.type = word, e.bytes = load32(pos_ + 4), e.data = data_ + pos_ + 8;
    const size_t rest = size_ - pos_ - 8;
    if (e.bytes > rest)
      fail(what, "element of " + std::to_string(e.bytes) + " bytes at offset " +
                     std::to_string(pos_) + " runs past the end (" + std::to_string(size_) +
                     " bytes): truncated file");
    // Padding of the last element may be missing; it carries no data.
    pos_ += 8 + std::min(rest, padded ? (e.bytes + 7) / 8 * 8 : e.bytes);
    return e;
  }

  [[noreturn]] void fail(const std::string& what, const std::string& why) const {
    throw input_error(where_, what, why);
  }

 private:
  [[nodiscard]] std::uint32_t load32(size_t at) const {
    return io_detail::load<std::uint32_t>(reinterpret_cast<const char*>(data_ + at), false);
  }
  const std::uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  std::string where_;
};

std::optional<ScalarType> storage_type(std::uint32_t mi) {
  switch (mi) {
    case 1:
      return ScalarType::Int8;
    case 2:
      return ScalarType::UInt8;
    case 3:
      return ScalarType::Int16;
    case 4:
      return ScalarType::UInt16;
    case 5:
      return ScalarType::Int32;
    case 6:
      return ScalarType::UInt32;
    case 7:
      return ScalarType::Float32;
    case 9:
      return ScalarType::Float64;
    case 12:
      return ScalarType::Int64;
    case 13:
      return ScalarType::UInt64;
    default:
      return std::nullopt;
  }
}

std::string class_name(std::uint32_t mx) {
  static const char* names[] = {"unknown", "cell",   "struct", "object", "char",    "sparse",
                                "double",  "single", "int8",   "uint8",  "int16",   "uint16",
                                "int32",   "uint32", "int64",  "uint64", "function"};
  return mx < std::size(names) ? names[mx] : "class " + std::to_string(mx);
}

std::vector<size_t> read_dims(const Element& e, const ElementReader& r) {
  if (e.type != miINT32 || e.bytes < 8 || e.bytes % 4)
    r.fail("dimensions", "expected miINT32 with >= 2 values, got type " + std::to_string(e.type) +
                             ", " + std::to_string(e.bytes) + " bytes");
  std::vector<size_t> dims;
  std::optional<size_t> numel = 1;
  std::string text;  // "65536 x 65536 x ..." for messages
  for (size_t i = 0; i < e.bytes / 4; ++i) {
    const auto d =
        io_detail::load<std::int32_t>(reinterpret_cast<const char*>(e.data) + 4 * i, false);
    if (d < 0) r.fail("dimensions", "negative size " + std::to_string(d));
    dims.push_back(static_cast<size_t>(d));
    text += (i ? " x " : "") + std::to_string(d);
    if (numel) numel = io_detail::checked_mul(*numel, dims.back());
  }
  // Checked so that a product that wraps (65536^4 = 2^64 -> 0) is not taken for an empty array.
  if (!numel) r.fail("dimensions", text + ": the element count overflows 64 bits");
  return dims;
}

// Converts the real-part element to the array's class (values of any numeric storage type).
void read_values(const Element& e, MatArray& a, const ElementReader& r) {
  const std::optional<ScalarType> st = storage_type(e.type);
  if (!st) r.fail("real part", "non-numeric storage type " + std::to_string(e.type));
  const size_t width = io_detail::scalar_size(*st), n = a.numel();  // read_dims checked n
  // The values must be in the element: nothing is allocated beyond what the file holds.
  const std::optional<size_t> bytes = io_detail::checked_mul(n, width);
  if (!bytes || e.bytes != *bytes)
    r.fail("real part", std::to_string(e.bytes) + " bytes for " + std::to_string(n) +
                            " elements of " + std::to_string(width) + " bytes");
  const char* p = reinterpret_cast<const char*>(e.data);
  if (a.type == MatClass::Double) {
    a.doubles.resize(n);
    io_detail::with_type(*st, [&](auto t) {
      using T = decltype(t);
      for (size_t i = 0; i < n; ++i)
        a.doubles[i] = static_cast<double>(io_detail::load<T>(p + i * sizeof(T), false));
    });
    return;
  }
  a.uint8s.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const double v = io_detail::load_as_double(p + i * width, *st, false);
    if (!(v >= 0 && v <= 255 && v == std::floor(v)))
      r.fail("real part", "value " + std::to_string(v) + " is not a uint8");
    a.uint8s[i] = static_cast<std::uint8_t>(v);
  }
}

// Array flags, dimensions and name of a miMATRIX body.
MatArray read_matrix_header(ElementReader& r, std::uint32_t& flags) {
  const Element f = r.next("array flags");
  if (f.type != miUINT32 || f.bytes != 8) r.fail("array flags", "malformed");
  flags = io_detail::load<std::uint32_t>(reinterpret_cast<const char*>(f.data), false);
  MatArray a;
  a.dims = read_dims(r.next("dimensions"), r);
  const Element name = r.next("array name");
  if (name.type != miINT8) r.fail("array name", "type " + std::to_string(name.type));
  a.name.assign(reinterpret_cast<const char*>(name.data), name.bytes);
  return a;
}

/// Parses one miMATRIX body; nullopt when its name is not wanted.
std::optional<MatArray> read_matrix(const std::uint8_t* data, size_t size, const std::string& file,
                                    const std::vector<std::string>& names) {
  ElementReader r(data, size, file);
  std::uint32_t flags = 0;
  MatArray a = read_matrix_header(r, flags);
  if (!names.empty() && std::find(names.begin(), names.end(), a.name) == names.end())
    return std::nullopt;
  ElementReader body(data + r.position(), size - r.position(),
                     file + ": variable '" + a.name + "'");
  const std::uint32_t mx = flags & 0xff;
  if (mx != mxDOUBLE && mx != mxUINT8)
    body.fail("class", class_name(mx) + " arrays are not supported (only double and uint8)");
  if (flags & kComplexFlag) body.fail("class", "complex arrays are not supported");
  a.type = mx == mxDOUBLE ? MatClass::Double : MatClass::UInt8;
  a.logical = (flags & kLogicalFlag) != 0;
  read_values(body.next("real part"), a, body);
  return a;
}

MatFile read_header(const io_detail::MappedFile& file, const std::string& where) {
  const std::string_view b = file.bytes();
  if (b.size() < kHeaderBytes)
    throw input_error(
        where, "header",
        "file has " + std::to_string(b.size()) + " bytes, a MAT header needs 128: truncated file");
  if (b.substr(0, 6) != "MATLAB") throw input_error(where, "header", "not a MATLAB MAT-file");
  if (b.substr(126, 2) != "IM")
    throw input_error(where, "endian indicator",
                      b.substr(126, 2) == "MI" ? "big-endian files are not supported"
                                               : "not a level-5 MAT-file (v7.3/HDF5 or older)");
  const auto version = io_detail::load<std::uint16_t>(b.data() + 124, false);
  if (version != 0x0100)
    throw input_error(where, "version", std::to_string(version) + " (expected 256)");
  MatFile m;
  m.path = where;
  m.header_text.assign(b.data(), 116);
  m.header_text.erase(m.header_text.find_last_not_of(" \0", std::string::npos, 2) + 1);
  return m;
}

// The variable name in the first bytes of an inflated miCOMPRESSED element; nullopt when they do
// not hold the whole matrix header (the element is then inflated and parsed in full).
std::optional<std::string> peek_name(const std::vector<std::uint8_t>& head,
                                     const std::string& where) {
  try {
    ElementReader peek(head.data(), head.size(), where);
    if (peek.peek_type("compressed element") != miMATRIX || head.size() < 8) return std::nullopt;
    ElementReader inner(head.data() + 8, head.size() - 8, where);
    std::uint32_t flags = 0;
    return read_matrix_header(inner, flags).name;
  } catch (const InputError&) {
    return std::nullopt;
  }
}

// Inflates a miCOMPRESSED element, which holds exactly one miMATRIX element.
std::vector<std::uint8_t> inflate_element(const Element& e, const std::string& where,
                                          const std::vector<std::string>& names) {
  // Deflate cannot expand more than ~1032:1, which bounds what a corrupt stream can claim.
  const size_t bound = e.bytes * 1032 + 64;
  if (!names.empty()) {  // read the name first, to skip unwanted variables cheaply
    const std::optional<std::string> name =
        peek_name(io_detail::inflate_zlib_prefix(e.data, e.bytes, 512, where), where);
    if (name && std::find(names.begin(), names.end(), *name) == names.end()) return {};
  }
  return io_detail::inflate_zlib(e.data, e.bytes, bound, where);
}

}  // namespace

size_t MatArray::numel() const {
  size_t n = 1;
  for (size_t d : dims) n *= d;
  return n;
}

const MatArray* MatFile::find(const std::string& name) const {
  for (const MatArray& a : arrays)
    if (a.name == name) return &a;
  return nullptr;
}

const MatArray& MatFile::at(const std::string& name) const {
  const MatArray* a = find(name);
  if (!a) throw input_error(path, name, "no such variable (or not read)");
  return *a;
}

namespace {

MatFile read_mat_unguarded(const std::filesystem::path& path, const std::string& where,
                           const std::vector<std::string>& names) {
  const io_detail::MappedFile file(path);
  MatFile m = read_header(file, where);
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(file.bytes().data());
  ElementReader top(bytes + kHeaderBytes, file.bytes().size() - kHeaderBytes, where);
  while (!top.done()) {
    // Compressed elements are not padded; probe the type before choosing how to step over it.
    const Element e = top.next("data element", top.peek_type("data element") != miCOMPRESSED);
    std::optional<MatArray> a;
    if (e.type == miMATRIX) {
      if (e.bytes > 0) a = read_matrix(e.data, e.bytes, where, names);
    } else if (e.type == miCOMPRESSED) {
      const std::vector<std::uint8_t> raw = inflate_element(e, where, names);
      if (raw.empty()) continue;  // a variable that was not requested
      ElementReader inner(raw.data(), raw.size(), where);
      const Element me = inner.next("compressed element");
      if (me.type != miMATRIX)
        top.fail("compressed element", "holds type " + std::to_string(me.type));
      if (me.bytes > 0) a = read_matrix(me.data, me.bytes, where, names);
    }  // other top-level types (subsystem data, ...) are skipped
    if (a) m.arrays.push_back(std::move(*a));
  }
  return m;
}

}  // namespace

MatFile read_mat_file(const std::filesystem::path& path, const std::vector<std::string>& names) {
  const std::string where = path.string();
  return io_detail::reader_boundary(where, [&] { return read_mat_unguarded(path, where, names); });
}

}  // namespace inspect3d
