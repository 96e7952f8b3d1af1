// Ground-truth texturing benchmark (bench/run texturing): the template head gets a known
// procedural texture, is rendered from the front and the profile under different light
// (colour and intensity), its texture is rebuilt from those two photos by TextureBuilder, and
// renders of the rebuilt head at 0, 45 and 90 degrees are compared with renders of the truth:
// PSNR and SSIM over the face. Also: seam CIEDE2000 before/after, timing of a 2048^2 texture
// on one thread, and the before/after images for docs/texturing/.
//
// Usage: texturing_bench [--size N] [--docs DIR] [--repeat K]. Last line: one JSON object.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "core/image.h"
#include "head/template_head.h"
#include "render/renderer.h"
#include "texturing/texture_builder.h"

namespace {

using namespace ph;

// Lattice value noise in 3D, smooth (trilinear with smoothstep), 0..1.
float hash3(int x, int y, int z) {
  uint32_t h = uint32_t(x) * 73856093u ^ uint32_t(y) * 19349663u ^ uint32_t(z) * 83492791u;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return float(h & 0xffffff) / float(0xffffff);
}
float valueNoise(const Vec3f& p) {
  const Vec3f f(std::floor(p.x()), std::floor(p.y()), std::floor(p.z()));
  Vec3f t = p - f;
  t = t.array() * t.array() * (3.0f - 2.0f * t.array());
  const int x = int(f.x()), y = int(f.y()), z = int(f.z());
  float v = 0.0f;
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx)
        v += (dx ? t.x() : 1 - t.x()) * (dy ? t.y() : 1 - t.y()) * (dz ? t.z() : 1 - t.z()) *
             hash3(x + dx, y + dy, z + dz);
  return v;
}

// The known texture: skin tone with blotches and freckle-scale detail, redder lips, dark
// brows, hair on the scalp, a distinct ear pattern. Left/right symmetric (|x|), like a face.
Vec3f truthColor(const Vec3f& p, bool lips, bool brow, bool scalp, bool ear) {
  const Vec3f q(std::abs(p.x()), p.y(), p.z());
  const float low = valueNoise(q * 25.0f), mid = valueNoise(q * 90.0f + Vec3f(7, 3, 1)),
              fine = valueNoise(q * 300.0f + Vec3f(2, 9, 4));
  Vec3f c(0.80f, 0.60f, 0.50f);
  c += Vec3f(0.06f, 0.02f, 0.0f) * (low - 0.5f) * 2.0f;
  c += Vec3f(0.05f, 0.05f, 0.04f) * (mid - 0.5f) * 2.0f;
  c -= Vec3f(0.04f, 0.05f, 0.05f) * std::max(0.0f, fine - 0.7f) * 3.0f;  // freckles
  if (lips) c = 0.4f * c + 0.6f * Vec3f(0.72f, 0.35f, 0.36f);
  if (brow) c = 0.3f * c + 0.7f * Vec3f(0.25f, 0.17f, 0.12f) * (0.8f + 0.4f * fine);
  if (scalp)
    c = Vec3f(0.28f, 0.19f, 0.13f) *
        (0.75f + 0.5f * valueNoise(Vec3f(q.x() * 400, q.y() * 60, q.z() * 400)));
  // Ears: pink with dark stripes, so a copy of the ear behind it would be obvious.
  if (ear)
    c = std::fmod(std::abs(p.y()) * 200.0f, 1.0f) < 0.35f ? Vec3f(0.45f, 0.25f, 0.3f)
                                                          : Vec3f(0.92f, 0.55f, 0.6f);
  return c.cwiseMax(0.0f).cwiseMin(1.0f);
}

std::vector<uint8_t> vertexMask(const TemplateHead& head,
                                std::initializer_list<const char*> names) {
  std::vector<uint8_t> m(head.mesh.numVertices(), 0);
  for (const char* n : names) {
    auto it = head.regions.find(n);
    if (it != head.regions.end())
      for (int v : it->second) m[v] = 1;
  }
  return m;
}

