#pragma once
// Image files: PNG (8/16-bit gray) and JPEG via OpenCV's imgcodecs; .npy arrays for ground truth.
#include <filesystem>
#include <string>
#include <vector>

#include "inspect3d/core/image.hpp"

namespace inspect3d {

/// A gray image as stored: values in DN, `file_bits` = 8 or 16 (container depth).
struct GrayImageFile {
  ImageF values;
  int file_bits = 8;
};

/// Format and size of an image file, read from its header without decoding the pixels.
struct ImageHeader {
  std::string format;  ///< "PNG", "JPEG" or "BMP"
  int width = 0;
  int height = 0;
};

/// The header of a PNG (IHDR), JPEG (SOF) or BMP file. InputError naming the file for other
/// formats, malformed headers and sizes beyond limits::kMaxImageSide / kMaxImagePixels
/// (core/limits.hpp), so a 20000 x 20000 frame is refused before anything is allocated for it.
[[nodiscard]] ImageHeader read_image_header(const std::filesystem::path& path);

/// Reads PNG/JPEG/BMP as one channel (colour is converted to gray). Before decoding, the header
/// is checked (read_image_header) and a PNG must be complete (every chunk with a valid CRC, up to
/// IEND), so truncated files are InputErrors without libpng writing to stderr. Throws InputError
/// naming the file if it is missing, unreadable, too large or not 8/16-bit.
[[nodiscard]] GrayImageFile read_gray_image(const std::filesystem::path& path);

/// Writes PNG atomically (temporary name, then rename).
void write_png(const std::filesystem::path& path, const ImageU8& img);
void write_png(const std::filesystem::path& path, const ImageU16& img);

/// Minimal NumPy .npy (version 1.0, little-endian, C order) for float32 arrays.
/// `shape` is {H, W} or {H, W, C}.
void write_npy(const std::filesystem::path& path, const std::vector<float>& data,
               const std::vector<size_t>& shape);
/// Reads a .npy 1.0 file of that kind. The shape must be non-negative integers whose product
/// (checked for overflow) times 4 bytes equals the data that follows the header; a shape with a
/// 0 (e.g. (0, 4)) is a valid empty array. InputError naming the file and "shape" otherwise.
struct NpyArray {
  std::vector<size_t> shape;
  std::vector<float> data;
};
[[nodiscard]] NpyArray read_npy(const std::filesystem::path& path);

}  // namespace inspect3d
