#pragma once
// Helpers shared by the PLY, PCD and STL readers/writers: scalar types of binary records,
// byte-order aware loads and stores, whole-file reads and a line cursor for text headers.
// Internal to inspect3d_core (not installed).
#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <new>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "inspect3d/core/error.hpp"

namespace inspect3d::io_detail {

/// Scalar types of PLY properties and PCD fields.
enum class ScalarType {
  Int8,
  UInt8,
  Int16,
  UInt16,
  Int32,
  UInt32,
  Int64,
  UInt64,
  Float32,
  Float64
};

[[nodiscard]] size_t scalar_size(ScalarType t);
[[nodiscard]] bool is_integer(ScalarType t);
/// PLY names: char/uchar/short/ushort/int/uint/float/double and int8/.../float32/float64.
[[nodiscard]] std::optional<ScalarType> ply_type_from_name(std::string_view name);

template <typename T>
T byte_swapped(T v) {
  static_assert(std::is_trivially_copyable_v<T>);
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  std::memcpy(&v, b, sizeof(T));
  return v;
}

/// Loads a T stored at p (any alignment) in the file's byte order.
template <typename T>
T load(const char* p, bool swap) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return swap ? byte_swapped(v) : v;
}

/// Stores v at p in the requested byte order; returns p + sizeof(T).
template <typename T>
char* store(char* p, T v, bool swap) {
  if (swap) v = byte_swapped(v);
  std::memcpy(p, &v, sizeof(T));
  return p + sizeof(T);
}

/// Calls f(T{}) with the C++ type of `t`, so loops over values can be instantiated per type.
template <typename F>
decltype(auto) with_type(ScalarType t, F&& f) {
  switch (t) {
    case ScalarType::Int8:
      return f(std::int8_t{});
    case ScalarType::UInt8:
      return f(std::uint8_t{});
    case ScalarType::Int16:
      return f(std::int16_t{});
    case ScalarType::UInt16:
      return f(std::uint16_t{});
    case ScalarType::Int32:
      return f(std::int32_t{});
    case ScalarType::UInt32:
      return f(std::uint32_t{});
    case ScalarType::Int64:
      return f(std::int64_t{});
    case ScalarType::UInt64:
      return f(std::uint64_t{});
    case ScalarType::Float32:
      return f(float{});
    case ScalarType::Float64:
      break;
  }
  return f(double{});
}

/// Loads one value of type t at p as double.
[[nodiscard]] double load_as_double(const char* p, ScalarType t, bool swap);

/// True when files in `little_endian` order need swapping on this machine.
[[nodiscard]] constexpr bool needs_swap(bool file_is_little_endian) {
  return file_is_little_endian != (std::endian::native == std::endian::little);
}

/// A whole file mapped read-only (prefaulted), so readers see it as one byte range without
/// copying it into a fresh buffer. InputError naming the file when missing or unreadable.
/// Inputs must not be truncated by another process while mapped (that would raise SIGBUS).
class MappedFile {
 public:
  explicit MappedFile(const std::filesystem::path& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  [[nodiscard]] std::string_view bytes() const { return {data_, size_}; }

 private:
  const char* data_ = nullptr;
  size_t size_ = 0;
};

/// Writes a file through a ~1 MiB buffer, so large outputs never need a buffer of their size.
/// Errors throw InputError naming `reported` (the final path, not the temporary).
class FileWriter {
 public:
  FileWriter(const std::filesystem::path& tmp, const std::filesystem::path& reported);
  ~FileWriter();
  FileWriter(const FileWriter&) = delete;
  FileWriter& operator=(const FileWriter&) = delete;

  void write(const char* data, size_t size);
  void write(std::string_view text) { write(text.data(), text.size()); }
  /// Writes `count` fixed-size records; fill(dst, i) writes record i at dst.
  template <typename Fill>
  void records(size_t record_size, size_t count, Fill&& fill) {
    const size_t per_block =
        std::max<size_t>(1, (size_t{1} << 20) / std::max<size_t>(1, record_size));
    block_.resize(per_block * record_size);
    for (size_t first = 0; first < count; first += per_block) {
      const size_t n = std::min(per_block, count - first);
      for (size_t i = 0; i < n; ++i) fill(block_.data() + i * record_size, first + i);
      write(block_.data(), n * record_size);
    }
  }
  /// Flushes and closes; must be called for the file to count as written.
  void close();

 private:
  std::FILE* file_ = nullptr;
  std::string reported_;
  std::vector<char> block_;
};

/// Parses a whole token as a number (decimal, exponent, nan, inf). False when not numeric.
[[nodiscard]] bool parse_number(std::string_view token, double& out);
/// Next whitespace-separated token of `line` (consumed from it); empty when none is left.
[[nodiscard]] std::string_view next_token(std::string_view& line);
/// Appends the shortest text that reads back as exactly `v`.
void append_number(std::string& out, double v);
void append_number(std::string& out, float v);

/// Walks a byte buffer line by line ("\n" or "\r\n"), counting lines from 1.
class LineCursor {
 public:
  /// Starts at byte `pos`; `lines_before` = number of the line before it (for messages).
  LineCursor(const char* data, size_t size, size_t pos = 0, size_t lines_before = 0)
      : data_(data), size_(size), pos_(pos), line_no_(lines_before) {}
  /// Next line without its terminator; false at the end of the buffer.
  bool next(std::string_view& line);
  /// Like next, but skips lines that are empty or only whitespace.
  bool next_nonblank(std::string_view& line);
  [[nodiscard]] size_t line_number() const { return line_no_; }
  [[nodiscard]] size_t position() const { return pos_; }
  [[nodiscard]] size_t remaining() const { return size_ - pos_; }

 private:
  const char* data_;
  size_t size_;
  size_t pos_;
  size_t line_no_;
};

/// "line 12" for messages.
[[nodiscard]] std::string line_field(size_t line_no);

/// a * b, or nullopt when the product does not fit in size_t (sizes read from files).
[[nodiscard]] inline std::optional<size_t> checked_mul(size_t a, size_t b) {
  size_t r = 0;
  if (__builtin_mul_overflow(a, b, &r)) return std::nullopt;
  return r;
}

/// The reader boundary: runs read() and lets only InputError out. Readers bound every size before
/// allocating, so these conversions are a last line of defence: std::bad_alloc becomes "out of
/// memory", any other std::exception (length_error, invalid_argument, ...) a message naming
/// `file`.
template <typename Read>
decltype(auto) reader_boundary(const std::string& file, Read&& read) {
  try {
    return read();
  } catch (const InputError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw input_error(file, "", "out of memory while reading the file");
  } catch (const std::exception& e) {
    throw input_error(file, "", std::string("cannot read: ") + e.what());
  }
}

}  // namespace inspect3d::io_detail
