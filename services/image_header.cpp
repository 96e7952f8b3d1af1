#include "services/image_header.h"

namespace ph {

namespace {

uint32_t be16(std::string_view b, size_t i) {
  return (uint32_t(uint8_t(b[i])) << 8) | uint8_t(b[i + 1]);
}
uint32_t be32(std::string_view b, size_t i) { return (be16(b, i) << 16) | be16(b, i + 2); }

Expected<ImageHeader> jpegHeader(std::string_view b) {
  size_t i = 2;  // past SOI
  while (i + 4 <= b.size()) {
    if (uint8_t(b[i]) != 0xFF) return makeError(ErrorCode::kTruncatedImage, "corrupt JPEG marker");
    const uint8_t marker = uint8_t(b[i + 1]);
    if (marker == 0xFF) {  // fill byte
      ++i;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {  // no length field
      i += 2;
      continue;
    }
    const uint32_t len = be16(b, i + 2);
    if (len < 2) return makeError(ErrorCode::kTruncatedImage, "corrupt JPEG segment");
    // SOF0..SOF15 carry the frame size; C4 (DHT), C8 (JPG) and CC (DAC) share the range.
    const bool sof =
        marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      if (i + 9 > b.size()) break;
      return ImageHeader{"jpg", int(be16(b, i + 7)), int(be16(b, i + 5))};
    }
    if (marker == 0xDA || marker == 0xD9) break;  // scan data before any frame header
    i += 2 + len;
  }
  return makeError(ErrorCode::kTruncatedImage, "the JPEG ends before its frame header");
}

}  // namespace

Expected<ImageHeader> readImageHeader(std::string_view b, int64_t max_pixels, int min_dimension) {
  ImageHeader h;
  if (b.size() >= 3 && uint8_t(b[0]) == 0xFF && uint8_t(b[1]) == 0xD8 && uint8_t(b[2]) == 0xFF) {
    auto j = jpegHeader(b);
    if (!j) return j.error();
    h = *j;
  } else if (b.size() >= 8 && b.substr(0, 8) == std::string_view("\x89PNG\r\n\x1a\n", 8)) {
    if (b.size() < 24 || b.substr(12, 4) != "IHDR")
      return makeError(ErrorCode::kTruncatedImage, "the PNG ends before its header");
    h = ImageHeader{"png", int(be32(b, 16) & 0x7fffffff), int(be32(b, 20) & 0x7fffffff)};
  } else {
    return makeError(ErrorCode::kNotAnImage, "the bytes are neither JPEG nor PNG");
  }
  if (int64_t(h.width) * int64_t(h.height) > max_pixels)
    return makeError(ErrorCode::kImageTooLarge, std::to_string(h.width) + "x" +
                                                    std::to_string(h.height) + " is more than " +
                                                    std::to_string(max_pixels) + " pixels");
  if (h.width < min_dimension || h.height < min_dimension)
    return makeError(
        ErrorCode::kImageTooSmall,
        std::to_string(h.width) + "x" + std::to_string(h.height) + " is too small to find a face");
  return h;
}

}  // namespace ph
