#pragma once
// Shared by the front landmark and detection tests: the committed test photos and one
// landmarker for a whole test program.
#include <gtest/gtest.h>

#include <string>

#include "core/image.h"
#include "landmarks/front_landmarks.h"

namespace ph::front_fixtures {

inline const std::string kData = std::string(PHOTOHEAD_SOURCE_DIR) + "/tests/landmarks/data/";

// tests/landmarks/data/`name`; an empty image (and a failed expectation) when unreadable.
inline Image load(const std::string& name) {
  auto img = readImage(kData + name);
  EXPECT_TRUE(img.ok()) << name << ": " << (img.ok() ? "" : img.error().toString());
  return img.ok() ? std::move(*img) : Image();
}

// Loading the models costs more than running them. Never destroyed: OpenCV's DNN statics may be
// gone by the time static destructors run.
inline FrontLandmarker& landmarker() {
  static FrontLandmarker* l = [] {
    auto r = FrontLandmarker::load();
    EXPECT_TRUE(r.ok()) << r.error().toString();
    return new FrontLandmarker(std::move(*r));
  }();
  return *l;
}

}  // namespace ph::front_fixtures
