#include "core/image.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>

namespace ph {
namespace {

Image gradient(int w, int h) {
  Image img(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = img.pixel(x, y);
      p[0] = uint8_t(x * 255 / (w - 1));
      p[1] = uint8_t(y * 255 / (h - 1));
      p[2] = 128;
    }
  return img;
}

TEST(Image, PngRoundTripIsExact) {
  const Image img = gradient(80, 64);
  auto bytes = encodeImage(img, "png");
  ASSERT_TRUE(bytes.ok());
  auto back = decodeImage(*bytes);
  ASSERT_TRUE(back.ok()) << back.error().toString();
  EXPECT_EQ(back->width, 80);
  EXPECT_EQ(back->height, 64);
  EXPECT_EQ(back->pixels, img.pixels);
}

TEST(Image, JpegRoundTripIsClose) {
  const Image img = gradient(128, 96);
  auto bytes = encodeImage(img, "jpg", 95);
  ASSERT_TRUE(bytes.ok());
  auto back = decodeImage(*bytes);
  ASSERT_TRUE(back.ok()) << back.error().toString();
  double err = 0;
  for (size_t i = 0; i < img.pixels.size(); ++i)
    err += std::abs(int(img.pixels[i]) - int(back->pixels[i]));
  EXPECT_LT(err / img.pixels.size(), 3.0);
}

TEST(Image, ReducedResolutionJpegDecode) {
  const Image img = gradient(800, 600);
  auto bytes = encodeImage(img, "jpg", 90);
  ImageReadOptions opt;
  opt.max_needed_dimension = 200;
  ImageInfo info;
  auto small = decodeImage(*bytes, opt, &info);
  ASSERT_TRUE(small.ok());
  EXPECT_EQ(small->width, 200);  // 1/4 is the smallest DCT scale with a long side >= 200
  EXPECT_EQ(info.width, 800);
  EXPECT_FLOAT_EQ(info.decode_scale, 0.25f);
}

TEST(Image, BadInputsHaveSpecificCodes) {
  const std::vector<uint8_t> text = {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd', '!'};
  EXPECT_EQ(decodeImage(text).code(), ErrorCode::kNotAnImage);

  auto jpeg = encodeImage(gradient(256, 256), "jpg").value();
  std::vector<uint8_t> truncated(jpeg.begin(), jpeg.begin() + jpeg.size() / 2);
  EXPECT_EQ(decodeImage(truncated).code(), ErrorCode::kTruncatedImage);

  auto png = encodeImage(gradient(256, 256), "png").value();
  std::vector<uint8_t> truncated_png(png.begin(), png.begin() + png.size() / 2);
  EXPECT_EQ(decodeImage(truncated_png).code(), ErrorCode::kTruncatedImage);

  ImageReadOptions small_limit;
  small_limit.max_pixels = 1000;
  EXPECT_EQ(decodeImage(png, small_limit).code(), ErrorCode::kImageTooLarge);

  auto tiny = encodeImage(gradient(16, 16), "png").value();
  EXPECT_EQ(decodeImage(tiny).code(), ErrorCode::kImageTooSmall);

  EXPECT_EQ(readImage("/nonexistent/photo.jpg").code(), ErrorCode::kIoError);
  ImageReadOptions bad;
  bad.channels = 2;
  EXPECT_EQ(decodeImage(png, bad).code(), ErrorCode::kInvalidArgument);
}

// Inserts an EXIF APP1 segment carrying `tiff` after the JPEG's SOI marker.
std::vector<uint8_t> withExif(std::vector<uint8_t> jpeg, const std::vector<uint8_t>& tiff) {
  std::vector<uint8_t> app1 = {0xFF, 0xE1, 0, 0, 'E', 'x', 'i', 'f', 0, 0};
  app1.insert(app1.end(), tiff.begin(), tiff.end());
  const size_t len = app1.size() - 2;
  app1[2] = uint8_t(len >> 8);
  app1[3] = uint8_t(len & 0xFF);
  jpeg.insert(jpeg.begin() + 2, app1.begin(), app1.end());
  return jpeg;
}

// Inserts a minimal EXIF APP1 segment holding only Orientation after the JPEG's SOI marker.
std::vector<uint8_t> withOrientation(std::vector<uint8_t> jpeg, uint8_t orientation) {
  const std::vector<uint8_t> tiff = {
      'M',  'M',  0, 42, 0, 0, 0, 8,  // big-endian header, IFD at 8
      0,    1,                        // one entry
      0x01, 0x12, 0, 3,  0, 0, 0, 1, 0, orientation, 0, 0, 0, 0, 0, 0};  // no next IFD
  return withExif(std::move(jpeg), tiff);
}

TEST(Image, ExifOrientationIsApplied) {
  // Stored 120 wide, 80 high; Orientation 6 means "rotate 90 degrees clockwise to view".
  const Image stored = gradient(120, 80);
  auto jpeg = withOrientation(encodeImage(stored, "jpg", 95).value(), 6);
  ImageInfo info;
  auto upright = decodeImage(jpeg, {}, &info);
  ASSERT_TRUE(upright.ok()) << upright.error().toString();
  EXPECT_EQ(info.exif_orientation, 6);
  EXPECT_EQ(upright->width, 80);
  EXPECT_EQ(upright->height, 120);
  EXPECT_EQ(info.width, 80);
  // After a clockwise turn the stored bottom-left corner (x=0: red 0, y=79: green 255) is top-left.
  EXPECT_LT(upright->pixel(0, 0)[0], 20);
  EXPECT_GT(upright->pixel(0, 0)[1], 235);
  // The stored top-left corner (red 0, green 0) is now top-right.
  EXPECT_LT(upright->pixel(79, 0)[0], 20);
  EXPECT_LT(upright->pixel(79, 0)[1], 20);
}

// Little-endian EXIF with Orientation in IFD0 and FocalLengthIn35mmFilm in the Exif sub-IFD.
std::vector<uint8_t> withFocalLength(std::vector<uint8_t> jpeg, uint16_t focal_35mm) {
  std::vector<uint8_t> tiff = {'I',
                               'I',
                               42,
                               0,
                               8,
                               0,
                               0,
                               0,  // header, IFD0 at 8
                               2,
                               0,  // two entries
                               0x12,
                               0x01,
                               3,
                               0,
                               1,
                               0,
                               0,
                               0,
                               1,
                               0,
                               0,
                               0,  // Orientation = 1
                               0x69,
                               0x87,
                               4,
                               0,
                               1,
                               0,
                               0,
                               0,
                               38,
                               0,
                               0,
                               0,  // Exif IFD at 38
                               0,
                               0,
                               0,
                               0,  // no next IFD
                               1,
                               0,  // Exif IFD: one entry
                               0x05,
                               0xA4,
                               3,
                               0,
                               1,
                               0,
                               0,
                               0,
                               uint8_t(focal_35mm & 0xFF),
                               uint8_t(focal_35mm >> 8),
                               0,
                               0,
                               0,
                               0,
                               0,
                               0};
  return withExif(std::move(jpeg), tiff);
}

TEST(Image, ExifFocalLengthIsRead) {
  auto jpeg = withFocalLength(encodeImage(gradient(120, 80), "jpg", 90).value(), 52);
  ImageInfo info;
  auto img = decodeImage(jpeg, {}, &info);
  ASSERT_TRUE(img.ok()) << img.error().toString();
  EXPECT_EQ(info.exif_orientation, 1);
  EXPECT_FLOAT_EQ(info.focal_length_35mm, 52.0f);
  EXPECT_EQ(img->width, 120);
  // A damaged EXIF block (IFD offset past the end) is ignored, not fatal.
  auto broken = withFocalLength(encodeImage(gradient(120, 80), "jpg", 90).value(), 52);
  broken[2 + 10 + 4] = 0xF0;
  ImageInfo broken_info;
  ASSERT_TRUE(decodeImage(broken, {}, &broken_info).ok());
  EXPECT_FLOAT_EQ(broken_info.focal_length_35mm, 0.0f);
}

// Channel spread is 0 on grey pixels in any layout and the mean max-min otherwise; the luma
// sd is that of the channel means (half the pixels at 100, half at 200: sd 50).
TEST(Image, MeasureTonesGivesSpreadAndContrast) {
  Image grey(40, 40, 1, 0), rgb(40, 40, 3, 0);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x) {
      *grey.pixel(x, y) = x < 20 ? 100 : 200;
      uint8_t* p = rgb.pixel(x, y);
      p[0] = x < 20 ? 110 : 210;  // red 20 above blue, green between
      p[1] = x < 20 ? 100 : 200;
      p[2] = x < 20 ? 90 : 190;
    }
  const ImageTones g = measureTones(grey), c = measureTones(rgb);
  EXPECT_FLOAT_EQ(g.mean_spread, 0.0f);
  EXPECT_NEAR(g.luma_sd, 50.0f, 1e-3f);
  EXPECT_NEAR(c.mean_spread, 20.0f, 1e-3f);
  EXPECT_NEAR(c.luma_sd, 50.0f, 1e-3f);
  const ImageTones blank = measureTones(Image(4000, 3000, 3, 77));  // sampled, not every pixel
  EXPECT_FLOAT_EQ(blank.mean_spread, 0.0f);
  EXPECT_FLOAT_EQ(blank.luma_sd, 0.0f);
  EXPECT_FLOAT_EQ(measureTones(Image()).luma_sd, 0.0f);
}

TEST(Image, PngChannelLayoutsRoundTrip) {
  Image rgba(70, 66, 4);
  Image gray(70, 66, 1);
  for (size_t i = 0; i < rgba.pixels.size(); ++i) rgba.pixels[i] = uint8_t(i * 7);
  for (size_t i = 0; i < gray.pixels.size(); ++i) gray.pixels[i] = uint8_t(i * 3);
  for (const Image* img : {&rgba, &gray}) {
    auto bytes = encodeImage(*img, "png");
    ASSERT_TRUE(bytes.ok());
    ImageReadOptions opt;
    opt.channels = img->channels;
    auto back = decodeImage(*bytes, opt);
    ASSERT_TRUE(back.ok()) << back.error().toString();
    EXPECT_EQ(back->pixels, img->pixels);
  }
  // RGBA read as RGB keeps the colour and drops alpha.
  auto rgb = decodeImage(encodeImage(rgba, "png").value());
  ASSERT_TRUE(rgb.ok());
  EXPECT_EQ(rgb->channels, 3);
  EXPECT_EQ(rgb->pixel(5, 3)[1], rgba.pixel(5, 3)[1]);
}

// TIFF and BMP go through the dlopen'ed OpenImageIO module.
TEST(Image, OtherFormatsGoThroughOpenImageIo) {
  const Image img = gradient(96, 72);
  const auto dir = std::filesystem::temp_directory_path() /
                   ("photohead_image_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (const char* name : {"g.tif", "g.bmp"}) {
    const auto path = dir / name;
    ASSERT_TRUE(writeImage(img, path).ok()) << name;
    ImageInfo info;
    auto back = readImage(path, {}, &info);
    ASSERT_TRUE(back.ok()) << back.error().toString();
    EXPECT_EQ(back->pixels, img.pixels) << name;
    EXPECT_EQ(info.width, 96);
    // A file cut in half is reported, not decoded as grey.
    std::ifstream in(path, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
    std::vector<uint8_t> half(bytes.begin(), bytes.begin() + bytes.size() / 2);
    const ErrorCode code = decodeImage(half).code();
    EXPECT_TRUE(code == ErrorCode::kTruncatedImage) << name << " " << errorCodeName(code);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ph
