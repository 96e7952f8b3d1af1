#include "core/image.h"

#include <dlfcn.h>
#include <png.h>
#include <turbojpeg.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <numeric>

#include "core/internal/oiio_codec.h"

namespace ph {

Status ImageReadOptions::check() const {
  if (max_pixels <= 0) return makeError(ErrorCode::kInvalidArgument, "max_pixels must be positive");
  if (channels != 1 && channels != 3 && channels != 4)
    return makeError(ErrorCode::kInvalidArgument, "channels must be 1, 3 or 4");
  if (min_dimension < 1)
    return makeError(ErrorCode::kInvalidArgument, "min_dimension must be >= 1");
  if (max_needed_dimension < 0)
    return makeError(ErrorCode::kInvalidArgument, "max_needed_dimension must be >= 0");
  return {};
}

namespace {

bool isJpeg(std::span<const uint8_t> b) {
  return b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF;
}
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
        case 2:
          sx = src.width - 1 - x;
          sy = y;
          break;
        case 3:
          sx = src.width - 1 - x;
          sy = src.height - 1 - y;
          break;
        case 4:
          sx = x;
          sy = src.height - 1 - y;
          break;
        case 5:
          sx = y;
          sy = x;
          break;
        case 6:
          sx = y;
          sy = src.height - 1 - x;
          break;
        case 7:
          sx = src.width - 1 - y;
          sy = src.height - 1 - x;
          break;
        case 8:
          sx = src.width - 1 - y;
          sy = x;
          break;
        default:
          break;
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
      rgb[0] = s[0];
      rgb[1] = s[1];
      rgb[2] = s[2];
    } else {
      rgb[0] = rgb[1] = rgb[2] = s[0];
    }
    const uint8_t alpha = (src.channels == 4) ? s[3] : (src.channels == 2 ? s[1] : 255);
    if (channels == 1) {
      d[0] = uint8_t((299 * rgb[0] + 587 * rgb[1] + 114 * rgb[2] + 500) / 1000);
    } else {
      d[0] = rgb[0];
      d[1] = rgb[1];
      d[2] = rgb[2];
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

// ---- JPEG metadata: orientation and 35 mm focal length from the EXIF APP1 segment.

struct HeaderFacts {
  int orientation = 1;
  float focal_35mm = 0.0f;
};

// A bounds-checked reader of one TIFF structure (the EXIF payload) in either byte order.
class TiffReader {
 public:
  TiffReader(std::span<const uint8_t> tiff) : t_(tiff) {}
  bool init() {
    if (t_.size() < 8) return false;
    if (t_[0] == 'I' && t_[1] == 'I')
      little_ = true;
    else if (t_[0] == 'M' && t_[1] == 'M')
      little_ = false;
    else
      return false;
    return u16(2) == 42;
  }
  uint32_t firstIfd() const { return u32(4); }
  // Value of a SHORT or LONG tag in the IFD at `ifd`, or 0 when absent.
  uint32_t tag(uint32_t ifd, uint16_t id) const {
    if (ifd == 0 || size_t(ifd) + 2 > t_.size()) return 0;
    const uint16_t n = u16(ifd);
    for (uint32_t i = 0; i < n; ++i) {
      const size_t e = size_t(ifd) + 2 + 12 * size_t(i);
      if (e + 12 > t_.size()) return 0;
      if (u16(e) != id) continue;
      const uint16_t type = u16(e + 2);
      if (type == 3) return u16(e + 8);  // SHORT, stored in the first half of the value field
      if (type == 4) return u32(e + 8);  // LONG
      return 0;
    }
    return 0;
  }

 private:
  uint16_t u16(size_t o) const {
    if (o + 2 > t_.size()) return 0;
    return little_ ? uint16_t(t_[o] | t_[o + 1] << 8) : uint16_t(t_[o] << 8 | t_[o + 1]);
  }
  uint32_t u32(size_t o) const {
    if (o + 4 > t_.size()) return 0;
    return little_ ? uint32_t(u16(o)) | uint32_t(u16(o + 2)) << 16
                   : uint32_t(u16(o)) << 16 | uint32_t(u16(o + 2));
  }
  std::span<const uint8_t> t_;
  bool little_ = false;
};

HeaderFacts jpegHeaderFacts(std::span<const uint8_t> b) {
  HeaderFacts facts;
  size_t i = 2;  // after SOI
  while (i + 4 <= b.size() && b[i] == 0xFF) {
    const uint8_t marker = b[i + 1];
    if (marker == 0xDA || marker == 0xD9) break;  // start of scan: no more metadata
    const size_t len = size_t(b[i + 2]) << 8 | b[i + 3];
    if (len < 2 || i + 2 + len > b.size()) break;
    const auto payload = b.subspan(i + 4, len - 2);
    static const uint8_t kExif[6] = {'E', 'x', 'i', 'f', 0, 0};
    if (marker == 0xE1 && payload.size() > 6 && std::equal(kExif, kExif + 6, payload.begin())) {
      TiffReader tiff(payload.subspan(6));
      if (tiff.init()) {
        const uint32_t ifd0 = tiff.firstIfd();
        const uint32_t orientation = tiff.tag(ifd0, 0x0112);
        if (orientation >= 1 && orientation <= 8) facts.orientation = int(orientation);
        const uint32_t exif_ifd = tiff.tag(ifd0, 0x8769);
        facts.focal_35mm = float(tiff.tag(exif_ifd, 0xA405));  // FocalLengthIn35mmFilm
      }
      break;
    }
    i += 2 + len;
  }
  return facts;
}

// ---- JPEG through TurboJPEG.

Expected<Image> decodeJpeg(std::span<const uint8_t> bytes, int max_needed_dimension, float* scale) {
  tjhandle tj = tjInitDecompress();
  std::unique_ptr<void, int (*)(tjhandle)> guard(tj, tjDestroy);
  int w = 0, h = 0, subsamp = 0, colorspace = 0;
  if (tjDecompressHeader3(tj, bytes.data(), bytes.size(), &w, &h, &subsamp, &colorspace) != 0)
    return makeError(ErrorCode::kTruncatedImage,
                     std::string("corrupt JPEG header: ") + tjGetErrorStr2(tj));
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
      return makeError(ErrorCode::kTruncatedImage,
                       std::string("corrupt JPEG data: ") + tjGetErrorStr2(tj));
  }
  *scale = float(sw) / float(w);
  return img;
}

Status jpegSize(std::span<const uint8_t> bytes, int* w, int* h) {
  tjhandle tj = tjInitDecompress();
  std::unique_ptr<void, int (*)(tjhandle)> guard(tj, tjDestroy);
  int subsamp = 0, colorspace = 0;
  if (tjDecompressHeader3(tj, bytes.data(), bytes.size(), w, h, &subsamp, &colorspace) != 0)
    return makeError(ErrorCode::kTruncatedImage,
                     std::string("cannot read the JPEG header: ") + tjGetErrorStr2(tj));
  return {};
}

Expected<std::vector<uint8_t>> encodeJpeg(const Image& image, int quality) {
  tjhandle tj = tjInitCompress();
  std::unique_ptr<void, int (*)(tjhandle)> guard(tj, tjDestroy);
  const int format = image.channels == 1 ? TJPF_GRAY : image.channels == 4 ? TJPF_RGBA : TJPF_RGB;
  if (image.channels == 2)
    return makeError(ErrorCode::kInvalidArgument, "JPEG needs 1, 3 or 4 channels");
  unsigned char* out = nullptr;
  unsigned long size = 0;
  const int subsamp = image.channels == 1 ? TJSAMP_GRAY : quality >= 95 ? TJSAMP_444 : TJSAMP_420;
  if (tjCompress2(tj, image.pixels.data(), image.width, 0, image.height, format, &out, &size,
                  subsamp, std::clamp(quality, 1, 100), TJFLAG_FASTDCT) != 0) {
    tjFree(out);
    return makeError(ErrorCode::kInternal,
                     std::string("JPEG encoding failed: ") + tjGetErrorStr2(tj));
  }
  std::vector<uint8_t> bytes(out, out + size);
  tjFree(out);
  return bytes;
}

// ---- PNG through libpng's simplified API.

struct PngImage {
  png_image image{};
  PngImage() { image.version = PNG_IMAGE_VERSION; }
  ~PngImage() { png_image_free(&image); }
};

int pngChannels(png_uint_32 format) {
  const bool alpha = format & PNG_FORMAT_FLAG_ALPHA;
  if (format & PNG_FORMAT_FLAG_COLOR) return alpha ? 4 : 3;
  return alpha ? 2 : 1;
}

Status pngSize(std::span<const uint8_t> bytes, int* w, int* h) {
  PngImage png;
  if (!png_image_begin_read_from_memory(&png.image, bytes.data(), bytes.size()))
    return makeError(ErrorCode::kTruncatedImage,
                     std::string("cannot read the PNG header: ") + png.image.message);
  *w = int(png.image.width);
  *h = int(png.image.height);
  return {};
}

Expected<Image> decodePng(std::span<const uint8_t> bytes) {
  PngImage png;
  if (!png_image_begin_read_from_memory(&png.image, bytes.data(), bytes.size()))
    return makeError(ErrorCode::kTruncatedImage,
                     std::string("cannot read the PNG header: ") + png.image.message);
  const int channels = pngChannels(png.image.format);
  // 8-bit sRGB output in the file's own channel layout; palettes and 16 bits are converted.
  png.image.format = channels == 4   ? PNG_FORMAT_RGBA
                     : channels == 3 ? PNG_FORMAT_RGB
                     : channels == 2 ? PNG_FORMAT_GA
                                     : PNG_FORMAT_GRAY;
  Image img;
  img.width = int(png.image.width);
  img.height = int(png.image.height);
  img.channels = channels;
  img.pixels.resize(PNG_IMAGE_SIZE(png.image));
  if (!png_image_finish_read(&png.image, nullptr, img.pixels.data(), 0, nullptr))
    return makeError(ErrorCode::kTruncatedImage,
                     std::string("PNG data is truncated or corrupt: ") + png.image.message);
  return img;
}

Expected<std::vector<uint8_t>> encodePng(const Image& image) {
  PngImage png;
  png.image.width = png_uint_32(image.width);
  png.image.height = png_uint_32(image.height);
  png.image.format = image.channels == 4   ? PNG_FORMAT_RGBA
                     : image.channels == 3 ? PNG_FORMAT_RGB
                     : image.channels == 2 ? PNG_FORMAT_GA
                                           : PNG_FORMAT_GRAY;
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&png.image, nullptr, &size, 0, image.pixels.data(), 0, nullptr))
    return makeError(ErrorCode::kInternal,
                     std::string("PNG encoding failed: ") + png.image.message);
  std::vector<uint8_t> bytes(size);
  if (!png_image_write_to_memory(&png.image, bytes.data(), &size, 0, image.pixels.data(), 0,
                                 nullptr))
    return makeError(ErrorCode::kInternal,
                     std::string("PNG encoding failed: ") + png.image.message);
  bytes.resize(size);
  return bytes;
}

