#pragma once
// Reading a photo's format and size from its first bytes, before anything is decoded: the
// service refuses a non-image or an oversized photo without spending memory on its pixels.

#include <cstdint>
#include <string>
#include <string_view>

#include "core/error.h"

namespace ph {

struct ImageHeader {
  std::string format;  // "jpg" or "png"
  int width = 0;       // as stored (before any EXIF rotation, which keeps the pixel count)
  int height = 0;
};

// Errors: NOT_AN_IMAGE (neither JPEG nor PNG), TRUNCATED_IMAGE (the header ends early),
// IMAGE_TOO_LARGE (width * height > max_pixels), IMAGE_TOO_SMALL (a side < min_dimension).
Expected<ImageHeader> readImageHeader(std::string_view bytes, int64_t max_pixels,
                                      int min_dimension);

}  // namespace ph
