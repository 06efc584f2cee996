#include "inspect3d/core/image_io.hpp"

#include <charconv>
#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <optional>

#include "core/image_detail.hpp"
#include "core/io_detail.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d {

namespace fs = std::filesystem;

ImageHeader read_image_header(const fs::path& path) {
  const std::string file = path.string();
  return io_detail::reader_boundary(file, [&] {
    const io_detail::MappedFile mapped(path);
    return image_detail::parse_image_header(mapped.bytes(), file);
  });
}

namespace {

/// Decodes a file whose header was checked; the pixels must have the header's size.
cv::Mat decode_gray(const fs::path& path, const ImageHeader& header) {
  cv::Mat m;
  try {
    // Grayscale at the file's bit depth: colour JPEGs give their luma channel as decoded (the
    // same values OpenCV's IMREAD_GRAYSCALE gives), without a round trip through BGR.
    m = cv::imread(path.string(), cv::IMREAD_ANYDEPTH);
  } catch (const cv::Exception& e) {
    throw input_error(path.string(), "", std::string("cannot decode image: ") + e.what());
  }
  if (m.empty())
    throw input_error(path.string(), "", "cannot decode image (corrupt or unknown format)");
  if (m.cols != header.width || m.rows != header.height)
    throw input_error(path.string(), "",
                      "decoded " + std::to_string(m.cols) + " x " + std::to_string(m.rows) +
                          " px, but the header says " + std::to_string(header.width) + " x " +
                          std::to_string(header.height));
  return m;
}

GrayImageFile read_gray_unguarded(const fs::path& path, const std::string& file) {
  ImageHeader header;
  {  // size and completeness from the bytes, before OpenCV allocates or libpng prints anything
    const io_detail::MappedFile mapped(path);
    header = image_detail::parse_image_header(mapped.bytes(), file);
    if (header.format == "PNG") image_detail::check_png_complete(mapped.bytes(), file);
  }
  const cv::Mat m = decode_gray(path, header);
  if (m.channels() != 1) throw input_error(file, "", "unsupported channel count");
  GrayImageFile out;
  if (m.depth() == CV_8U) {
    out.file_bits = 8;
  } else if (m.depth() == CV_16U) {
    out.file_bits = 16;
  } else {
    throw input_error(file, "", "unsupported bit depth (need 8- or 16-bit)");
  }
  out.values = ImageF(m.cols, m.rows);
  cv::Mat dst(m.rows, m.cols, CV_32F, out.values.pixels.data());
  m.convertTo(dst, CV_32F);
  return out;
}

}  // namespace

GrayImageFile read_gray_image(const fs::path& path) {
  const std::string file = path.string();
  return io_detail::reader_boundary(file, [&] { return read_gray_unguarded(path, file); });
}

namespace {
template <typename T>
void write_png_impl(const fs::path& path, const Image<T>& img, int type) {
  cv::Mat m(img.height, img.width, type, const_cast<T*>(img.pixels.data()));
  write_atomically(path, [&](const fs::path& tmp) {
    // The temporary keeps a .png ending so imwrite picks the PNG encoder.
    fs::path tmp_png = tmp;
    tmp_png += ".png";
    if (!cv::imwrite(tmp_png.string(), m)) throw input_error(path.string(), "", "cannot write PNG");
    fs::rename(tmp_png, tmp);
  });
}
}  // namespace

void write_png(const fs::path& path, const ImageU8& img) { write_png_impl(path, img, CV_8UC1); }
void write_png(const fs::path& path, const ImageU16& img) { write_png_impl(path, img, CV_16UC1); }

