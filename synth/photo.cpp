// Rendering a SynthHead into a photo with background, hair strands, noise and ground truth.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>

#include "render/renderer.h"
#include "synth/synth.h"

namespace ph::synth {

namespace {

using Rng = std::mt19937_64;

float uniform(Rng& rng, float lo, float hi) {
  return std::uniform_real_distribution<float>(lo, hi)(rng);
}

Vec3f randomColor(Rng& rng) {
  return Vec3f(uniform(rng, 0, 1), uniform(rng, 0, 1), uniform(rng, 0, 1));
}

// #H by #W RGB float background in 0..1.
std::vector<Vec3f> makeBackground(const PhotoOptions& o, Rng& rng) {
  const int w = o.width, h = o.height;
  std::vector<Vec3f> bg(size_t(w) * size_t(h), o.background_color);
  if (o.background == Background::kPlain) return bg;
  // Gradient between two colours, then shapes, then low-frequency value noise.
  const Vec3f c0 = randomColor(rng), c1 = randomColor(rng);
  const float ang = uniform(rng, 0, 2 * std::numbers::pi_v<float>);
  const Vec2f dir(std::cos(ang), std::sin(ang));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float t = std::clamp(0.5f + (dir.dot(Vec2f(x - w * 0.5f, y - h * 0.5f))) / float(w + h),
                                 0.0f, 1.0f);
      bg[size_t(y) * size_t(w) + size_t(x)] = (1 - t) * c0 + t * c1;
    }
  const int shapes = 25 + int(uniform(rng, 0, 20));
  for (int s = 0; s < shapes; ++s) {
    const Vec3f c = randomColor(rng);
    const int kind = int(uniform(rng, 0, 3));
    const float cx = uniform(rng, 0, float(w)), cy = uniform(rng, 0, float(h));
    const float rx = uniform(rng, 5, w * 0.25f), ry = uniform(rng, 5, h * 0.25f);
    const float th = uniform(rng, 1, 6);
    const float lx = uniform(rng, 0, float(w)), ly = uniform(rng, 0, float(h));
    const int x0 = std::max(0, int(std::min(cx - rx, lx) - th)),
              x1 = std::min(w - 1, int(std::max(cx + rx, lx) + th));
    const int y0 = std::max(0, int(std::min(cy - ry, ly) - th)),
              y1 = std::min(h - 1, int(std::max(cy + ry, ly) + th));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        bool in = false;
        if (kind == 0) {
          in = std::abs(x - cx) <= rx && std::abs(y - cy) <= ry;
        } else if (kind == 1) {
          const float dx = (x - cx) / rx, dy = (y - cy) / ry;
          in = dx * dx + dy * dy <= 1.0f;
        } else {
          const Vec2f a(cx, cy), b(lx, ly), p(static_cast<float>(x), static_cast<float>(y));
          const Vec2f e = b - a;
          const float t = std::clamp((p - a).dot(e) / std::max(e.squaredNorm(), 1e-6f), 0.0f, 1.0f);
          in = (a + t * e - p).norm() <= th;
        }
        if (in) bg[size_t(y) * size_t(w) + size_t(x)] = c;
      }
  }
  const int gw = 12, gh = 12;
  std::vector<float> grid(size_t(gw + 1) * size_t(gh + 1));
  for (float& g : grid) g = uniform(rng, -0.12f, 0.12f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float fx = float(x) / float(w) * gw, fy = float(y) / float(h) * gh;
      const int ix = std::min(int(fx), gw - 1), iy = std::min(int(fy), gh - 1);
      const float tx = fx - ix, ty = fy - iy;
      auto g = [&](int a, int b) { return grid[size_t(b) * size_t(gw + 1) + size_t(a)]; };
      const float v = (1 - ty) * ((1 - tx) * g(ix, iy) + tx * g(ix + 1, iy)) +
                      ty * ((1 - tx) * g(ix, iy + 1) + tx * g(ix + 1, iy + 1));
      Vec3f& p = bg[size_t(y) * size_t(w) + size_t(x)];
      p = (p + Vec3f::Constant(v)).cwiseMax(0.0f).cwiseMin(1.0f);
    }
  return bg;
}

