#pragma once
// Minimal NumPy .npy (format 1.0) writer and reader for 2-D little-endian float arrays, so tests
// and benchmarks can hand points to the Python peers (scripts/deviation_open3d_peer.py) and read
// their answers back without a text round trip (which would round the coordinates).
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

namespace inspect3d::test {

/// Writes rows x cols float32 values (row-major) as a C-order .npy array.
inline void write_npy_f32(const std::filesystem::path& path, const std::vector<float>& values,
                          size_t rows, size_t cols) {
  if (values.size() != rows * cols) throw std::runtime_error("write_npy_f32: size mismatch");
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" +
                       std::to_string(rows) + ", " + std::to_string(cols) + "), }";
  // Magic (6) + version (2) + length (2) + header + '\n' must be a multiple of 64 bytes.
  const size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header += '\n';
  std::ofstream out(path, std::ios::binary);
  out.write("\x93NUMPY\x01\x00", 8);
  const auto len = static_cast<std::uint16_t>(header.size());
  const char len_bytes[2] = {static_cast<char>(len & 0xff), static_cast<char>(len >> 8)};
  out.write(len_bytes, 2);
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  out.write(reinterpret_cast<const char*>(values.data()),
            static_cast<std::streamsize>(values.size() * sizeof(float)));
  if (!out) throw std::runtime_error("write_npy_f32: cannot write " + path.string());
}

struct NpyArray {
  size_t rows = 0, cols = 0;
  std::vector<double> values;  ///< row-major
  [[nodiscard]] double at(size_t r, size_t c) const { return values[r * cols + c]; }
};

/// Reads a 2-D C-order '<f8' or '<f4' .npy array (values widened to double).
inline NpyArray read_npy(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[10];
  if (!in.read(magic, 10) || std::memcmp(magic, "\x93NUMPY\x01", 7) != 0)
    throw std::runtime_error("read_npy: " + path.string() + " is not a .npy 1.x file");
  const size_t len = static_cast<unsigned char>(magic[8]) |
                     static_cast<size_t>(static_cast<unsigned char>(magic[9])) << 8;
  std::string header(len, '\0');
  in.read(header.data(), static_cast<std::streamsize>(len));
  std::smatch m;
  const std::regex shape(R"('shape': \((\d+), (\d+)\))"), descr(R"('descr': '<f([48])')");
  if (!std::regex_search(header, m, shape) || header.find("'fortran_order': False") == header.npos)
    throw std::runtime_error("read_npy: " + path.string() + ": need a 2-D C-order array");
  NpyArray a;
  a.rows = std::stoul(m[1]);
  a.cols = std::stoul(m[2]);
  if (!std::regex_search(header, m, descr))
    throw std::runtime_error("read_npy: " + path.string() + ": need '<f8' or '<f4'");
  a.values.resize(a.rows * a.cols);
  if (m[1] == "8") {
    in.read(reinterpret_cast<char*>(a.values.data()),
            static_cast<std::streamsize>(a.values.size() * sizeof(double)));
  } else {
    std::vector<float> f(a.values.size());
    in.read(reinterpret_cast<char*>(f.data()), static_cast<std::streamsize>(f.size() * 4));
    for (size_t i = 0; i < f.size(); ++i) a.values[i] = f[i];
  }
  if (!in) throw std::runtime_error("read_npy: " + path.string() + " is truncated");
  return a;
}

}  // namespace inspect3d::test
