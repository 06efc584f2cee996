#include "inspect3d/core/limits.hpp"

#include "inspect3d/core/error.hpp"

namespace inspect3d::limits {

static_assert(kMaxImageSide == 1 << 15, "kMinStripePx assumes a 2^15 px side limit");

void check_image_size(std::int64_t width, std::int64_t height, const std::string& where,
                      const std::string& field) {
  const std::string size = std::to_string(width) + " x " + std::to_string(height) + " px";
  if (width <= 0 || height <= 0) throw input_error(where, field, size + ": must be > 0");
  if (width > kMaxImageSide || height > kMaxImageSide)
    throw input_error(
        where, field,
        size + " exceeds the limit of " + std::to_string(kMaxImageSide) + " px per side");
  // Both sides are <= 2^15 here, so the product cannot overflow.
  if (width * height > kMaxImagePixels)
    throw input_error(
        where, field,
        size + " exceeds the limit of " + std::to_string(kMaxImagePixels) + " pixels");
}

}  // namespace inspect3d::limits