void write_npy(const fs::path& path, const std::vector<float>& data,
               const std::vector<size_t>& shape) {
  std::string dims;
  size_t count = 1;
  for (size_t i = 0; i < shape.size(); ++i) {
    dims += std::to_string(shape[i]) + (shape.size() == 1 || i + 1 < shape.size() ? ", " : "");
    count *= shape[i];
  }
  if (count != data.size()) throw Error("write_npy: shape does not match data size");
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + dims + "), }";
  // Magic (6) + version (2) + header length (2) + header, padded with spaces to a multiple of 64
  // and ended by '\n', as the .npy 1.0 format requires.
  const size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header.push_back('\n');
  write_atomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    const char magic[] = "\x93NUMPY\x01\x00";
    out.write(magic, 8);
    const uint16_t len = static_cast<uint16_t>(header.size());
    out.put(static_cast<char>(len & 0xff));
    out.put(static_cast<char>(len >> 8));
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    out.write(reinterpret_cast<const char*>(data.data()),
              static_cast<std::streamsize>(data.size() * sizeof(float)));
    if (!out) throw input_error(path.string(), "", "cannot write .npy");
  });
}

namespace {

/// The dimensions of the header's 'shape': (d0, d1, ...) tuple, each a non-negative decimal.
std::vector<size_t> npy_shape(const std::string& header, const std::string& file) {
  const size_t key = header.find("'shape'");
  const size_t open = header.find('(', key == std::string::npos ? 0 : key);
  const size_t close = open == std::string::npos ? open : header.find(')', open);
  if (key == std::string::npos || close == std::string::npos)
    throw input_error(file, "shape", "missing");
  std::vector<size_t> shape;
  std::string_view rest(header.data() + open + 1, close - open - 1);
  while (!rest.empty()) {
    const size_t comma = std::min(rest.find(','), rest.size());
    std::string_view tok = rest.substr(0, comma);
    rest.remove_prefix(std::min(comma + 1, rest.size()));
    while (!tok.empty() && tok.front() == ' ') tok.remove_prefix(1);
    while (!tok.empty() && tok.back() == ' ') tok.remove_suffix(1);
    if (tok.empty()) continue;  // the trailing comma of a 1-tuple
    size_t d = 0;
    const auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), d);
    if (ec != std::errc() || ptr != tok.data() + tok.size())
      throw input_error(file, "shape",
                        "dimension '" + std::string(tok.substr(0, 40)) +
                            "' is not a non-negative integer that fits 64 bits");
    shape.push_back(d);
  }
  return shape;
}

std::string shape_text(const std::vector<size_t>& shape) {
  std::string t = "(";
  for (size_t i = 0; i < shape.size(); ++i) t += (i ? ", " : "") + std::to_string(shape[i]);
  return t + ")";
}

NpyArray read_npy_unguarded(const fs::path& path, const std::string& file) {
  const std::string bytes = read_text_file(path);
  if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0)
    throw input_error(file, "", "not a .npy file");
  if (bytes[6] != 1) throw input_error(file, "version", "only .npy version 1.0 is supported");
  const size_t hlen = static_cast<unsigned char>(bytes[8]) |
                      (static_cast<size_t>(static_cast<unsigned char>(bytes[9])) << 8);
  if (bytes.size() < 10 + hlen) throw input_error(file, "", "truncated .npy header");
  const std::string header = bytes.substr(10, hlen);
  if (header.find("'<f4'") == std::string::npos ||
      header.find("'fortran_order': False") == std::string::npos)
    throw input_error(file, "descr", "only little-endian float32 C-order arrays are supported");
  NpyArray a;
  a.shape = npy_shape(header, file);
  // Checked products: (2^32, 2^32) must not wrap to an empty array, nor 2^62 values to 0 bytes.
  std::optional<size_t> count = 1;
  for (size_t d : a.shape)
    if (count) count = io_detail::checked_mul(*count, d);
  const std::optional<size_t> data_bytes =
      count ? io_detail::checked_mul(*count, sizeof(float)) : std::nullopt;
  const size_t available = bytes.size() - 10 - hlen;
  if (!data_bytes || *data_bytes != available)
    throw input_error(file, "shape",
                      shape_text(a.shape) + " of float32 does not match the " +
                          std::to_string(available) + " data bytes of the file");
  a.data.resize(*count);
  if (*count > 0) std::memcpy(a.data.data(), bytes.data() + 10 + hlen, *data_bytes);
  return a;
}

}  // namespace

NpyArray read_npy(const fs::path& path) {
  const std::string file = path.string();
  return io_detail::reader_boundary(file, [&] { return read_npy_unguarded(path, file); });
}

}  // namespace inspect3d