Image buildTruthTexture(const TemplateHead& head, const TextureBuilder& builder,
                        const Image& stock) {
  const TexelMap& map = builder.texels();
  Image tex(map.width, map.height, 3, 0);
  const auto lips = vertexMask(head, {"lips_upper", "lips_lower"});
  const auto brow = vertexMask(head, {"brow_l", "brow_r"});
  const auto scalp = vertexMask(head, {"scalp"});
  const auto ear = vertexMask(head, {"ear_l", "ear_r"});
  const auto pos = head.mesh.positions();
  const auto tris = head.mesh.triangles();
  const int skin = head.mesh.partIndex("skin");
  for (int y = 0; y < map.height; ++y)
    for (int x = 0; x < map.width; ++x) {
      const int f = map.face.at(x, y);
      if (f < 0) continue;
      uint8_t* out = tex.pixel(x, y);
      if (head.mesh.faceParts()[f] != skin) {  // eyes and mouth: the stock parts, same in both
        std::memcpy(out, stock.pixel(x, y), 3);
        continue;
      }
      const Vec3f w = map.barycentric(x, y);
      const Vec3i& t = tris[f];
      const Vec3f p = w[0] * pos[t[0]] + w[1] * pos[t[1]] + w[2] * pos[t[2]];
      auto any = [&](const std::vector<uint8_t>& m) {
        return w[0] * m[t[0]] + w[1] * m[t[1]] + w[2] * m[t[2]] > 0.5f;
      };
      const Vec3f c = truthColor(p, any(lips), any(brow), any(scalp), any(ear));
      for (int k = 0; k < 3; ++k) out[k] = uint8_t(std::lround(c[k] * 255.0f));
    }
  return tex;
}

Expected<Mesh> withUvs(const Mesh& mesh, const std::vector<Vec2f>& uvs) {
  Mesh m = mesh;
  m.setCornerUvs(uvs);
  return m;
}

RenderResult render(const Mesh& mesh, const Camera& cam, const Image& tex, float ambient = 1.0f,
                    float diffuse = 0.0f) {
  RenderOptions ro;
  ro.light.ambient = ambient;
  ro.light.diffuse = diffuse;
  ro.default_material.texture = &tex;
  ro.supersample = 2;
  return std::move(renderMesh(mesh, cam, ro)).value();
}

// Face pixels: skin faces in front of the ears, excluding scalp and neck.
std::vector<uint8_t> faceFaces(const TemplateHead& head) {
  const auto pos = head.mesh.positions();
  const auto tris = head.mesh.triangles();
  const auto excluded = vertexMask(head, {"scalp", "neck", "ear_l", "ear_r"});
  float ear_z = 0.0f;
  int n = 0;
  for (const char* r : {"ear_l", "ear_r"}) {
    auto it = head.regions.find(r);
    if (it == head.regions.end()) continue;
    for (int v : it->second) ear_z += pos[v].z(), ++n;
  }
  ear_z = n ? ear_z / n : head.mesh.bounds().center().z();
  const int skin = head.mesh.partIndex("skin");
  std::vector<uint8_t> out(head.mesh.numFaces(), 0);
  for (int f = 0; f < head.mesh.numFaces(); ++f) {
    const Vec3i& t = tris[f];
    if (head.mesh.faceParts()[f] != skin) continue;
    if (excluded[t[0]] || excluded[t[1]] || excluded[t[2]]) continue;
    if ((pos[t[0]].z() + pos[t[1]].z() + pos[t[2]].z()) / 3.0f < ear_z) continue;
    out[f] = 1;
  }
  return out;
}

double psnr(const Image& a, const Image& b, const std::vector<uint8_t>& mask) {
  double se = 0.0;
  size_t n = 0;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    for (int k = 0; k < 3; ++k) {
      const double d = double(a.pixels[3 * i + k]) - double(b.pixels[3 * i + k]);
      se += d * d;
    }
    n += 3;
  }
  const double mse = n ? se / double(n) : 0.0;
  return mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : 99.0;
}

