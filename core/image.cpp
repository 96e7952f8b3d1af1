#include "core/image.h"

#include <turbojpeg.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <algorithm>
#include <fstream>
#include <memory>

namespace ph {

namespace OIIO = OIIO_NAMESPACE;

Status ImageReadOptions::check() const {
  if (max_pixels <= 0) return makeError(ErrorCode::kInvalidArgument, "max_pixels must be positive");
  if (channels != 1 && channels != 3 && channels != 4)
    return makeError(ErrorCode::kInvalidArgument, "channels must be 1, 3 or 4");
  if (min_dimension < 1) return makeError(ErrorCode::kInvalidArgument, "min_dimension must be >= 1");
  if (max_needed_dimension < 0) return makeError(ErrorCode::kInvalidArgument, "max_needed_dimension must be >= 0");
  return {};
}

namespace {

bool isJpeg(std::span<const uint8_t> b) { return b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF; }
bool isPng(std::span<const uint8_t> b) {
  static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  return b.size() >= 8 && std::equal(sig, sig + 8, b.begin());
}

// A JPEG that lost its tail has no EOI marker; libjpeg would silently pad it with grey.
bool jpegHasEndMarker(std::span<const uint8_t> b) {
  const size_t from = b.size() > 4096 ? b.size() - 4096 : 0;
  for (size_t i = b.size() - 1; i > from; --i)
    if (b[i - 1] == 0xFF && b[i] == 0xD9) return true;
  return false;
}

// Applies EXIF orientation (1..8) so that the result is upright.
Image reorient(Image src, int orientation) {
  if (orientation <= 1 || orientation > 8) return src;
  const bool transpose = orientation >= 5;
  Image dst(transpose ? src.height : src.width, transpose ? src.width : src.height, src.channels);
  const int c = src.channels;
  for (int y = 0; y < dst.height; ++y) {
    for (int x = 0; x < dst.width; ++x) {
      int sx = 0, sy = 0;
      switch (orientation) {
        case 2: sx = src.width - 1 - x; sy = y; break;
        case 3: sx = src.width - 1 - x; sy = src.height - 1 - y; break;
        case 4: sx = x; sy = src.height - 1 - y; break;
        case 5: sx = y; sy = x; break;
        case 6: sx = y; sy = src.height - 1 - x; break;
        case 7: sx = src.width - 1 - y; sy = src.height - 1 - x; break;
        case 8: sx = src.width - 1 - y; sy = x; break;
        default: break;
      }
      std::copy_n(src.pixel(sx, sy), c, dst.pixel(x, y));
    }
  }
  return dst;
}

Image convertChannels(Image src, int channels) {
  if (src.channels == channels) return src;
  Image dst(src.width, src.height, channels);
  const size_t n = size_t(src.width) * size_t(src.height);
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* s = &src.pixels[i * src.channels];
    uint8_t* d = &dst.pixels[i * channels];
    uint8_t rgb[3];
    if (src.channels >= 3) {
      rgb[0] = s[0]; rgb[1] = s[1]; rgb[2] = s[2];
    } else {
      rgb[0] = rgb[1] = rgb[2] = s[0];
    }
    const uint8_t alpha = (src.channels == 4) ? s[3] : (src.channels == 2 ? s[1] : 255);
    if (channels == 1) {
      d[0] = uint8_t((299 * rgb[0] + 587 * rgb[1] + 114 * rgb[2] + 500) / 1000);
    } else {
      d[0] = rgb[0]; d[1] = rgb[1]; d[2] = rgb[2];
      if (channels == 4) d[3] = alpha;
    }
  }
  return dst;
}

// Box-filter downscale by an integer factor (cheap, alias-free enough for photos).
Image downscale(const Image& src, int factor) {
  if (factor <= 1) return src;
  Image dst(src.width / factor, src.height / factor, src.channels);
  const int c = src.channels;
  std::vector<int> acc(size_t(dst.width) * c);
  for (int y = 0; y < dst.height; ++y) {
    std::fill(acc.begin(), acc.end(), 0);
    for (int yy = 0; yy < factor; ++yy) {
      const uint8_t* row = src.pixel(0, y * factor + yy);
      for (int x = 0; x < dst.width * factor; ++x)
        for (int k = 0; k < c; ++k) acc[size_t(x / factor) * c + k] += row[x * c + k];
    }
    const int area = factor * factor;
    uint8_t* out = dst.pixel(0, y);
    for (size_t i = 0; i < acc.size(); ++i) out[i] = uint8_t((acc[i] + area / 2) / area);
  }
  return dst;
}

// Opens an in-memory image with the one reader named by `ext`, so OIIO does not probe other
// format plugins (some of which misbehave on memory proxies).
std::unique_ptr<OIIO::ImageInput> openInput(OIIO::Filesystem::IOMemReader& reader, const std::string& ext) {
  auto in = OIIO::ImageInput::create(ext.substr(1), false);
  if (!in) return nullptr;
  if (!in->supports("ioproxy") || !in->set_ioproxy(&reader)) return nullptr;
  OIIO::ImageSpec spec;
  if (!in->open("mem" + ext, spec)) return nullptr;
  return in;
}

struct HeaderFacts {
  int orientation = 1;
  float focal_35mm = 0.0f;
};

HeaderFacts readHeaderFacts(std::span<const uint8_t> bytes, const std::string& ext) {
  HeaderFacts facts;
  OIIO::Filesystem::IOMemReader reader(bytes.data(), bytes.size());
  auto in = openInput(reader, ext);
  if (!in) {
    (void)OIIO::geterror();
    return facts;
  }
  const OIIO::ImageSpec& spec = in->spec();
  facts.orientation = spec.get_int_attribute("Orientation", 1);
  facts.focal_35mm = static_cast<float>(spec.get_int_attribute("Exif:FocalLengthIn35mmFilm", 0));
  in->close();
  return facts;
}

Expected<Image> decodeJpeg(std::span<const uint8_t> bytes, int max_needed_dimension, float* scale) {
  tjhandle tj = tjInitDecompress();
  std::unique_ptr<void, int (*)(tjhandle)> guard(tj, tjDestroy);
  int w = 0, h = 0, subsamp = 0, colorspace = 0;
  if (tjDecompressHeader3(tj, bytes.data(), bytes.size(), &w, &h, &subsamp, &colorspace) != 0)
    return makeError(ErrorCode::kTruncatedImage, std::string("corrupt JPEG header: ") + tjGetErrorStr2(tj));
  int sw = w, sh = h;
  if (max_needed_dimension > 0) {
    int n = 0;
    const tjscalingfactor* factors = tjGetScalingFactors(&n);
    // Pick the smallest scaled size whose longer side still covers the need.
    int best_long = std::max(w, h);
    for (int i = 0; i < n; ++i) {
      const int fw = TJSCALED(w, factors[i]);
      const int fh = TJSCALED(h, factors[i]);
      const int longer = std::max(fw, fh);
      if (longer >= max_needed_dimension && longer < best_long) {
        best_long = longer;
        sw = fw;
        sh = fh;
      }
    }
  }
  Image img(sw, sh, 3);
  if (tjDecompress2(tj, bytes.data(), bytes.size(), img.pixels.data(), sw, 0, sh, TJPF_RGB,
                    TJFLAG_FASTDCT) != 0) {
    if (tjGetErrorCode(tj) == TJERR_FATAL)
      return makeError(ErrorCode::kTruncatedImage, std::string("corrupt JPEG data: ") + tjGetErrorStr2(tj));
  }
  *scale = float(sw) / float(w);
  return img;
}

Expected<Image> decodeWithOiio(std::span<const uint8_t> bytes, const std::string& ext) {
  OIIO::Filesystem::IOMemReader reader(bytes.data(), bytes.size());
  auto in = openInput(reader, ext);
  if (!in) return makeError(ErrorCode::kNotAnImage, "not an image we can read: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  Image img(spec.width, spec.height, std::clamp(spec.nchannels, 1, 4));
  std::vector<uint8_t> buf(size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, buf.data()))
    return makeError(ErrorCode::kTruncatedImage, "image data is truncated or corrupt: " + in->geterror());
  for (size_t i = 0, n = size_t(spec.width) * spec.height; i < n; ++i)
    std::copy_n(&buf[i * spec.nchannels], img.channels, &img.pixels[i * img.channels]);
  return img;
}

std::string extensionFor(std::span<const uint8_t> b) {
  if (isJpeg(b)) return ".jpg";
  if (isPng(b)) return ".png";
  if (b.size() >= 4 && ((b[0] == 'I' && b[1] == 'I') || (b[0] == 'M' && b[1] == 'M'))) return ".tif";
  if (b.size() >= 2 && b[0] == 'B' && b[1] == 'M') return ".bmp";
  if (b.size() >= 12 && std::equal(b.begin() + 8, b.begin() + 12, "WEBP")) return ".webp";
  if (b.size() >= 4 && b[0] == 'v' && b[1] == '/' && b[2] == '1' && b[3] == 0x01) return ".exr";
  return "";
}

}  // namespace