// ---- Every other format through the OpenImageIO module, loaded on first use.

std::string exeDirectory() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

Expected<const oiio_codec::Codec*> oiioCodec() {
  static const Expected<const oiio_codec::Codec*> codec =
      []() -> Expected<const oiio_codec::Codec*> {
    std::vector<std::string> candidates;
    if (const char* env = std::getenv("PHOTOHEAD_OIIO_MODULE"); env && *env)
      candidates.emplace_back(env);
    candidates.emplace_back(PHOTOHEAD_OIIO_MODULE_PATH);
    if (const std::string dir = exeDirectory(); !dir.empty())
      candidates.push_back(dir + "/libphotohead_oiio.so");
    std::string tried;
    for (const std::string& path : candidates) {
      void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!handle) {
        tried += "\n  " + path + ": " + dlerror();
        continue;
      }
      using Entry = const oiio_codec::Codec* (*)();
      auto entry = reinterpret_cast<Entry>(dlsym(handle, "photohead_oiio_codec"));
      const oiio_codec::Codec* c = entry ? entry() : nullptr;
      if (c && c->abi_version == oiio_codec::kAbiVersion) return c;  // kept loaded for the process
      tried += "\n  " + path + ": not a matching photohead OpenImageIO module";
      dlclose(handle);
    }
    return makeError(ErrorCode::kAssetMissing,
                     "the OpenImageIO codec module is not installed; tried:" + tried);
  }();
  return codec;
}