// SSIM (Wang et al. 2004) on luma with an 11x11 Gaussian window (sigma 1.5), averaged over mask.
double ssim(const Image& a, const Image& b, const std::vector<uint8_t>& mask) {
  const int w = a.width, h = a.height;
  auto luma = [](const Image& im) {
    std::vector<float> y(size_t(im.width) * im.height);
    for (size_t i = 0; i < y.size(); ++i)
      y[i] =
          0.299f * im.pixels[3 * i] + 0.587f * im.pixels[3 * i + 1] + 0.114f * im.pixels[3 * i + 2];
    return y;
  };
  const std::vector<float> x = luma(a), y = luma(b);
  float g[11];
  float gs = 0;
  for (int i = 0; i < 11; ++i) gs += g[i] = std::exp(-float((i - 5) * (i - 5)) / (2 * 1.5f * 1.5f));
  for (float& v : g) v /= gs;
  // Separable blur of the five moment images.
  auto blur = [&](const std::vector<float>& in) {
    std::vector<float> tmp(in.size()), out(in.size());
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) {
        float s = 0;
        for (int k = -5; k <= 5; ++k)
          s += g[k + 5] * in[size_t(r) * w + std::clamp(c + k, 0, w - 1)];
        tmp[size_t(r) * w + c] = s;
      }
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) {
        float s = 0;
        for (int k = -5; k <= 5; ++k)
          s += g[k + 5] * tmp[size_t(std::clamp(r + k, 0, h - 1)) * w + c];
        out[size_t(r) * w + c] = s;
      }
    return out;
  };
  std::vector<float> xx(x.size()), yy(x.size()), xy(x.size());
  for (size_t i = 0; i < x.size(); ++i)
    xx[i] = x[i] * x[i], yy[i] = y[i] * y[i], xy[i] = x[i] * y[i];
  const auto mx = blur(x), my = blur(y), sxx = blur(xx), syy = blur(yy), sxy = blur(xy);
  const double c1 = (0.01 * 255) * (0.01 * 255), c2 = (0.03 * 255) * (0.03 * 255);
  double sum = 0;
  size_t n = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    if (!mask[i]) continue;
    const double vx = sxx[i] - mx[i] * mx[i], vy = syy[i] - my[i] * my[i],
                 cxy = sxy[i] - mx[i] * my[i];
    sum += ((2 * mx[i] * my[i] + c1) * (2 * cxy + c2)) /
           ((mx[i] * mx[i] + my[i] * my[i] + c1) * (vx + vy + c2));
    ++n;
  }
  return n ? sum / double(n) : 0.0;
}

Image crop(const Image& im, int x0, int y0, int w, int h, int scale_down = 1) {
  x0 = std::clamp(x0, 0, im.width - 1), y0 = std::clamp(y0, 0, im.height - 1);
  w = std::min(w, im.width - x0), h = std::min(h, im.height - y0);
  Image out(w / scale_down, h / scale_down, 3, 0);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      std::memcpy(out.pixel(x, y), im.pixel(x0 + x * scale_down, y0 + y * scale_down), 3);
  return out;
}

