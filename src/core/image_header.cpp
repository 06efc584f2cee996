// Image sizes from file headers, so that no frame is decoded before its size is checked
// (cv::imread offers no header-only query in OpenCV 4.6). Formats: PNG (ISO/IEC 15948 §11.2.2
// IHDR, §5.3 chunk layout and CRC), JPEG (ITU T.81 §B.2.2 frame header, §B.1.1 markers) and BMP
// (BITMAPCOREHEADER / BITMAPINFOHEADER).
#include <zlib.h>

#include <cstdint>
#include <cstdlib>

#include "core/image_detail.hpp"
#include "core/io_detail.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/limits.hpp"

namespace inspect3d::image_detail {

namespace {

/// A size as stored (up to 32 unsigned bits), before the limits are applied.
struct StoredSize {
  const char* format;
  std::int64_t width, height;
};

constexpr std::string_view kPngSignature("\x89PNG\r\n\x1a\n", 8);

std::uint32_t big32(std::string_view b, size_t at) {
  return io_detail::load<std::uint32_t>(b.data() + at, io_detail::needs_swap(false));
}
std::uint16_t big16(std::string_view b, size_t at) {
  return io_detail::load<std::uint16_t>(b.data() + at, io_detail::needs_swap(false));
}
template <typename T>
T little(std::string_view b, size_t at) {
  return io_detail::load<T>(b.data() + at, io_detail::needs_swap(true));
}

StoredSize png_header(std::string_view b, const std::string& file) {
  if (b.size() < 33 || big32(b, 8) != 13 || b.substr(12, 4) != "IHDR")
    throw input_error(file, "PNG header", "no complete IHDR chunk (truncated or corrupt PNG)");
  return {"PNG", big32(b, 16), big32(b, 20)};
}

/// SOFn markers carry the frame size; C4 (DHT), C8 (JPG) and CC (DAC) share the range but not.
bool is_sof(unsigned char m) {
  return m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
}

StoredSize jpeg_header(std::string_view b, const std::string& file) {
  size_t pos = 2;  // after SOI
  while (pos + 4 <= b.size()) {
    if (static_cast<unsigned char>(b[pos]) != 0xFF)
      throw input_error(file, "JPEG header", "no marker at byte " + std::to_string(pos));
    const auto m = static_cast<unsigned char>(b[pos + 1]);
    if (m == 0xFF || m == 0x01 || (m >= 0xD0 && m <= 0xD8)) {  // fill byte, markers without length
      pos += m == 0xFF ? 1 : 2;
      continue;
    }
    if (m == 0xDA || m == 0xD9) break;  // scan or end of image before any frame header
    const size_t length = big16(b, pos + 2);
    if (length < 2 || pos + 2 + length > b.size()) break;
    if (is_sof(m)) {
      if (length < 8) break;
      return {"JPEG", big16(b, pos + 7), big16(b, pos + 5)};
    }
    pos += 2 + length;
  }
  throw input_error(file, "JPEG header", "no frame header (SOF) found (truncated or corrupt JPEG)");
}

StoredSize bmp_header(std::string_view b, const std::string& file) {
  if (b.size() < 26) throw input_error(file, "BMP header", "truncated");
  if (little<std::uint32_t>(b, 14) == 12)  // BITMAPCOREHEADER: 16-bit sizes
    return {"BMP", little<std::uint16_t>(b, 18), little<std::uint16_t>(b, 20)};
  // BITMAPINFOHEADER and later: signed 32-bit sizes, a negative height means top-down rows.
  const std::int64_t h = little<std::int32_t>(b, 22);
  return {"BMP", little<std::int32_t>(b, 18), h < 0 ? -h : h};
}

}  // namespace

ImageHeader parse_image_header(std::string_view b, const std::string& file) {
  StoredSize s{};
  if (b.substr(0, 8) == kPngSignature)
    s = png_header(b, file);
  else if (b.size() >= 3 && b.substr(0, 3) == "\xFF\xD8\xFF")
    s = jpeg_header(b, file);
  else if (b.substr(0, 2) == "BM")
    s = bmp_header(b, file);
  else
    throw input_error(file, "", "not a PNG, JPEG or BMP image");
  limits::check_image_size(s.width, s.height, file, std::string(s.format) + " size");
  return {s.format, static_cast<int>(s.width), static_cast<int>(s.height)};
}

void check_png_complete(std::string_view b, const std::string& file) {
  size_t pos = kPngSignature.size();
  while (true) {
    const std::string at = "chunk at byte " + std::to_string(pos);
    if (b.size() - pos < 12) throw input_error(file, at, "file ends before IEND (truncated PNG)");
    const std::uint32_t length = big32(b, pos);
    if (length > 0x7fffffffu || length > b.size() - pos - 12)
      throw input_error(file, at,
                        "length " + std::to_string(length) + " runs past the end of the file (" +
                            std::to_string(b.size()) + " bytes): truncated PNG");
    // The CRC covers the chunk type and data (ISO/IEC 15948 §5.3).
    const auto* typed = reinterpret_cast<const Bytef*>(b.data() + pos + 4);
    if (crc32(crc32(0L, Z_NULL, 0), typed, length + 4) != big32(b, pos + 8 + length))
      throw input_error(
          file, at,
          "CRC mismatch in chunk '" + std::string(b.substr(pos + 4, 4)) + "' (corrupt PNG)");
    if (b.substr(pos + 4, 4) == "IEND") return;
    pos += 12 + length;
  }
}

}  // namespace inspect3d::image_detail
