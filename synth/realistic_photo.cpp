// Realistic photos of a dressed person: the perspective render, the label raster, the
// background (photographic, cluttered or plain), per-photo light colour, exposure, white
// balance, noise and greyscale, written at the scenario's JPEG quality.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "render/renderer.h"
#include "synth/realistic.h"

namespace ph::synth {

namespace {

// The photo background at the photo's size, RGB 0..1 (sRGB values, as synth composes).
Expected<std::vector<Vec3f>> backgroundFor(const PhotoScenario& o, const Image* photo) {
  const int w = o.width, h = o.height;
  std::vector<Vec3f> bg(size_t(w) * size_t(h), o.background_color);
  if (o.background == BackgroundKind::kPlain) {
    for (int y = 0; y < h; ++y)  // a wall lit from above: slightly darker downwards
      for (int x = 0; x < w; ++x)
        bg[size_t(y) * size_t(w) + size_t(x)] *= 1.0f - 0.15f * float(y) / float(h);
    return bg;
  }
  if (o.background == BackgroundKind::kCluttered || !photo || photo->channels < 3) {
    PhotoOptions po;
    po.width = w;
    po.height = h;
    po.background = Background::kCluttered;
    po.noise_sd = 0;
    po.seed = o.seed;
    auto image = renderBackground(po);
    if (!image) return image.error();
    for (size_t i = 0; i < bg.size(); ++i)
      for (int c = 0; c < 3; ++c) bg[i][c] = image->pixels[i * 3 + size_t(c)] / 255.0f;
    return bg;
  }
  // A crop of the photo with the output's aspect, bilinearly resampled.
  const float s = o.background_crop_size *
                  std::min(float(photo->width) / float(w), float(photo->height) / float(h));
  const float x0 = o.background_crop_origin.x() * (float(photo->width) - s * float(w));
  const float y0 = o.background_crop_origin.y() * (float(photo->height) - s * float(h));
  const auto texel = [&](int x, int y, int c) {
    x = std::clamp(x, 0, photo->width - 1);
    y = std::clamp(y, 0, photo->height - 1);
    return photo->pixel(x, y)[c] / 255.0f;
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int xs = o.background_mirror ? w - 1 - x : x;
      const float bx = x0 + (float(xs) + 0.5f) * s - 0.5f, by = y0 + (float(y) + 0.5f) * s - 0.5f;
      const int ix = int(std::floor(bx)), iy = int(std::floor(by));
      const float fx = bx - float(ix), fy = by - float(iy);
      Vec3f& p = bg[size_t(y) * size_t(w) + size_t(x)];
      for (int c = 0; c < 3; ++c)
        p[c] = (1 - fy) * ((1 - fx) * texel(ix, iy, c) + fx * texel(ix + 1, iy, c)) +
               fy * ((1 - fx) * texel(ix, iy + 1, c) + fx * texel(ix + 1, iy + 1, c));
    }
  return bg;
}

// Which part of the person each pixel centre shows.
Expected<Raster<uint8_t>> labelRaster(const SynthHead& dressed, const Camera& camera) {
  RenderOptions ro;
  ro.shade = false;
  auto r = renderMesh(dressed.mesh, camera, ro);
  if (!r) return r.error();
  const std::vector<uint8_t> labels = partLabels(dressed);
  const auto parts = dressed.mesh.faceParts();
  Raster<uint8_t> out(camera.width, camera.height, kLabelBackground);
  for (size_t i = 0; i < out.data.size(); ++i) {
    const int32_t f = r->triangle_id.data[i];
    if (f >= 0) out.data[i] = labels[size_t(parts[size_t(f)])];
  }
  return out;
}

}  // namespace

Expected<RealisticPhoto> renderRealisticPhoto(const SynthHead& dressed, const PhotoScenario& o,
                                              const Image* background) {
  PhotoOptions po;
  po.width = o.width;
  po.height = o.height;
  po.yaw_deg = o.yaw_deg;
  po.pitch_deg = o.pitch_deg;
  po.roll_deg = o.roll_deg;
  po.projection = Projection::kPinhole;
  po.focal_35mm = o.focal_35mm * o.crop_factor;
  const float f_px = Camera::focalPixelsFrom35mm(po.focal_35mm, o.width, o.height);
  // renderPhoto puts the camera f / (pixels per metre) from the head's centre.
  po.head_fraction =
      std::clamp(f_px * dressed.head_height / (o.distance_m * float(o.height)), 0.06f, 1.9f);
  po.head_offset = o.head_offset;
  po.light_direction = o.light_direction;
  po.ambient = o.ambient;
  po.diffuse = o.diffuse;
  po.background = Background::kPlain;
  po.background_color = Vec3f::Zero();  // the render alone, weighted by coverage
  po.noise_sd = 0;
  po.supersample = int64_t(o.width) * o.height <= 4'000'000 ? 2 : 1;
  po.seed = o.seed;
  auto rendered = renderPhoto(dressed, po);
  if (!rendered) return rendered.error();
  RealisticPhoto out;
  out.photo = std::move(*rendered);
  auto labels = labelRaster(dressed, out.photo.camera);
  if (!labels) return labels.error();
  out.labels = std::move(*labels);
  auto bg = backgroundFor(o, background);
  if (!bg) return bg.error();

  std::mt19937_64 rng(o.seed ^ 0xA5A5u);
  std::normal_distribution<float> noise(0.0f, o.noise_sd);
  Image& img = out.photo.image;
  Image result(o.width, o.height, o.greyscale ? 1 : 3);
  const Vec3f gain = o.exposure * o.white_balance;
  for (size_t i = 0; i < bg->size(); ++i) {
    const float a = out.photo.mask.data[i] / 255.0f;
    const uint8_t* c = &img.pixels[i * 3];
    Vec3f v = Vec3f(c[0], c[1], c[2]).cwiseProduct(o.light_color) / 255.0f + (1 - a) * (*bg)[i];
    v = v.cwiseProduct(gain) * 255.0f;
    if (o.greyscale) {
      const float y = 0.299f * v.x() + 0.587f * v.y() + 0.114f * v.z() + noise(rng);
      result.pixels[i] = uint8_t(std::clamp(std::lround(y), 0L, 255L));
    } else {
      for (int k = 0; k < 3; ++k)
        result.pixels[i * 3 + size_t(k)] =
            uint8_t(std::clamp(std::lround(v[k] + noise(rng)), 0L, 255L));
    }
  }
  img = std::move(result);
  return out;
}

Status writeRealisticPhoto(const RealisticPhoto& photo, const std::filesystem::path& dir,
                           const std::string& stem, int jpeg_quality) {
  PH_RETURN_IF_ERROR(writePhoto(photo.photo, dir, stem, "jpg", "ict-realistic", jpeg_quality));
  Image labels(photo.labels.width, photo.labels.height, 1);
  labels.pixels = photo.labels.data;
  PH_RETURN_IF_ERROR(writeImage(labels, dir / (stem + "_labels.png")));
  const std::filesystem::path json_path = dir / (stem + ".json");
  std::ifstream in(json_path);
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded())
    return makeError(ErrorCode::kIoError, "cannot reread " + json_path.string());
  j["labels"] = stem + "_labels.png";
  j["label_names"] = {"background", "skin", "eye", "brow", "hair", "beard", "clothing"};
  j["jpeg_quality"] = jpeg_quality;
  j["channels"] = photo.photo.image.channels;
  std::ofstream out(json_path);
  out << j.dump(2) << "\n";
  if (!out) return makeError(ErrorCode::kIoError, "cannot write " + json_path.string());
  return {};
}

std::vector<std::filesystem::path> listBackgroundPhotos(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return out;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (e.is_regular_file() && (ext == ".jpg" || ext == ".jpeg" || ext == ".png"))
      out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace ph::synth