Expected<Image> decodeWithOiio(std::span<const uint8_t> bytes, const std::string& ext) {
  auto codec = oiioCodec();
  if (!codec) return codec.error();
  Image img;
  std::string message;
  switch ((*codec)->decode(bytes.data(), bytes.size(), ext.c_str(), &img, &message)) {
    case oiio_codec::Result::kOk:
      return img;
    case oiio_codec::Result::kNoReader:
      return makeError(ErrorCode::kNotAnImage, "not an image we can read: " + message);
    default:
      return makeError(ErrorCode::kTruncatedImage,
                       "image data is truncated or corrupt: " + message);
  }
}

std::string extensionFor(std::span<const uint8_t> b) {
  if (isJpeg(b)) return ".jpg";
  if (isPng(b)) return ".png";
  if (b.size() >= 4 && ((b[0] == 'I' && b[1] == 'I') || (b[0] == 'M' && b[1] == 'M')))
    return ".tif";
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
  if (ext.empty())
    return makeError(ErrorCode::kNotAnImage,
                     "the data is not a JPEG, PNG, TIFF, BMP, WebP or EXR image");

  // Size check before any pixel is decoded, so a huge file costs nothing.
  int full_w = 0, full_h = 0;
  HeaderFacts facts;
  if (ext == ".jpg") {
    PH_RETURN_IF_ERROR(jpegSize(bytes, &full_w, &full_h));
    facts = jpegHeaderFacts(bytes);
  } else if (ext == ".png") {
    PH_RETURN_IF_ERROR(pngSize(bytes, &full_w, &full_h));
  } else {
    auto codec = oiioCodec();
    if (!codec) return codec.error();
    oiio_codec::Header header;
    std::string message;
    if ((*codec)->read_header(bytes.data(), bytes.size(), ext.c_str(), &header, &message) !=
        oiio_codec::Result::kOk)
      return makeError(ErrorCode::kTruncatedImage, "cannot read the image header: " + message);
    full_w = header.width;
    full_h = header.height;
    facts.orientation = header.orientation;
    facts.focal_35mm = header.focal_35mm;
  }
  if (int64_t(full_w) * full_h > options.max_pixels)
    return makeError(ErrorCode::kImageTooLarge,
                     std::to_string(full_w) + "x" + std::to_string(full_h) +
                         " exceeds the limit of " + std::to_string(options.max_pixels) + " pixels");
  if (std::min(full_w, full_h) < options.min_dimension)
    return makeError(ErrorCode::kImageTooSmall,
                     std::to_string(full_w) + "x" + std::to_string(full_h) + " is smaller than " +
                         std::to_string(options.min_dimension) + " pixels");

  float scale = 1.0f;
  Expected<Image> decoded = Image{};
  if (ext == ".jpg") {
    if (!jpegHasEndMarker(bytes))
      return makeError(ErrorCode::kTruncatedImage, "JPEG data ends early (no end-of-image marker)");
    decoded = decodeJpeg(bytes, options.max_needed_dimension, &scale);
  } else {
    decoded = ext == ".png" ? decodePng(bytes) : decodeWithOiio(bytes, ext);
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
  Image img =
      reorient(convertChannels(std::move(decoded).value(), options.channels), facts.orientation);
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
    return makeError(ErrorCode::kImageTooLarge,
                     path.string() + " is " + std::to_string(size) + " bytes");
  std::vector<uint8_t> bytes(size);
  std::ifstream f(path, std::ios::binary);
  if (!f.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size)))
    return makeError(ErrorCode::kIoError, "cannot read " + path.string());
  auto img = decodeImage(bytes, options, info);
  if (!img.ok()) return makeError(img.error().code, path.string() + ": " + img.error().message);
  return img;
}

