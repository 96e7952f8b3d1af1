// libphotohead_oiio.so: OpenImageIO behind the small interface of core/internal/oiio_codec.h.
#include "core/internal/oiio_codec.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <memory>

namespace OIIO = OIIO_NAMESPACE;

namespace {

using ph::oiio_codec::Header;
using ph::oiio_codec::Result;

std::unique_ptr<OIIO::ImageInput> openInput(OIIO::Filesystem::IOMemReader& reader,
                                            const std::string& ext) {
  auto in = OIIO::ImageInput::create(ext.substr(1), false);
  if (!in) return nullptr;
  if (!in->supports("ioproxy") || !in->set_ioproxy(&reader)) return nullptr;
  OIIO::ImageSpec spec;
  if (!in->open("mem" + ext, spec)) return nullptr;
  return in;
}

Result readHeader(const uint8_t* data, size_t size, const char* ext, Header* header,
                  std::string* message) {
  OIIO::Filesystem::IOMemReader reader(const_cast<uint8_t*>(data), size);
  auto in = openInput(reader, ext);
  if (!in) {
    *message = OIIO::geterror();
    return Result::kBadHeader;
  }
  const OIIO::ImageSpec& spec = in->spec();
  header->width = spec.width;
  header->height = spec.height;
  header->orientation = spec.get_int_attribute("Orientation", 1);
  header->focal_35mm = static_cast<float>(spec.get_int_attribute("Exif:FocalLengthIn35mmFilm", 0));
  return Result::kOk;
}

Result decode(const uint8_t* data, size_t size, const char* ext, ph::Image* image,
              std::string* message) {
  OIIO::Filesystem::IOMemReader reader(const_cast<uint8_t*>(data), size);
  auto in = openInput(reader, ext);
  if (!in) {
    *message = OIIO::geterror();
    return Result::kNoReader;
  }
  const OIIO::ImageSpec& spec = in->spec();
  const int channels = std::clamp(spec.nchannels, 1, 4);
  std::vector<uint8_t> buf(size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, buf.data())) {
    *message = in->geterror();
    return Result::kBadData;
  }
  *image = ph::Image(spec.width, spec.height, channels);
  for (size_t i = 0, n = size_t(spec.width) * spec.height; i < n; ++i)
    std::copy_n(&buf[i * spec.nchannels], channels, &image->pixels[i * channels]);
  return Result::kOk;
}

Result write(const ph::Image& image, const char* path, int jpeg_quality, std::string* message) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out) {
    *message = "no writer for " + std::string(path) + ": " + OIIO::geterror();
    return Result::kNoReader;
  }
  OIIO::ImageSpec spec(image.width, image.height, image.channels, OIIO::TypeDesc::UINT8);
  // Lossy formats (WebP, JPEG 2000 ...) honour the quality; TIFF keeps its lossless default.
  spec.attribute("CompressionQuality", jpeg_quality);
  if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::UINT8, image.pixels.data()) ||
      !out->close()) {
    *message = out->geterror();
    return Result::kWriteFailed;
  }
  return Result::kOk;
}

const ph::oiio_codec::Codec kCodec{ph::oiio_codec::kAbiVersion, &readHeader, &decode, &write};

}  // namespace

extern "C" __attribute__((visibility("default"))) const ph::oiio_codec::Codec*
photohead_oiio_codec() {
  return &kCodec;
}
