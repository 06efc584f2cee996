#pragma once
// zlib inflate for the MAT v5 reader (miCOMPRESSED elements are zlib streams, RFC 1950).
// Internal to inspect3d_core (not installed).
#include <cstdint>
#include <string>
#include <vector>

namespace inspect3d::io_detail {

/// Inflates one complete zlib stream of `size` bytes. `expected_max` bounds the output (a
/// corrupt stream cannot exhaust memory). InputError naming `where` when the stream is corrupt, it
/// ends early (truncated file) or it holds more than expected_max.
[[nodiscard]] std::vector<std::uint8_t> inflate_zlib(const std::uint8_t* data, size_t size,
                                                     size_t expected_max, const std::string& where);
/// The first `prefix` bytes of the stream (fewer when it is shorter), to read a header without
/// inflating everything. Same errors, except that a longer stream is not one.
[[nodiscard]] std::vector<std::uint8_t> inflate_zlib_prefix(const std::uint8_t* data, size_t size,
                                                            size_t prefix,
                                                            const std::string& where);

}  // namespace inspect3d::io_detail