// Dark strands from the upper outline of the head, drifting down and away from the face.
void drawStrands(const PhotoOptions& o, const SynthPhoto& photo, const Vec2f& face_dir_px,
                 float head_px, float top_y, Rng& rng, std::vector<Vec3f>* color,
                 Raster<uint8_t>* mask) {
  const int w = o.width, h = o.height;
  std::vector<Vec2i> edge;
  for (int y = 1; y < h - 1; ++y)
    for (int x = 1; x < w - 1; ++x) {
      if (mask->at(x, y) < 128 || y > top_y + 0.3f * head_px) continue;
      if (mask->at(x - 1, y) < 128 || mask->at(x + 1, y) < 128 || mask->at(x, y - 1) < 128)
        edge.emplace_back(x, y);
    }
  if (edge.empty()) return;
  const Vec3f hair = Vec3f(0.12f, 0.08f, 0.05f) * uniform(rng, 0.4f, 1.6f);
  std::uniform_int_distribution<size_t> pick(0, edge.size() - 1);
  std::vector<Vec2f> pts;
  for (int s = 0; s < o.hair_strands; ++s) {
    Vec2f p = edge[pick(rng)].cast<float>();
    // Away from the face (towards the back of the head) and down.
    Vec2f d =
        Vec2f(-face_dir_px.x() * uniform(rng, 0.2f, 1.0f), uniform(rng, 0.5f, 1.0f)).normalized();
    const float len = uniform(rng, 0.08f, 0.3f) * head_px;
    const float curl = uniform(rng, -0.02f, 0.02f);
    const float thick = uniform(rng, 1.0f, 2.5f);
    const Vec3f c = hair * uniform(rng, 0.8f, 1.2f);
    const float step = 0.5f;
    for (float t = 0; t < len; t += step) {
      const float ca = std::cos(curl), sa = std::sin(curl);
      d = Vec2f(ca * d.x() - sa * d.y(), sa * d.x() + ca * d.y());
      p += step * d;
      const int r = int(std::ceil(thick));
      for (int yy = int(p.y()) - r; yy <= int(p.y()) + r; ++yy)
        for (int xx = int(p.x()) - r; xx <= int(p.x()) + r; ++xx) {
          if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
          if ((Vec2f(xx + 0.5f, yy + 0.5f) - p).norm() > thick) continue;
          (*color)[size_t(yy) * size_t(w) + size_t(xx)] = c;
          mask->at(xx, yy) = 255;
        }
    }
  }
}

// The jaw rule: from the projected fixed point, walk along the ray from the nose base outwards
// while the surface stays continuous in depth; the last continuous pixel is the visible contour.
Vec2f contourPoint(const RenderResult& r, const Vec2f& start, const Vec2f& centre, float jump) {
  Vec2f d = start - centre;
  if (d.norm() < 1e-3f) return start;
  d.normalize();
  auto depthAt = [&](const Vec2f& p) {
    const int x = int(std::floor(p.x())), y = int(std::floor(p.y()));
    return r.depth.contains(x, y) ? r.depth.at(x, y) : INFINITY;
  };
  Vec2f p = start;
  const float step = 0.25f;
  // Outside the surface: come back inwards first.
  for (int i = 0; i < 400 && !std::isfinite(depthAt(p)); ++i) p -= step * d;
  float prev = depthAt(p);
  for (int i = 0; i < 2000; ++i) {
    const Vec2f q = p + step * d;
    const float z = depthAt(q);
    if (!std::isfinite(z) || std::abs(z - prev) > jump * step) break;
    p = q;
    prev = z;
  }
  return p;
}

}  // namespace

Status PhotoOptions::check() const {
  if (width < 32 || height < 32 || width > 8192 || height > 8192)
    return makeError(ErrorCode::kInvalidArgument, "image size must be 32..8192");
  if (!(head_fraction > 0.05f && head_fraction < 2.0f))
    return makeError(ErrorCode::kInvalidArgument, "head_fraction must be in (0.05, 2)");
  if (!(focal_35mm > 5 && focal_35mm < 2000))
    return makeError(ErrorCode::kInvalidArgument, "focal_35mm out of range");
  if (supersample < 1 || supersample > 4)
    return makeError(ErrorCode::kInvalidArgument, "supersample must be 1..4");
  if (!(std::abs(roll_deg) <= 180.0f))
    return makeError(ErrorCode::kInvalidArgument, "roll_deg must be within +-180");
  if (hair_strands < 0 || hair_strands > 2000)
    return makeError(ErrorCode::kInvalidArgument, "hair_strands 0..2000");
  if (!(noise_sd >= 0 && noise_sd < 64))
    return makeError(ErrorCode::kInvalidArgument, "noise_sd must be 0..64");
  return {};
}

