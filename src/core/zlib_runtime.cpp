// zlib inflate resolved at run time (see zlib_runtime.hpp for why).
#include "core/zlib_runtime.hpp"

#include <dlfcn.h>
#include <zlib.h>

#include <algorithm>

#include "inspect3d/core/error.hpp"

namespace inspect3d::io_detail {

namespace {

struct ZlibFunctions {
  decltype(&::inflateInit_) init = nullptr;
  decltype(&::inflate) inflate = nullptr;
  decltype(&::inflateEnd) end = nullptr;
  std::string error;  ///< why the functions are missing, empty when found
};

ZlibFunctions load_zlib() {
  ZlibFunctions z;
  void* lib = dlopen("libz.so.1", RTLD_NOW | RTLD_LOCAL);
  if (!lib) {
    const char* e = dlerror();
    z.error = std::string("cannot load zlib (libz.so.1): ") + (e ? e : "unknown error");
    return z;
  }
  // The handle is kept for the life of the process (the library is never unloaded).
  z.init = reinterpret_cast<decltype(&::inflateInit_)>(dlsym(lib, "inflateInit_"));
  z.inflate = reinterpret_cast<decltype(&::inflate)>(dlsym(lib, "inflate"));
  z.end = reinterpret_cast<decltype(&::inflateEnd)>(dlsym(lib, "inflateEnd"));
  if (!z.init || !z.inflate || !z.end) z.error = "libz.so.1 lacks inflateInit_/inflate/inflateEnd";
  return z;
}

const ZlibFunctions& zlib() {
  static const ZlibFunctions z = load_zlib();  // thread-safe one-time initialisation
  return z;
}

std::vector<std::uint8_t> inflate_impl(const std::uint8_t* data, size_t size, size_t expected_max,
                                       bool prefix_only, const std::string& where) {
  const ZlibFunctions& z = zlib();
  if (!z.error.empty()) throw InputError(where + ": " + z.error);
  z_stream s{};
  if (z.init(&s, ZLIB_VERSION, static_cast<int>(sizeof(z_stream))) != Z_OK)
    throw InputError(where + ": zlib inflateInit failed");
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
    rc = z.inflate(&s, Z_NO_FLUSH);
    produced += before - s.avail_out;
    if (rc == Z_BUF_ERROR && s.avail_in == 0) break;  // input ended before the stream did
    if (rc == Z_BUF_ERROR) rc = Z_OK;                 // output full: grow and go on
  }
  const char* msg = s.msg;
  z.end(&s);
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
