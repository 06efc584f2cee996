#pragma once
// Single-channel images stored row-major in one contiguous buffer.
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <utility>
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

/// DN frames (e.g. the simulator's) as float images, value for value: what the decoders take.
inline std::vector<ImageF> to_float_frames(const std::vector<ImageU16>& frames) {
  std::vector<ImageF> out;
  out.reserve(frames.size());
  for (const ImageU16& f : frames) {
    ImageF g(f.width, f.height);
    for (size_t i = 0; i < f.pixels.size(); ++i) g.pixels[i] = static_cast<float>(f.pixels[i]);
    out.push_back(std::move(g));
  }
  return out;
}

}  // namespace inspect3d