Expected<SynthPhoto> renderPhoto(const SynthHead& head, const PhotoOptions& o) {
  PH_RETURN_IF_ERROR(o.check());
  const Landmark3D* top = findLandmark(head.landmarks, fdpId(11, 4));
  const Landmark3D* men = findLandmark(head.landmarks, fdpId(2, 1));
  const Landmark3D* tip = findLandmark(head.landmarks, fdpId(9, 3));
  const Landmark3D* back = findLandmark(head.landmarks, fdpId(11, 6));
  if (!top || !men || !tip || !back || head.head_height <= 0)
    return makeError(ErrorCode::kInvalidArgument,
                     "the head lacks top, menton, nose tip or back landmarks");
  const Vec3f target(tip->position.x(), 0.5f * (top->position.y() + men->position.y()),
                     0.5f * (tip->position.z() + back->position.z()));
  const float ppm = o.head_fraction * float(o.height) / head.head_height;
  Camera cam;
  if (o.projection == Projection::kOrthographic) {
    cam = Camera::orbitOrthographic(o.yaw_deg, o.pitch_deg, target, ppm, o.width, o.height);
  } else {
    const float f = Camera::focalPixelsFrom35mm(o.focal_35mm, o.width, o.height);
    cam = Camera::orbitPinhole(o.yaw_deg, o.pitch_deg, target, f / ppm, f, o.width, o.height);
  }
  if (o.roll_deg != 0.0f) {
    // Turning the camera about its axis keeps the target on it.
    const Mat3f roll =
        Eigen::AngleAxisf(o.roll_deg * std::numbers::pi_v<float> / 180.0f, Vec3f::UnitZ())
            .toRotationMatrix();
    cam.rotation = roll * cam.rotation;
    cam.translation = roll * cam.translation;
  }
  cam.cx = o.width * (0.5f + o.head_offset.x());
  cam.cy = o.height * (0.5f + o.head_offset.y());

  RenderOptions ro;
  ro.light.direction = o.light_direction.normalized();
  ro.light.ambient = o.ambient;
  ro.light.diffuse = o.diffuse;
  ro.background = Vec3f::Zero();
  ro.supersample = o.supersample;
  ro.cull_backfaces = false;
  for (size_t p = 0; p < head.mesh.partNames().size(); ++p) {
    PartMaterial m;
    const int tex = p < head.part_texture.size() ? head.part_texture[p] : -1;
    if (tex >= 0 && size_t(tex) < head.textures.size() && head.mesh.hasUvs())
      m.texture = &head.textures[size_t(tex)];
    if (p < head.part_colors.size()) m.color = head.part_colors[p];
    ro.part_materials.push_back(m);
  }
  auto rendered = renderMesh(head.mesh, cam, ro);
  if (!rendered) return rendered.error();
  const RenderResult& r = *rendered;

  SynthPhoto photo;
  photo.camera = cam;
  photo.yaw_deg = o.yaw_deg;
  photo.mask = r.mask;
  photo.head_height_px = (cam.project(top->position) - cam.project(men->position)).head<2>().norm();

  Rng rng(o.seed);
  std::vector<Vec3f> bg = makeBackground(o, rng);
  // The renderer drew over black, so its colour is already weighted by coverage.
  std::vector<Vec3f> color(bg.size());
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      const size_t i = size_t(y) * size_t(o.width) + size_t(x);
      const float a = r.mask.at(x, y) / 255.0f;
      const uint8_t* c = r.color.pixel(x, y);
      color[i] = Vec3f(c[0], c[1], c[2]) / 255.0f + (1.0f - a) * bg[i];
    }
  if (o.hair_strands > 0) {
    // Image direction of the face (+Z) for strands that fall behind it.
    const Vec3f a = cam.project(target), b = cam.project(target + Vec3f(0, 0, 0.1f));
    Vec2f face_dir = (b - a).head<2>();
    face_dir = face_dir.norm() > 1e-3f ? face_dir.normalized() : Vec2f(0, 0);
    drawStrands(o, photo, face_dir, photo.head_height_px, cam.project(top->position).y(), rng,
                &color, &photo.mask);
  }
  std::normal_distribution<float> noise(0.0f, o.noise_sd);
  photo.image = Image(o.width, o.height, 3);
  for (size_t i = 0; i < color.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const float v = color[i][c] * 255.0f + (o.noise_sd > 0 ? noise(rng) : 0.0f);
      photo.image.pixels[i * 3 + size_t(c)] = uint8_t(std::clamp(std::lround(v), 0L, 255L));
    }

  // Ground truth: visible landmarks; jaw points on the visible contour in near-front views.
  const float tol = 0.03f * head.head_height;
  const Landmark3D* nose_base = findLandmark(head.landmarks, ibugId(33));
  const bool frontal = std::abs(o.yaw_deg) < 30.0f;
  for (const Landmark3D& l : head.landmarks) {
    const Vec3f p = cam.project(l.position);
    Vec2f px = p.head<2>();
    const std::optional<int> ib = ibugIndex(l.id);
    const bool jaw = ib && *ib <= 16;
    if (jaw && !frontal) continue;  // the fixed jaw vertices mean nothing off-front
    if (jaw && nose_base) {
      const Vec2f c = cam.project(nose_base->position).head<2>();
      px = contourPoint(r, px, c, 0.015f * head.head_height);
    } else {
      const int x = int(std::floor(px.x())), y = int(std::floor(px.y()));
      if (!r.depth.contains(x, y)) continue;
      if (r.depth.at(x, y) < p.z() - tol) continue;  // hidden behind the head
    }
    photo.landmarks.push_back({l.id, px, 1.0f});
  }
  return photo;
}