Expected<Image> decodeImage(std::span<const uint8_t> bytes, const ImageReadOptions& options,
                            ImageInfo* info) {
  PH_RETURN_IF_ERROR(options.check());
  const std::string ext = extensionFor(bytes);
  if (ext.empty()) return makeError(ErrorCode::kNotAnImage, "the data is not a JPEG, PNG, TIFF, BMP, WebP or EXR image");

  // Size check before any pixel is decoded, so a huge file costs nothing.
  int full_w = 0, full_h = 0;
  {
    OIIO::Filesystem::IOMemReader reader(bytes.data(), bytes.size());
    auto in = openInput(reader, ext);
    if (!in) return makeError(ErrorCode::kTruncatedImage, "cannot read the image header: " + OIIO::geterror());
    full_w = in->spec().width;
    full_h = in->spec().height;
  }
  if (int64_t(full_w) * full_h > options.max_pixels)
    return makeError(ErrorCode::kImageTooLarge, std::to_string(full_w) + "x" + std::to_string(full_h) +
                                                    " exceeds the limit of " + std::to_string(options.max_pixels) + " pixels");
  if (std::min(full_w, full_h) < options.min_dimension)
    return makeError(ErrorCode::kImageTooSmall, std::to_string(full_w) + "x" + std::to_string(full_h) +
                                                    " is smaller than " + std::to_string(options.min_dimension) + " pixels");

  const HeaderFacts facts = readHeaderFacts(bytes, ext);
  float scale = 1.0f;
  Expected<Image> decoded = Image{};
  if (ext == ".jpg") {
    if (!jpegHasEndMarker(bytes)) return makeError(ErrorCode::kTruncatedImage, "JPEG data ends early (no end-of-image marker)");
    decoded = decodeJpeg(bytes, options.max_needed_dimension, &scale);
  } else {
    decoded = decodeWithOiio(bytes, ext);
    if (decoded.ok() && options.max_needed_dimension > 0) {
      const int longer = std::max(decoded->width, decoded->height);
      const int factor = std::max(1, longer / options.max_needed_dimension);
      if (factor > 1) {
        decoded = downscale(decoded.value(), factor);
        scale = float(decoded->width) / float(full_w);
      }
    }
  }
  if (!decoded.ok()) return decoded.error();
  Image img = reorient(convertChannels(std::move(decoded).value(), options.channels), facts.orientation);
  if (info) {
    const bool transposed = facts.orientation >= 5 && facts.orientation <= 8;
    info->width = transposed ? full_h : full_w;
    info->height = transposed ? full_w : full_h;
    info->exif_orientation = facts.orientation;
    info->focal_length_35mm = facts.focal_35mm;
    info->decode_scale = scale;
  }
  return img;
}