namespace {
std::string lowerExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}
}  // namespace

ImageTones measureTones(const Image& image, int samples) {
  ImageTones t;
  if (image.empty() || image.channels < 1) return t;
  const int64_t n = int64_t(image.width) * image.height;
  const int step = std::max(1, int(std::sqrt(double(n) / std::max(1, samples))));
  const int c = std::min(image.channels, 3);  // alpha is not a colour
  double spread = 0, sum = 0, sum2 = 0;
  int64_t count = 0;
  for (int y = 0; y < image.height; y += step)
    for (int x = 0; x < image.width; x += step) {
      const uint8_t* p = image.pixel(x, y);
      const auto [lo, hi] = std::minmax_element(p, p + c);
      const double luma = std::accumulate(p, p + c, 0.0) / c;
      spread += *hi - *lo;
      sum += luma;
      sum2 += luma * luma;
      ++count;
    }
  const double mean = sum / double(count);
  t.mean_spread = float(spread / double(count));
  t.luma_sd = float(std::sqrt(std::max(0.0, sum2 / double(count) - mean * mean)));
  return t;
}

Status writeImage(const Image& image, const std::filesystem::path& path, int jpeg_quality) {
  if (image.empty()) return makeError(ErrorCode::kInvalidArgument, "cannot write an empty image");
  const std::string ext = lowerExtension(path);
  if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") {
    auto bytes = encodeImage(image, ext == ".png" ? "png" : "jpg", jpeg_quality);
    if (!bytes) return bytes.error();
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes->data()), std::streamsize(bytes->size()));
    f.close();
    if (!f) return makeError(ErrorCode::kIoError, "cannot write " + path.string());
    return {};
  }
  auto codec = oiioCodec();
  if (!codec) return codec.error();
  std::string message;
  if ((*codec)->write(image, path.string().c_str(), jpeg_quality, &message) !=
      oiio_codec::Result::kOk)
    return makeError(ErrorCode::kIoError, "cannot write " + path.string() + ": " + message);
  return {};
}

Expected<std::vector<uint8_t>> encodeImage(const Image& image, std::string_view format,
                                           int jpeg_quality) {
  if (image.empty()) return makeError(ErrorCode::kInvalidArgument, "cannot encode an empty image");
  if (format == "png") return encodePng(image);
  if (format == "jpg" || format == "jpeg") return encodeJpeg(image, jpeg_quality);
  return makeError(ErrorCode::kInvalidArgument,
                   "encodeImage supports png and jpg, not " + std::string(format));
}

}  // namespace ph