Expected<Image> renderBackground(const PhotoOptions& o) {
  PH_RETURN_IF_ERROR(o.check());
  Rng rng(o.seed);
  const std::vector<Vec3f> bg = makeBackground(o, rng);
  std::normal_distribution<float> noise(0.0f, o.noise_sd);
  Image image(o.width, o.height, 3);
  for (size_t i = 0; i < bg.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const float v = bg[i][c] * 255.0f + (o.noise_sd > 0 ? noise(rng) : 0.0f);
      image.pixels[i * 3 + size_t(c)] = uint8_t(std::clamp(std::lround(v), 0L, 255L));
    }
  return image;
}

Status writePhoto(const SynthPhoto& photo, const std::filesystem::path& dir,
                  const std::string& stem, const std::string& format, const std::string& source,
                  int jpeg_quality) {
  if (format != "png" && format != "jpg")
    return makeError(ErrorCode::kInvalidArgument, "format must be png or jpg");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  const std::string image_name = stem + "." + format, mask_name = stem + "_mask.png";
  PH_RETURN_IF_ERROR(writeImage(photo.image, dir / image_name, jpeg_quality));
  Image mask(photo.mask.width, photo.mask.height, 1);
  mask.pixels = photo.mask.data;
  PH_RETURN_IF_ERROR(writeImage(mask, dir / mask_name));
  const Camera& c = photo.camera;
  nlohmann::json j;
  j["image"] = image_name;
  j["mask"] = mask_name;
  j["source"] = source;
  j["yaw_deg"] = photo.yaw_deg;
  j["head_height_px"] = photo.head_height_px;
  nlohmann::json cam;
  cam["projection"] = c.projection == Projection::kOrthographic ? "orthographic" : "pinhole";
  std::vector<float> rot;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) rot.push_back(c.rotation(i, k));
  cam["rotation"] = rot;  // world -> camera, row-major
  cam["translation"] = {c.translation.x(), c.translation.y(), c.translation.z()};
  cam["fx"] = c.fx;
  cam["fy"] = c.fy;
  cam["cx"] = c.cx;
  cam["cy"] = c.cy;
  cam["width"] = c.width;
  cam["height"] = c.height;
  j["camera"] = cam;
  nlohmann::json lms = nlohmann::json::array();
  for (const Landmark2D& l : photo.landmarks)
    lms.push_back(
        {{"id", l.id}, {"x", l.position.x()}, {"y", l.position.y()}, {"confidence", l.confidence}});
  j["landmarks"] = lms;
  std::ofstream out(dir / (stem + ".json"));
  if (!out)
    return makeError(ErrorCode::kIoError, "cannot write " + (dir / (stem + ".json")).string());
  out << j.dump(2) << "\n";
  if (!out)
    return makeError(ErrorCode::kIoError, "cannot write " + (dir / (stem + ".json")).string());
  return {};
}

Expected<Landmarks2D> readGroundTruthLandmarks(const std::filesystem::path& json_path) {
  std::ifstream in(json_path);
  if (!in) return makeError(ErrorCode::kIoError, "cannot open " + json_path.string());
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    Landmarks2D out;
    for (const auto& l : j.at("landmarks"))
      out.push_back({l.at("id").get<std::string>(),
                     Vec2f(l.at("x").get<float>(), l.at("y").get<float>()),
                     l.value("confidence", 1.0f)});
    return out;
  } catch (const std::exception& e) {
    return makeError(ErrorCode::kParseError, json_path.string() + ": " + e.what());
  }
}

}  // namespace ph::synth
