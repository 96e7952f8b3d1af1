#pragma once
// The interface of libphotohead_oiio.so, the OpenImageIO codec module. photohead reads JPEG
// and PNG itself; every other format goes through OpenImageIO, which is loaded with dlopen
// on first use because linking it costs ~0.8 s per process start (it pulls in ~230 shared
// libraries: ffmpeg, DCMTK, OpenVDB ...), most of a one-head `photohead build`.
//
// The module uses no photohead symbols: only header-only types cross the boundary.

#include <cstddef>
#include <cstdint>
#include <string>

#include "core/image.h"

namespace ph::oiio_codec {

inline constexpr int kAbiVersion = 1;

enum class Result { kOk, kNoReader, kBadHeader, kBadData, kWriteFailed };

struct Header {
  int width = 0;
  int height = 0;
  int orientation = 1;      // EXIF orientation 1..8
  float focal_35mm = 0.0f;  // EXIF FocalLengthIn35mmFilm, 0 when absent
};

struct Codec {
  int abi_version = kAbiVersion;
  // `ext` names the one reader to use (".tif", ".bmp" ...), so OIIO does not probe others.
  Result (*read_header)(const uint8_t* data, size_t size, const char* ext, Header* header,
                        std::string* message) = nullptr;
  // Native channel count (1..4), 8 bits.
  Result (*decode)(const uint8_t* data, size_t size, const char* ext, Image* image,
                   std::string* message) = nullptr;
  // Format from the path's extension.
  Result (*write)(const Image& image, const char* path, int jpeg_quality,
                  std::string* message) = nullptr;
};

}  // namespace ph::oiio_codec

// The module's one exported symbol.
extern "C" const ph::oiio_codec::Codec* photohead_oiio_codec();