Expected<Image> readImage(const std::filesystem::path& path, const ImageReadOptions& options,
                          ImageInfo* info) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return makeError(ErrorCode::kIoError, "no such image file: " + path.string());
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return makeError(ErrorCode::kIoError, "cannot stat " + path.string());
  // A compressed file this large cannot decode within max_pixels anyway.
  if (size > uint64_t(options.max_pixels) * 4 + (1 << 20))
    return makeError(ErrorCode::kImageTooLarge, path.string() + " is " + std::to_string(size) + " bytes");
  std::vector<uint8_t> bytes(size);
  std::ifstream f(path, std::ios::binary);
  if (!f.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size)))
    return makeError(ErrorCode::kIoError, "cannot read " + path.string());
  auto img = decodeImage(bytes, options, info);
  if (!img.ok()) return makeError(img.error().code, path.string() + ": " + img.error().message);
  return img;
}

Status writeImage(const Image& image, const std::filesystem::path& path, int jpeg_quality) {
  if (image.empty()) return makeError(ErrorCode::kInvalidArgument, "cannot write an empty image");
  auto out = OIIO::ImageOutput::create(path.string());
  if (!out) return makeError(ErrorCode::kIoError, "no writer for " + path.string() + ": " + OIIO::geterror());
  OIIO::ImageSpec spec(image.width, image.height, image.channels, OIIO::TypeDesc::UINT8);
  spec.attribute("CompressionQuality", jpeg_quality);
  spec.attribute("Compression", "jpeg:" + std::to_string(jpeg_quality));
  if (!out->open(path.string(), spec) || !out->write_image(OIIO::TypeDesc::UINT8, image.pixels.data()) ||
      !out->close())
    return makeError(ErrorCode::kIoError, "cannot write " + path.string() + ": " + out->geterror());
  return {};
}

Expected<std::vector<uint8_t>> encodeImage(const Image& image, std::string_view format, int jpeg_quality) {
  if (image.empty()) return makeError(ErrorCode::kInvalidArgument, "cannot encode an empty image");
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput writer(bytes);
  const std::string name = format == "png" ? "mem.png" : "mem.jpg";
  auto out = OIIO::ImageOutput::create(name);
  if (!out) return makeError(ErrorCode::kInternal, "no encoder for " + std::string(format));
  OIIO::ImageSpec spec(image.width, image.height, image.channels, OIIO::TypeDesc::UINT8);
  spec.attribute("Compression", "jpeg:" + std::to_string(jpeg_quality));
  if (!out->set_ioproxy(&writer)) return makeError(ErrorCode::kInternal, "encoder cannot write to memory");
  if (!out->open(name, spec) || !out->write_image(OIIO::TypeDesc::UINT8, image.pixels.data()) || !out->close())
    return makeError(ErrorCode::kInternal, "encoding failed: " + out->geterror());
  return std::vector<uint8_t>(bytes.begin(), bytes.end());
}

}  // namespace ph
