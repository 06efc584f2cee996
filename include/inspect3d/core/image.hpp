#pragma once
// Single-channel images stored row-major in one contiguous buffer.
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace inspect3d {

template <typename T>
struct Image {
  int width = 0;
  int height = 0;
  std::vector<T> pixels;  ///< row-major, size width*height

  Image() = default;
  Image(int w, int h, T fill = T{})
      : width(w), height(h), pixels(static_cast<size_t>(w) * static_cast<size_t>(h), fill) {}

  [[nodiscard]] bool empty() const { return pixels.empty(); }
  [[nodiscard]] size_t size() const { return pixels.size(); }
  [[nodiscard]] bool same_size(int w, int h) const { return width == w && height == h; }
  template <typename U>
  [[nodiscard]] bool same_size(const Image<U>& o) const {
    return width == o.width && height == o.height;
  }

  T& operator()(int x, int y) {
    assert(x >= 0 && x < width && y >= 0 && y < height);
    return pixels[static_cast<size_t>(y) * width + x];
  }
  const T& operator()(int x, int y) const {
    assert(x >= 0 && x < width && y >= 0 && y < height);
    return pixels[static_cast<size_t>(y) * width + x];
  }
  T* row(int y) { return pixels.data() + static_cast<size_t>(y) * width; }
  const T* row(int y) const { return pixels.data() + static_cast<size_t>(y) * width; }
};

using ImageU8 = Image<std::uint8_t>;
using ImageU16 = Image<std::uint16_t>;
using ImageF = Image<float>;
using ImageD = Image<double>;

}  // namespace inspect3d
