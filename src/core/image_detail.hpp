#pragma once
// Image file headers read without decoding (internal to inspect3d_core; image_header.cpp).
#include <string>
#include <string_view>

#include "inspect3d/core/image_io.hpp"

namespace inspect3d::image_detail {

/// Format and size of a PNG (IHDR), JPEG (SOFn) or BMP (BITMAPINFOHEADER) image in `bytes`; the
/// size is checked against core/limits.hpp. InputError naming `file` for other formats and for
/// malformed or out-of-limit headers.
[[nodiscard]] ImageHeader parse_image_header(std::string_view bytes, const std::string& file);

/// A PNG must hold complete chunks with valid CRCs up to IEND: checked before libpng sees it,
/// because libpng reports a truncated or damaged file on stderr before OpenCV fails.
void check_png_complete(std::string_view bytes, const std::string& file);

}  // namespace inspect3d::image_detail
