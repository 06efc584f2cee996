#include "inspect3d/core/image_io.hpp"

#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d {

namespace fs = std::filesystem;

GrayImageFile read_gray_image(const fs::path& path) {
  if (!fs::exists(path)) throw input_error(path.string(), "", "no such file");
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
  if (m.channels() != 1) throw input_error(path.string(), "", "unsupported channel count");
  GrayImageFile out;
  if (m.depth() == CV_8U) {
    out.file_bits = 8;
  } else if (m.depth() == CV_16U) {
    out.file_bits = 16;
  } else {
    throw input_error(path.string(), "", "unsupported bit depth (need 8- or 16-bit)");
  }
  out.values = ImageF(m.cols, m.rows);
  cv::Mat dst(m.rows, m.cols, CV_32F, out.values.pixels.data());
  m.convertTo(dst, CV_32F);
  return out;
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

NpyArray read_npy(const fs::path& path) {
  const std::string bytes = read_text_file(path);
  if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0)
    throw input_error(path.string(), "", "not a .npy file");
  const size_t hlen = static_cast<unsigned char>(bytes[8]) |
                      (static_cast<size_t>(static_cast<unsigned char>(bytes[9])) << 8);
  if (bytes.size() < 10 + hlen) throw input_error(path.string(), "", "truncated .npy header");
  const std::string header = bytes.substr(10, hlen);
  if (header.find("'<f4'") == std::string::npos ||
      header.find("'fortran_order': False") == std::string::npos)
    throw input_error(path.string(), "descr",
                      "only little-endian float32 C-order arrays are supported");
  const auto open = header.find('('), close = header.find(')');
  if (open == std::string::npos || close == std::string::npos)
    throw input_error(path.string(), "shape", "missing");
  NpyArray a;
  std::stringstream ss(header.substr(open + 1, close - open - 1));
  std::string tok;
  size_t count = 1;
  while (std::getline(ss, tok, ',')) {
    if (tok.find_first_not_of(' ') == std::string::npos) continue;
    a.shape.push_back(std::stoul(tok));
    count *= a.shape.back();
  }
  if (bytes.size() != 10 + hlen + count * sizeof(float))
    throw input_error(path.string(), "", "data size does not match shape");
  a.data.resize(count);
  std::memcpy(a.data.data(), bytes.data() + 10 + hlen, count * sizeof(float));
  return a;
}

}  // namespace inspect3d
