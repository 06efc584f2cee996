// zlib inflate for the MAT v5 reader.
#include "core/zlib_inflate.hpp"

#include <zlib.h>

#include <algorithm>

#include "inspect3d/core/error.hpp"

namespace inspect3d::io_detail {

namespace {

std::vector<std::uint8_t> inflate_impl(const std::uint8_t* data, size_t size, size_t expected_max,
                                       bool prefix_only, const std::string& where) {
  z_stream s{};
  if (inflateInit(&s) != Z_OK) throw InputError(where + ": zlib inflateInit failed");
  std::vector<std::uint8_t> out(std::min<size_t>(expected_max, std::max<size_t>(64, 4 * size)));
  s.next_in = const_cast<Bytef*>(data);
  size_t produced = 0;
  int rc = Z_OK;
  while (rc == Z_OK) {
    if (produced == out.size()) {
      if (out.size() >= expected_max) break;  // the prefix, or more than the element can hold
      out.resize(std::min(expected_max, 2 * out.size()));
    }
    // uInt chunks: both counts are 32-bit in zlib's interface.
    const size_t in_left = size - (reinterpret_cast<const std::uint8_t*>(s.next_in) - data);
    s.avail_in = static_cast<uInt>(std::min<size_t>(in_left, 1u << 30));
    s.next_out = out.data() + produced;
    s.avail_out = static_cast<uInt>(std::min<size_t>(out.size() - produced, 1u << 30));
    const uInt before = s.avail_out;
    rc = inflate(&s, Z_NO_FLUSH);
    produced += before - s.avail_out;
    if (rc == Z_BUF_ERROR && s.avail_in == 0) break;  // input ended before the stream did
    if (rc == Z_BUF_ERROR) rc = Z_OK;                 // output full: grow and go on
  }
  const char* msg = s.msg;
  inflateEnd(&s);
  if (rc == Z_STREAM_END || (prefix_only && produced == expected_max)) {
    out.resize(produced);
    return out;
  }
  if (rc == Z_OK || rc == Z_BUF_ERROR)
    throw InputError(where + ": compressed data ends early or exceeds " +
                     std::to_string(expected_max) + " bytes (truncated or corrupt file)");
  throw InputError(where + ": corrupt compressed data (zlib: " +
                   (msg ? msg : "error " + std::to_string(rc)) + ")");
}

}  // namespace

std::vector<std::uint8_t> inflate_zlib(const std::uint8_t* data, size_t size, size_t expected_max,
                                       const std::string& where) {
  return inflate_impl(data, size, expected_max, false, where);
}

std::vector<std::uint8_t> inflate_zlib_prefix(const std::uint8_t* data, size_t size, size_t prefix,
                                              const std::string& where) {
  return inflate_impl(data, size, prefix, true, where);
}

}  // namespace inspect3d::io_detail
