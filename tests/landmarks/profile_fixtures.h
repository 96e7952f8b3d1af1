#pragma once
// The committed profile renders (tests/landmarks/profile_data/) for the profile tests.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "core/image.h"

namespace ph::testing_profile {

inline const std::filesystem::path kData =
    std::filesystem::path(PHOTOHEAD_SOURCE_DIR) / "tests/landmarks/profile_data";

inline Image load(const std::string& name, int channels = 3) {
  ImageReadOptions o;
  o.channels = channels;
  auto img = readImage(kData / name, o);
  EXPECT_TRUE(img.ok()) << name;
  return img.ok() ? *img : Image();
}

}  // namespace ph::testing_profile
