#pragma once
// 8-bit photo and texture images with EXIF orientation applied. JPEG (TurboJPEG) and PNG
// (libpng) are read directly; other formats (TIFF, BMP, WebP, EXR ...) through OpenImageIO.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>
#include <vector>

#include "core/error.h"

namespace ph {

// Interleaved 8-bit pixels, row-major, top row first; channels is 1, 3 (RGB) or 4 (RGBA).
struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<uint8_t> pixels;  // height * width * channels

  Image() = default;
  Image(int w, int h, int c, uint8_t fill = 0)
      : width(w), height(h), channels(c), pixels(size_t(w) * size_t(h) * size_t(c), fill) {}
  bool empty() const { return pixels.empty(); }
  uint8_t* pixel(int x, int y) {
    return &pixels[(size_t(y) * size_t(width) + size_t(x)) * size_t(channels)];
  }
  const uint8_t* pixel(int x, int y) const {
    return &pixels[(size_t(y) * size_t(width) + size_t(x)) * size_t(channels)];
  }
};

// Facts from the file's header that later stages need.
struct ImageInfo {
  int width = 0;  // after orientation, at full resolution
  int height = 0;
  int exif_orientation = 1;        // 1..8 as stored; already applied to the pixels
  float focal_length_35mm = 0.0f;  // EXIF FocalLengthIn35mmFilm, 0 when absent
  float decode_scale = 1.0f;       // decoded size / full size (reduced-resolution decode)
};

struct ImageReadOptions {
  int64_t max_pixels = 100'000'000;  // larger images fail with IMAGE_TOO_LARGE
  int min_dimension = 64;            // smaller images fail with IMAGE_TOO_SMALL
  int channels = 3;                  // 1, 3 or 4; the decoded image is converted to this
  // When > 0, decode at a reduced size whose longer side is at least this (JPEG DCT scaling
  // where available, else a resize after decoding). 0 decodes at full resolution.
  int max_needed_dimension = 0;

  Status check() const;
};

// Reads a file. Errors: IO_ERROR (missing/unreadable), NOT_AN_IMAGE, TRUNCATED_IMAGE,
// IMAGE_TOO_LARGE, IMAGE_TOO_SMALL.
Expected<Image> readImage(const std::filesystem::path& path, const ImageReadOptions& options = {},
                          ImageInfo* info = nullptr);
// Decodes an in-memory file (same errors as readImage).
Expected<Image> decodeImage(std::span<const uint8_t> bytes, const ImageReadOptions& options = {},
                            ImageInfo* info = nullptr);

// Colour and contrast of a photo, over about `samples` pixels on a regular grid.
struct ImageTones {
  float mean_spread = 0;  // mean of max - min channel per pixel, 8-bit units (0: greyscale)
  float luma_sd = 0;      // standard deviation of the channels' mean, 8-bit units
};
ImageTones measureTones(const Image& image, int samples = 100'000);

// Format from the extension: .png, .jpg/.jpeg, .tif, .exr ... quality is for JPEG.
Status writeImage(const Image& image, const std::filesystem::path& path, int jpeg_quality = 92);
// In-memory encoding; format is "png" or "jpg".
Expected<std::vector<uint8_t>> encodeImage(const Image& image, std::string_view format,
                                           int jpeg_quality = 90);

}  // namespace ph
