// PNG encoding (OpenCV imencode) and base64 data: URLs, so report.html embeds its pictures.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "inspect3d/core/error.hpp"
#include "inspect3d/inspect/report.hpp"

namespace inspect3d::inspect {

std::vector<std::uint8_t> encode_png(const Picture& picture) {
  if (picture.width <= 0 || picture.height <= 0 ||
      picture.pixels.size() != size_t(picture.width) * size_t(picture.height))
    throw input_error("report picture", picture.label, "has no pixels or the wrong pixel count");
  cv::Mat bgr(picture.height, picture.width, CV_8UC3);
  for (int y = 0; y < picture.height; ++y) {
    auto* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < picture.width; ++x) {
      const Rgb& c = picture.at(x, y);
      row[x] = cv::Vec3b(c[2], c[1], c[0]);
    }
  }
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".png", bgr, bytes))
    throw input_error("report picture", picture.label, "PNG encoding failed");
  return bytes;
}

std::string base64(const std::vector<std::uint8_t>& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t v =
        (std::uint32_t(bytes[i]) << 16) | (std::uint32_t(bytes[i + 1]) << 8) | bytes[i + 2];
    for (int s = 18; s >= 0; s -= 6) out.push_back(kAlphabet[(v >> s) & 63]);
  }
  if (i < bytes.size()) {  // 1 or 2 bytes left: pad with '='
    std::uint32_t v = std::uint32_t(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= std::uint32_t(bytes[i + 1]) << 8;
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

std::string png_data_url(const Picture& picture) {
  return "data:image/png;base64," + base64(encode_png(picture));
}

}  // namespace inspect3d::inspect