Image sideBySide(const Image& a, const Image& b) {
  Image out(a.width + b.width + 4, std::max(a.height, b.height), 3, 255);
  for (int y = 0; y < a.height; ++y)
    std::memcpy(out.pixel(0, y), a.pixel(0, y), size_t(a.width) * 3);
  for (int y = 0; y < b.height; ++y)
    std::memcpy(out.pixel(a.width + 4, y), b.pixel(0, y), size_t(b.width) * 3);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int size = 2048, repeat = 3;
  std::string docs;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--size"))
      size = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--docs"))
      docs = argv[i + 1];
    else if (!std::strcmp(argv[i], "--repeat"))
      repeat = std::atoi(argv[i + 1]);
  }
  auto head_or = loadTemplateHead();
  if (!head_or) {
    std::fprintf(stderr, "texturing_bench: %s\n", head_or.error().toString().c_str());
    return 1;
  }
  const TemplateHead& head = *head_or;
  TextureBuilderOptions opt;
  opt.atlas.size = size;
  auto t0 = std::chrono::steady_clock::now();
  auto builder = TextureBuilder::create(head, opt);
  if (!builder) {
    std::fprintf(stderr, "texturing_bench: %s\n", builder.error().toString().c_str());
    return 1;
  }
  const double create_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "atlas: %d islands, fill %.3f, %.0f texels/m; builder setup %.0f ms (once per template)\n",
      int(builder->atlas().islands.size()), builder->atlas().fill,
      builder->atlas().texels_per_metre, create_ms);

  // Truth: the stock parts come from a first build (they do not depend on the photos).
  const Mesh& mesh = head.mesh;
  const Vec3f centre = mesh.bounds().center();
  const Eigen::AlignedBox3f box = mesh.bounds();
  const float extent = box.sizes().maxCoeff();
  const int photo = 1024;
  const float distance = 1.2f;
  const float focal = 0.85f * photo * distance / extent;
  const Camera front_cam = Camera::orbitPinhole(0, 0, centre, distance, focal, photo, photo);
  const Camera profile_cam = Camera::orbitPinhole(90, 0, centre, distance, focal, photo, photo);
  Image blank(photo, photo, 3, 128);
  auto stock = builder->build(mesh, {&blank, front_cam}, {&blank, profile_cam});
  if (!stock) {
    std::fprintf(stderr, "texturing_bench: %s\n", stock.error().toString().c_str());
    return 1;
  }
  const Image truth = buildTruthTexture(head, *builder, stock->texture);
  const Mesh atlas_mesh = std::move(withUvs(mesh, builder->atlas().corner_uvs)).value();

  // Photos: unlit albedo under two different lights: the front white at full intensity, the
  // profile warmer and dimmer (a different lamp), so the two disagree in colour.
  Image front = render(atlas_mesh, front_cam, truth).color;
  Image profile = render(atlas_mesh, profile_cam, truth).color;
  const Vec3f profile_light(1.06f, 0.94f, 0.82f);
  for (size_t i = 0; i < profile.pixels.size(); ++i)
    profile.pixels[i] =
        uint8_t(std::clamp(std::lround(profile.pixels[i] * profile_light[i % 3]), 0L, 255L));

  // Rebuild; time the best of `repeat` runs (CPU time of this one thread, and wall time).
  Expected<TextureResult> result = makeError(ErrorCode::kInternal, "not run");
  double best_cpu = INFINITY, best_wall = INFINITY;
  for (int r = 0; r < std::max(1, repeat); ++r) {
    result = builder->build(mesh, {&front, front_cam}, {&profile, profile_cam});
    if (!result) {
      std::fprintf(stderr, "texturing_bench: %s\n", result.error().toString().c_str());
      return 1;
    }
    best_cpu = std::min(best_cpu, result->stats.cpu_ms_total);
    best_wall = std::min(best_wall, result->stats.ms_total);
  }
  const TextureStats& st = result->stats;
  std::printf(
      "stages (thread CPU ms, last run): visibility %.1f projection %.1f seam %.1f fill %.1f total "
      "%.1f (wall %.1f)\n",
      st.ms_visibility, st.ms_projection, st.ms_seam, st.ms_fill, st.cpu_ms_total, st.ms_total);
  std::printf("coverage: front %.3f side %.3f filled %.3f false-ear %.3f stock %.3f\n",
              st.coverage_front, st.coverage_side, st.coverage_filled, st.coverage_false_ear,
              st.coverage_stock);

  // Compare renders of the rebuilt head with renders of the truth.
  const std::vector<uint8_t> face = faceFaces(head);
  Mesh rebuilt_mesh = std::move(withUvs(mesh, result->corner_uvs)).value();
  double p[3], s[3];
  const int view = 512;
  const float view_focal = 0.85f * view * distance / extent;
  const float yaws[3] = {0, 45, 90};
  std::vector<Image> views_truth, views_ours;
  for (int k = 0; k < 3; ++k) {
    const Camera cam = Camera::orbitPinhole(yaws[k], 0, centre, distance, view_focal, view, view);
    const RenderResult rt = render(atlas_mesh, cam, truth);
    const RenderResult ro = render(rebuilt_mesh, cam, result->texture);
    std::vector<uint8_t> mask(size_t(view) * view, 0);
    for (size_t i = 0; i < mask.size(); ++i) {
      const int f = rt.triangle_id.data[i];
      mask[i] = f >= 0 && face[f] && rt.mask.data[i] == 255;
    }
    p[k] = psnr(rt.color, ro.color, mask);
    s[k] = ssim(rt.color, ro.color, mask);
    std::printf("view %2.0f deg: PSNR %.2f dB, SSIM %.4f over %zu face pixels\n", yaws[k], p[k],
                s[k], size_t(std::count(mask.begin(), mask.end(), 1)));
    views_truth.push_back(rt.color);
    views_ours.push_back(ro.color);
  }
  // The far (mirrored) side at -45 degrees, for information.
  double p_far = 0;
  {
    const Camera cam = Camera::orbitPinhole(-45, 0, centre, distance, view_focal, view, view);
    const RenderResult rt = render(atlas_mesh, cam, truth);
    const RenderResult ro = render(rebuilt_mesh, cam, result->texture);
    std::vector<uint8_t> mask(size_t(view) * view, 0);
    for (size_t i = 0; i < mask.size(); ++i) {
      const int f = rt.triangle_id.data[i];
      mask[i] = f >= 0 && face[f] && rt.mask.data[i] == 255;
    }
    p_far = psnr(rt.color, ro.color, mask);
    std::printf("view -45 deg (mirrored side): PSNR %.2f dB\n", p_far);
  }

  // Harder variant: photos with directional shading baked in (each its own lamp), rebuilt
  // without and with de-lighting, compared at 45 degrees with the unlit truth.
  double p45_lit = 0, p45_lit_delight = 0;
  {
    RenderOptions lit;
    lit.default_material.texture = &truth;
    lit.supersample = 2;
    lit.light.ambient = 0.6f;
    lit.light.diffuse = 0.4f;
    lit.light.direction = Vec3f(-0.3f, 0.5f, 1.0f).normalized();
    const Image front_lit = renderMesh(atlas_mesh, front_cam, lit)->color;
    lit.light.direction = Vec3f(1.0f, 0.3f, 0.3f).normalized();
    const Image profile_lit = renderMesh(atlas_mesh, profile_cam, lit)->color;
    const Camera cam = Camera::orbitPinhole(45, 0, centre, distance, view_focal, view, view);
    const RenderResult rt = render(atlas_mesh, cam, truth);
    std::vector<uint8_t> mask(size_t(view) * view, 0);
    for (size_t i = 0; i < mask.size(); ++i) {
      const int f = rt.triangle_id.data[i];
      mask[i] = f >= 0 && face[f] && rt.mask.data[i] == 255;
    }
    for (bool delight : {false, true}) {
      TextureBuilderOptions o = opt;
      o.delight = delight;
      auto b = TextureBuilder::create(head, o);
      auto r = b->build(mesh, {&front_lit, front_cam}, {&profile_lit, profile_cam});
      const double v = psnr(rt.color, render(rebuilt_mesh, cam, r->texture).color, mask);
      (delight ? p45_lit_delight : p45_lit) = v;
      std::printf("shaded photos, 45 deg, delight %s: PSNR %.2f dB (seam dE %.2f -> %.2f)\n",
                  delight ? "on " : "off", v, r->stats.seam_delta_e_before,
                  r->stats.seam_delta_e_after);
    }
  }

  if (!docs.empty()) {
    std::filesystem::create_directories(docs);
    // Seam: 45-degree renders without and with the Poisson levelling.
    TextureBuilderOptions no_seam = opt;
    no_seam.seam_blend = false;
    auto b2 = TextureBuilder::create(head, no_seam);
    auto r2 = b2->build(mesh, {&front, front_cam}, {&profile, profile_cam});
    const Camera cam45 = Camera::orbitPinhole(45, 0, centre, distance, view_focal, view, view);
    const Image before = render(rebuilt_mesh, cam45, r2->texture).color;
    const Image after = render(rebuilt_mesh, cam45, result->texture).color;
    const int c0 = view / 4;
    (void)writeImage(sideBySide(crop(before, c0, c0 / 2, view / 2, view * 5 / 8),
                                crop(after, c0, c0 / 2, view / 2, view * 5 / 8)),
                     std::filesystem::path(docs) / "seam_before_after.png");
    // False ear: view from behind the profile side, without and with the inpainting.
    TextureBuilderOptions no_ear = opt;
    no_ear.false_ear_fill = false;
    auto b3 = TextureBuilder::create(head, no_ear);
    auto r3 = b3->build(mesh, {&front, front_cam}, {&profile, profile_cam});
    const Camera cam_back = Camera::orbitPinhole(135, 0, centre, distance, view_focal, view, view);
    const Image ear_before = render(rebuilt_mesh, cam_back, r3->texture).color;
    const Image ear_after = render(rebuilt_mesh, cam_back, result->texture).color;
    const Image ear_truth = render(atlas_mesh, cam_back, truth).color;
    Image trio = sideBySide(sideBySide(crop(ear_truth, c0, c0 / 2, view / 2, view / 2),
                                       crop(ear_before, c0, c0 / 2, view / 2, view / 2)),
                            crop(ear_after, c0, c0 / 2, view / 2, view / 2));
    (void)writeImage(trio, std::filesystem::path(docs) / "false_ear_truth_before_after.png");
    // The rebuilt atlas and where each texel came from (front red, profile green, inpainted
    // blue, false ear yellow, stock grey), at a quarter of the size.
    const int q = std::max(1, size / 512);
    Image atlas_small = crop(result->texture, 0, 0, size, size, q);
    Image sources(atlas_small.width, atlas_small.height, 3, 0);
    const uint8_t palette[6][3] = {{0, 0, 0},     {220, 60, 60},  {60, 200, 60},
                                   {60, 90, 230}, {240, 220, 40}, {150, 150, 150}};
    for (int y = 0; y < sources.height; ++y)
      for (int x = 0; x < sources.width; ++x)
        std::memcpy(sources.pixel(x, y), palette[result->source.at(x * q, y * q)], 3);
    (void)writeImage(sideBySide(atlas_small, sources),
                     std::filesystem::path(docs) / "atlas_and_sources.png");
    std::printf("docs images written to %s\n", docs.c_str());
  }

  std::printf(
      "{\"psnr_0_db\": %.2f, \"psnr_45_db\": %.2f, \"psnr_90_db\": %.2f, \"ssim_0\": %.4f, "
      "\"ssim_45\": %.4f, \"ssim_90\": %.4f, \"psnr_minus45_db\": %.2f, \"psnr_45_shaded_db\": "
      "%.2f, \"psnr_45_shaded_delight_db\": %.2f, \"seam_delta_e_before\": "
      "%.3f, "
      "\"seam_delta_e_after\": %.3f, \"seam_pairs\": %d, \"texture_ms\": %.1f, "
      "\"texture_wall_ms\": %.1f, "
      "\"texture_size\": %d, \"atlas_fill\": %.3f, \"false_ear_texels\": %d, \"coverage_filled\": "
      "%.3f}\n",
      p[0], p[1], p[2], s[0], s[1], s[2], p_far, p45_lit, p45_lit_delight, st.seam_delta_e_before,
      st.seam_delta_e_after, st.seam_pairs, best_cpu, best_wall, size, st.atlas_fill,
      st.false_ear_texels, st.coverage_filled);
  return 0;
}
