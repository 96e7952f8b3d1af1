// backgroundSpread on drawn photos whose background noise is known.
#include "landmarks/background_spread.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace ph {
namespace {

// A disc of `radius` at the centre of a w x h mask.
Raster<uint8_t> disc(int w, int h, float radius) {
  Raster<uint8_t> m(w, h, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (std::hypot(x + 0.5f - 0.5f * w, y + 0.5f - 0.5f * h) < radius) m.at(x, y) = 255;
  return m;
}

// Grey 128 with Gaussian noise of `sd` per channel and pixel; the head's pixels (inside
// `mask`, mapped onto the photo) are a saturated colour the band must never see.
Image photo(int w, int h, int channels, float sd, const Raster<uint8_t>& mask, unsigned seed) {
  Image im(w, h, channels);
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0, sd);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool head = mask.at(x * mask.width / w, y * mask.height / h) >= 128;
      for (int c = 0; c < channels; ++c)
        im.pixel(x, y)[c] = head ? uint8_t(c == 0 ? 250 : 5)
                                 : uint8_t(std::clamp(128 + noise(rng), 0.0f, 255.0f) + 0.5f);
    }
  return im;
}

TEST(BackgroundSpread, ReadsTheBackgroundNoiseOutsideTheMask) {
  const Raster<uint8_t> mask = disc(300, 400, 90);
  for (float sd : {2.0f, 10.0f, 40.0f}) {
    const auto s = backgroundSpread(photo(300, 400, 3, sd, mask, 1), mask);
    ASSERT_TRUE(s.has_value());
    // Three channels of independent noise: sqrt(3) x sd, within the sample's error.
    EXPECT_NEAR(*s, std::sqrt(3.0f) * sd, 0.1f * std::sqrt(3.0f) * sd + 1.0f) << sd;
  }
}

TEST(BackgroundSpread, AMaskSmallerThanThePhotoIsMappedOntoIt) {
  const Raster<uint8_t> mask = disc(300, 400, 90);
  const Image big = photo(900, 1200, 3, 10, mask, 2);
  const auto s = backgroundSpread(big, mask);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(*s, std::sqrt(3.0f) * 10, 2.0f);
}

TEST(BackgroundSpread, GreyscaleCountsItsLevelInEachChannel) {
  const Raster<uint8_t> mask = disc(300, 400, 90);
  const auto grey = backgroundSpread(photo(300, 400, 1, 10, mask, 3), mask);
  const auto colour = backgroundSpread(photo(300, 400, 3, 10, mask, 3), mask);
  ASSERT_TRUE(grey && colour);
  EXPECT_NEAR(*grey, *colour, 0.15f * *colour);
}

// An object in a third of the band (a shoulder, a lamp) leaves a plain wall plain.
TEST(BackgroundSpread, AnObjectInPartOfTheBandDoesNotMakeTheWallBusy) {
  const Raster<uint8_t> mask = disc(300, 400, 90);
  Image im = photo(300, 400, 3, 3, mask, 4);
  const float plain = *backgroundSpread(im, mask);
  for (int y = 0; y < 400; ++y)
    for (int x = 0; x < 300; ++x)
      if (y > 200 + 0.5f * 90 && mask.at(x, y) < 128)  // below the disc's lower third
        for (int c = 0; c < 3; ++c) im.pixel(x, y)[c] = 20;
  const auto with_object = backgroundSpread(im, mask);
  ASSERT_TRUE(with_object.has_value());
  // The band's plain two thirds hold the median: the object only widens it a little, where a
  // standard deviation would read some 90 levels.
  EXPECT_LT(*with_object, 2.5f * plain) << plain;
}

// Clothes below the chin are no part of the face's background: rows past last_row are not read
// (here a busy pattern in the band's lower two thirds).
TEST(BackgroundSpread, RowsBelowTheLastAreNotRead) {
  const Raster<uint8_t> mask = disc(300, 400, 90);
  Image im = photo(300, 400, 3, 3, mask, 6);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> level(0, 255);
  for (int y = 150; y < 400; ++y)
    for (int x = 0; x < 300; ++x)
      if (mask.at(x, y) < 128)
        for (int c = 0; c < 3; ++c) im.pixel(x, y)[c] = uint8_t(level(rng));
  const auto all = backgroundSpread(im, mask);
  const auto upper = backgroundSpread(im, mask, {}, 149.0f);
  ASSERT_TRUE(all && upper);
  EXPECT_GT(*all, 40.0f);
  EXPECT_NEAR(*upper, std::sqrt(3.0f) * 3, 2.0f);
  EXPECT_FALSE(backgroundSpread(im, mask, {}, -5.0f).has_value());  // nothing left to read
}

TEST(BackgroundSpread, NoFigureWithoutAMaskOrABand) {
  const Raster<uint8_t> mask = disc(300, 400, 90);
  const Image im = photo(300, 400, 3, 10, mask, 5);
  EXPECT_FALSE(backgroundSpread(im, Raster<uint8_t>(300, 400, 0)).has_value());
  EXPECT_FALSE(backgroundSpread(im, Raster<uint8_t>(300, 400, 255)).has_value());  // no band
  EXPECT_FALSE(backgroundSpread(Image(), mask).has_value());
  BackgroundSpreadOptions bad;
  bad.band_outer = bad.band_inner;
  EXPECT_FALSE(bad.check().ok());
  EXPECT_FALSE(backgroundSpread(im, mask, bad).has_value());
  EXPECT_TRUE(BackgroundSpreadOptions{}.check().ok());
}

}  // namespace
}  // namespace ph
