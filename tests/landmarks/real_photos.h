#pragma once
// The annotated real-photo set of tests/landmarks/real_photos.json (photos that Debian and npm
// packages ship, referenced by their installed paths, never copied) and its variants: as
// shipped, greyscale, half size, and scaled up to a 3000 px longer side. Shared by
// landmarks_test (RealPhotos.*) and bench/run detection.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/types.h"

namespace ph::real_photos {

struct Box {
  Vec2f min = Vec2f::Zero(), max = Vec2f::Zero();
  Vec2f center() const { return 0.5f * (min + max); }
  float width() const { return max.x() - min.x(); }
};

struct Face {
  Box box;  // photo pixels (of the entry, after its crop)
  bool main = false;
  bool hard = false;  // tiny, turned or occluded: neither a miss nor a false positive
};

struct Entry {
  std::string id, file, package;
  std::filesystem::path path;  // resolved; empty when the package is not installed
  std::optional<Box> crop;     // of the file's pixels
  std::vector<Face> faces;
  std::string expect;  // "face", "MULTIPLE_FACES" or "NO_FACE"
  int mainIndex() const {
    for (size_t i = 0; i < faces.size(); ++i)
      if (faces[i].main) return int(i);
    return -1;
  }
};

inline std::string sourceDir() { return PHOTOHEAD_SOURCE_DIR; }

// "npm:PATH" is under the project's npm folder (.cache/npm), anything else an absolute path of
// a Debian package's file.
inline std::filesystem::path resolve(const std::string& file) {
  if (file.rfind("npm:", 0) == 0) return sourceDir() + "/.cache/npm/" + file.substr(4);
  return file;
}

inline Box boxFrom(const nlohmann::json& j) {
  Box b;
  b.min = Vec2f(j.at(0).get<float>(), j.at(1).get<float>());
  b.max = Vec2f(j.at(2).get<float>(), j.at(3).get<float>());
  return b;
}

inline std::vector<Entry> load(const std::string& json_path = sourceDir() +
                                                              "/tests/landmarks/real_photos.json") {
  std::ifstream in(json_path);
  const nlohmann::json j = nlohmann::json::parse(in);
  std::vector<Entry> out;
  for (const auto& e : j.at("photos")) {
    Entry x;
    x.id = e.at("id");
    x.file = e.at("file");
    x.package = e.at("package");
    x.expect = e.value("expect", "face");
    const std::filesystem::path p = resolve(x.file);
    if (std::filesystem::exists(p)) x.path = p;
    if (e.contains("crop")) x.crop = boxFrom(e.at("crop"));
    const Vec2f off = x.crop ? x.crop->min : Vec2f::Zero();
    for (const auto& f : e.value("faces", nlohmann::json::array())) {
      Face face;
      face.box = boxFrom(f.at("box"));
      face.box.min -= off;
      face.box.max -= off;
      face.main = f.value("main", false);
      face.hard = f.value("hard", false);
      x.faces.push_back(face);
    }
    out.push_back(std::move(x));
  }
  return out;
}

inline cv::Mat view(Image& img) {
  return cv::Mat(img.height, img.width, CV_8UC(img.channels), img.pixels.data());
}

// The entry's photo (3 channels, cropped), or an empty image when its file is missing.
inline Image photo(const Entry& e) {
  if (e.path.empty()) return {};
  auto img = readImage(e.path);
  if (!img) return {};
  if (!e.crop) return std::move(*img);
  const cv::Rect r(int(e.crop->min.x()), int(e.crop->min.y()), int(e.crop->width()),
                   int(e.crop->max.y() - e.crop->min.y()));
  Image out(r.width, r.height, 3);
  view (*img)(r & cv::Rect(0, 0, img->width, img->height)).copyTo(view(out));
  return out;
}

enum class Variant { kColour, kGrey, kSmall, kLarge };
inline const char* name(Variant v) {
  static const char* const k[] = {"colour", "grey", "small", "large"};
  return k[int(v)];
}
constexpr Variant kVariants[] = {Variant::kColour, Variant::kGrey, Variant::kSmall,
                                 Variant::kLarge};

// Photo pixels of the variant per photo pixel of the entry.
inline float variantScale(const Image& img, Variant v) {
  if (v == Variant::kSmall) return 0.5f;
  if (v == Variant::kLarge) return 3000.0f / float(std::max(img.width, img.height));
  return 1.0f;
}

inline Image makeVariant(const Image& img, Variant v) {
  Image out = img;
  if (v == Variant::kGrey) {
    for (size_t p = 0; p + 2 < out.pixels.size(); p += 3) {
      uint8_t* q = &out.pixels[p];
      const uint8_t g = uint8_t((299 * q[0] + 587 * q[1] + 114 * q[2] + 500) / 1000);
      q[0] = q[1] = q[2] = g;
    }
  } else if (v == Variant::kSmall || v == Variant::kLarge) {
    const float s = variantScale(img, v);
    out = Image(std::max(1, int(std::lround(img.width * s))),
                std::max(1, int(std::lround(img.height * s))), 3);
    Image src = img;
    cv::resize(view(src), view(out), cv::Size(out.width, out.height), 0, 0,
               s < 1 ? cv::INTER_AREA : cv::INTER_CUBIC);
  }
  return out;
}

// A detection box matches an annotated face when its centre lies inside the face's box and
// their widths are within a factor of two: detector boxes differ in margin, not in place.
inline bool matches(const Box& truth, Vec2f min, Vec2f max, float scale) {
  const Vec2f c = 0.5f * (min + max) / scale;
  const float w = (max.x() - min.x()) / scale;
  return c.x() >= truth.min.x() && c.x() <= truth.max.x() && c.y() >= truth.min.y() &&
         c.y() <= truth.max.y() && w >= 0.5f * truth.width() && w <= 2.0f * truth.width();
}

}  // namespace ph::real_photos
