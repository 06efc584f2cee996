#pragma once
// Hand-packing of MAT v5 files for the readers' tests (MathWorks "MAT-File Format": a 128-byte
// header, then tagged data elements padded to 8 bytes). Little-endian host only, as the readers'
// tests assert.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace inspect3d::test {

template <typename T>
void append(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

/// The 128-byte header: text, subsystem offset, version 0x0100, "IM" (little-endian writer).
inline std::string mat_header(const std::string& writer) {
  std::string h = "MATLAB 5.0 MAT-file, written by " + writer;
  h.resize(116, ' ');
  h.append(8, '\0');
  append<std::uint16_t>(h, 0x0100);
  return h + "IM";
}

/// A data element: tag + payload padded to 8 bytes.
inline std::string element(std::uint32_t type, const std::string& payload) {
  std::string e;
  append(e, type);
  append<std::uint32_t>(e, static_cast<std::uint32_t>(payload.size()));
  e += payload;
  e.resize((e.size() + 7) / 8 * 8, '\0');
  return e;
}

/// A real double miMATRIX: flags (mxDOUBLE_CLASS), dims, name, real part.
inline std::string double_matrix(const std::vector<std::int32_t>& dims, const std::string& name,
                                 const std::vector<double>& v) {
  std::string flags, d, values;
  append<std::uint32_t>(flags, 6);
  append<std::uint32_t>(flags, 0);
  for (std::int32_t x : dims) append(d, x);
  for (double x : v) append(values, x);
  return element(14, element(6, flags) + element(5, d) + element(1, name) + element(9, values));
}

}  // namespace inspect3d::test
