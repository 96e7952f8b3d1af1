#include "render/renderer.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "core/bilinear.h"
#include "render/rasterize.h"

namespace ph {

namespace {

// Pinhole triangles with a corner nearer than this (camera z) are dropped, not clipped.
constexpr float kNearPlane = 1e-4f;
// Samples per band when supersampling: bounds the temporary buffers to ~32 MB.
constexpr int64_t kMaxBandSamples = int64_t(1) << 22;

float srgbToLinear(float s) {
  return s <= 0.04045f ? s / 12.92f : std::pow((s + 0.055f) / 1.055f, 2.4f);
}
float linearToSrgb(float l) {
  return l <= 0.0031308f ? l * 12.92f : 1.055f * std::pow(l, 1.0f / 2.4f) - 0.055f;
}

// 8-bit sRGB -> linear, and linear (quantised to 1/kEncodeSteps) -> 8-bit sRGB.
struct ColorLuts {
  static constexpr int kEncodeSteps = 16383;
  std::array<float, 256> decode;
  std::vector<uint8_t> encode;
  ColorLuts() : encode(kEncodeSteps + 1) {
    for (int i = 0; i < 256; ++i) decode[i] = srgbToLinear(i / 255.0f);
    for (int i = 0; i <= kEncodeSteps; ++i)
      encode[i] = uint8_t(
          std::lround(std::clamp(linearToSrgb(float(i) / kEncodeSteps), 0.0f, 1.0f) * 255.0f));
  }
  uint8_t toByte(float linear) const {
    const float c = std::clamp(linear, 0.0f, 1.0f);
    return encode[size_t(c * kEncodeSteps + 0.5f)];
  }
};

const ColorLuts& luts() {
  static const ColorLuts l;
  return l;
}

// Per-triangle data shared by rasterisation and shading.
struct TriSetup {
  bool valid = false;
  bool front = true;  // faces the camera
  std::array<double, 3> bx{}, by{},
      bc{};                          // screen-space barycentric planes: l_i = bx*x + by*y + bc
  std::array<float, 3> inv_z{};      // 1 / camera z per corner (pinhole), 1 for orthographic
  std::array<double, 3> sx{}, sy{};  // screen positions of the corners, pixels
};

struct Projected {
  float x = 0, y = 0, z = 0;  // pixels, camera depth
  bool ok = false;
};

// Rasterises all valid triangles into a sample grid of `scale` samples per pixel, rows
// [row0, row1) of the grid (exact rule, render/rasterize.h). key: smaller is nearer; id:
// winning triangle or -1.
void rasterizeBand(std::span<const Vec3i> tris, const std::vector<Projected>& proj,
                   const std::vector<TriSetup>& setup, bool pinhole, int scale, int grid_w,
                   int row0, int row1, float* key, int32_t* id) {
  const size_t n = size_t(grid_w) * size_t(row1 - row0);
  std::fill(key, key + n, std::numeric_limits<float>::infinity());
  std::fill(id, id + n, -1);
  for (size_t f = 0; f < tris.size(); ++f) {
    if (!setup[f].valid) continue;
    const Vec3i& t = tris[f];
    int64_t X[3], Y[3];
    float kv[3];
    for (int k = 0; k < 3; ++k) {
      const Projected& p = proj[t[k]];
      X[k] = snapToSubpixel(double(p.x) * scale);
      Y[k] = snapToSubpixel(double(p.y) * scale);
      kv[k] = pinhole ? -1.0f / p.z : p.z;
    }
    ExactTriangle tri;
    if (!setupExactTriangle(X, Y, grid_w, row0, row1, &tri)) continue;
    const float inv_area = 1.0f / float(tri.area);
    const float k0 = kv[tri.order[0]] * inv_area, k1 = kv[tri.order[1]] * inv_area,
                k2 = kv[tri.order[2]] * inv_area;
    const int32_t face = int32_t(f);
    forEachExactSample(tri, [&](int ix, int iy, int64_t e0, int64_t e1, int64_t e2) {
      // The bias of non-owning edges is at most 1 in 2^40; ignore it for depth.
      const float z = float(e0) * k0 + float(e1) * k1 + float(e2) * k2;
      const size_t i = size_t(iy - row0) * size_t(grid_w) + size_t(ix);
      if (z < key[i]) {
        key[i] = z;
        id[i] = face;
      }
    });
  }
}

// Perspective-correct barycentric weights of triangle `s` at pixel coordinates (x, y). A
// sample can be covered by the snapped triangle yet lie a hair outside the exact one; then the
// nearest point of the exact triangle is used (`exact`), or the weights are just clamped.
Vec3f baryAt(const TriSetup& s, double x, double y, bool exact = false) {
  double l[3];
  for (int k = 0; k < 3; ++k) l[k] = s.bx[k] * x + s.by[k] * y + s.bc[k];
  if (exact && std::min({l[0], l[1], l[2]}) < 0) {
    double best = std::numeric_limits<double>::infinity(), qx = x, qy = y;
    for (int k = 0; k < 3; ++k) {
      const double ax = s.sx[k], ay = s.sy[k], ex = s.sx[(k + 1) % 3] - ax,
                   ey = s.sy[(k + 1) % 3] - ay;
      const double len2 = ex * ex + ey * ey;
      const double t =
          len2 > 0 ? std::clamp(((x - ax) * ex + (y - ay) * ey) / len2, 0.0, 1.0) : 0.0;
      const double cx = ax + t * ex, cy = ay + t * ey;
      const double d = (cx - x) * (cx - x) + (cy - y) * (cy - y);
      if (d < best) {
        best = d;
        qx = cx;
        qy = cy;
      }
    }
    for (int k = 0; k < 3; ++k) l[k] = s.bx[k] * qx + s.by[k] * qy + s.bc[k];
  }
  double w[3], sum = 0;
  for (int k = 0; k < 3; ++k) sum += (w[k] = std::max(0.0, l[k]) * s.inv_z[k]);
  if (sum <= 0) return Vec3f(1.0f / 3, 1.0f / 3, 1.0f / 3);
  return Vec3f(float(w[0] / sum), float(w[1] / sum), float(w[2] / sum));
}

struct LinearTexel {
  float r, g, b;
};

// Bilinear sample; UV (0,0) is the image's bottom-left corner, coordinates outside [0,1] repeat.
LinearTexel sampleTexture(const Image& tex, const float* decode, Vec2f uv) {
  auto fract = [](float t) { return t >= 0.0f && t < 1.0f ? t : t - std::floor(t); };
  const BilinearTaps t = bilinearTaps(tex.width, tex.height, fract(uv.x()) * tex.width,
                                      (1.0f - fract(uv.y())) * tex.height);
  const uint8_t* p00 = tex.pixel(t.x0, t.y0);
  const uint8_t* p10 = tex.pixel(t.x1, t.y0);
  const uint8_t* p01 = tex.pixel(t.x0, t.y1);
  const uint8_t* p11 = tex.pixel(t.x1, t.y1);
  const float w00 = t.w00, w10 = t.w10, w01 = t.w01, w11 = t.w11;
  float c[3];
  const int rgb = tex.channels >= 3 ? 1 : 0;  // grey textures replicate channel 0
  for (int ch = 0; ch < 3; ++ch) {
    const int i = ch * rgb;
    c[ch] =
        w00 * decode[p00[i]] + w10 * decode[p10[i]] + w01 * decode[p01[i]] + w11 * decode[p11[i]];
  }
  return {c[0], c[1], c[2]};
}

// Everything the shading of one sample needs, resolved once per render.
struct Shader {
  std::span<const Vec3i> tris;
  std::span<const Vec2f> uvs;  // #F*3 or empty
  const RenderOptions& options;
  const std::vector<TriSetup>& setup;
  // Ambient + Lambert at each vertex (#V), for front faces and, with the normal flipped, for
  // back faces seen through an opening (two-sided lighting).
  std::vector<float> light_front, light_back;
  std::vector<const PartMaterial*> face_material;  // #F
  Vec3f background;
  bool pinhole;

  Vec3f shade(int f, double px, double py) const { return shade(f, baryAt(setup[f], px, py)); }
  // b: perspective-correct barycentric weights of the sample in triangle f.
  Vec3f shade(int f, const Vec3f& b) const {
    const TriSetup& s = setup[f];
    const Vec3i& t = tris[f];
    const PartMaterial& mat = *face_material[f];
    Vec3f albedo = mat.color;
    if (mat.texture && !mat.texture->empty() && !uvs.empty()) {
      const Vec2f* uv = uvs.data() + 3 * size_t(f);
      const LinearTexel c = sampleTexture(*mat.texture, luts().decode.data(),
                                          b[0] * uv[0] + b[1] * uv[1] + b[2] * uv[2]);
      albedo = Vec3f(c.r, c.g, c.b);
    }
    const std::vector<float>& lit = s.front ? light_front : light_back;
    const float light = b[0] * lit[t[0]] + b[1] * lit[t[1]] + b[2] * lit[t[2]];
    return albedo * light;
  }
};

Status checkCamera(const Camera& camera) {
  if (camera.width <= 0 || camera.height <= 0 ||
      int64_t(camera.width) * camera.height > (int64_t(1) << 28))
    return makeError(ErrorCode::kInvalidArgument, "camera size " + std::to_string(camera.width) +
                                                      "x" + std::to_string(camera.height) +
                                                      " is empty or too large");
  if (!(camera.fx > 0) || !(camera.fy > 0) || !std::isfinite(camera.fx) ||
      !std::isfinite(camera.fy))
    return makeError(ErrorCode::kInvalidArgument, "camera focal/scale fx, fy must be positive");
  return {};
}

bool inUnit(float v) { return v >= 0.0f && v <= 1.0f; }
bool inUnit(const Vec3f& c) { return inUnit(c.x()) && inUnit(c.y()) && inUnit(c.z()); }

}  // namespace

Status RenderOptions::check() const {
  if (supersample < 1 || supersample > 4)
    return makeError(ErrorCode::kInvalidArgument,
                     "supersample must be 1..4, got " + std::to_string(supersample));
  if (!inUnit(light.ambient) || !inUnit(light.diffuse))
    return makeError(ErrorCode::kInvalidArgument, "light ambient and diffuse must be in 0..1");
  if (!(light.direction.norm() > 1e-6f) || !light.direction.allFinite())
    return makeError(ErrorCode::kInvalidArgument, "light direction must be a non-zero vector");
  if (!inUnit(background))
    return makeError(ErrorCode::kInvalidArgument, "background must be in 0..1");
  if (!inUnit(default_material.color))
    return makeError(ErrorCode::kInvalidArgument, "default material colour must be in 0..1");
  for (const PartMaterial& m : part_materials)
    if (!inUnit(m.color))
      return makeError(ErrorCode::kInvalidArgument, "part material colour must be in 0..1");
  auto badTexture = [](const PartMaterial& m) {
    return m.texture && !m.texture->empty() &&
           (m.texture->channels < 1 || m.texture->channels > 4 ||
            m.texture->pixels.size() !=
                size_t(m.texture->width) * m.texture->height * m.texture->channels);
  };
  if (badTexture(default_material))
    return makeError(ErrorCode::kInvalidArgument, "default texture is malformed");
  for (const PartMaterial& m : part_materials)
    if (badTexture(m)) return makeError(ErrorCode::kInvalidArgument, "a part texture is malformed");
  return {};
}

namespace {

template <typename T>
void resetRaster(Raster<T>& r, int w, int h, T fill) {
  r.width = w;
  r.height = h;
  r.data.assign(size_t(w) * size_t(h), fill);  // keeps the capacity of a reused result
}

// Every vertex projected once, so shared edges snap identically in every triangle.
// k: samples per pixel along each axis (bounds the snapped coordinates).
std::vector<Projected> projectVertices(const Mesh& mesh, const Camera& camera, int k) {
  const bool pinhole = camera.projection == Projection::kPinhole;
  const auto positions = mesh.positions();
  std::vector<Projected> proj(positions.size());
  for (size_t i = 0; i < positions.size(); ++i) {
    const Vec3f c = camera.toCamera(positions[i]);
    Projected& p = proj[i];
    if (pinhole) {
      p.ok = c.z() > kNearPlane;
      if (p.ok) {
        p.x = camera.fx * c.x() / c.z() + camera.cx;
        p.y = camera.fy * c.y() / c.z() + camera.cy;
      }
    } else {
      p.ok = true;
      p.x = camera.fx * c.x() + camera.cx;
      p.y = camera.fy * c.y() + camera.cy;
    }
    p.z = c.z();
    const float lim = kMaxSnappedSamples / float(k);
    p.ok = p.ok && std::isfinite(p.x) && std::isfinite(p.y) && std::abs(p.x) < lim &&
           std::abs(p.y) < lim;
  }
  return proj;
}

// Facing and screen-space barycentric planes of every triangle (#F); triangles with a corner
// off the projection, zero area or culled stay invalid.
std::vector<TriSetup> setupTriangles(std::span<const Vec3i> tris,
                                     const std::vector<Projected>& proj, bool pinhole,
                                     bool cull_backfaces) {
  std::vector<TriSetup> setup(tris.size());
  for (size_t f = 0; f < tris.size(); ++f) {
    const Vec3i& t = tris[f];
    const Projected &a = proj[t[0]], &b = proj[t[1]], &c = proj[t[2]];
    if (!a.ok || !b.ok || !c.ok) continue;
    const double area =
        (double(b.x) - a.x) * (double(c.y) - a.y) - (double(b.y) - a.y) * (double(c.x) - a.x);
    if (area == 0) continue;
    TriSetup& s = setup[f];
    // Camera y points down, so a triangle facing the camera winds clockwise on screen.
    s.front = area < 0;
    if (cull_backfaces && !s.front) continue;
    s.valid = true;
    const Projected* v[3] = {&a, &b, &c};
    for (int i = 0; i < 3; ++i) {
      const Projected& p1 = *v[(i + 1) % 3];
      const Projected& p2 = *v[(i + 2) % 3];
      // l_i = ((p2 - p1) x (p - p1)) / area
      s.bx[i] = -(double(p2.y) - p1.y) / area;
      s.by[i] = (double(p2.x) - p1.x) / area;
      s.bc[i] = ((double(p2.y) - p1.y) * p1.x - (double(p2.x) - p1.x) * p1.y) / area;
      s.inv_z[i] = pinhole ? 1.0f / v[i]->z : 1.0f;
      s.sx[i] = v[i]->x;
      s.sy[i] = v[i]->y;
    }
  }
  return setup;
}

// Per-vertex lighting and per-face materials; empty when options.shade is false.
void prepareShading(const Mesh& mesh, const RenderOptions& options, Shader* shader) {
  if (!options.shade) return;
  // Lighting per vertex and interpolated (Gouraud): for dense heads indistinguishable from
  // per-pixel normals and several times cheaper.
  const std::vector<Vec3f> normals = mesh.vertexNormals();
  const Vec3f l = options.light.direction.normalized();
  shader->light_front.resize(normals.size());
  shader->light_back.resize(normals.size());
  for (size_t v = 0; v < normals.size(); ++v) {
    const float d = normals[v].dot(l);
    shader->light_front[v] = options.light.ambient + options.light.diffuse * std::max(0.0f, d);
    shader->light_back[v] = options.light.ambient + options.light.diffuse * std::max(0.0f, -d);
  }
  const auto parts = mesh.faceParts();
  for (size_t f = 0; f < shader->face_material.size(); ++f) {
    const int p = parts.empty() ? -1 : parts[f];
    shader->face_material[f] = p >= 0 && p < int(options.part_materials.size())
                                   ? &options.part_materials[p]
                                   : &options.default_material;
  }
  shader->background = options.background;
}

void resetResult(int W, int H, bool shade, RenderResult* out) {
  resetRaster(out->depth, W, H, std::numeric_limits<float>::infinity());
  resetRaster(out->mask, W, H, uint8_t(0));
  resetRaster(out->triangle_id, W, H, int32_t(-1));
  resetRaster(out->barycentric, W, H, Vec3f(Vec3f::Zero()));
  if (shade) {
    out->color.width = W;
    out->color.height = H;
    out->color.channels = 3;
    out->color.pixels.resize(size_t(W) * H * 3);
  } else {
    out->color = Image();
  }
}

// Writes the per-pixel outputs of one render.
struct PixelWriter {
  std::span<const Vec3i> tris;
  const std::vector<Projected>& proj;
  const std::vector<TriSetup>& setup;
  RenderResult& out;
  const ColorLuts& lut = luts();

  // Depth from the exact (unsnapped) barycentrics, not the z-buffer key: near silhouettes the
  // 1/256-sample snap moves the key noticeably, and depth must agree with the 3D point.
  void centreBary(size_t i, int32_t f, const Vec3f& b) const {
    const Vec3i& t = tris[f];
    out.depth.data[i] = b[0] * proj[t[0]].z + b[1] * proj[t[1]].z + b[2] * proj[t[2]].z;
    out.triangle_id.data[i] = f;
    out.barycentric.data[i] = b;
  }
  void centre(size_t i, double x, double y, int32_t f) const {
    centreBary(i, f, baryAt(setup[f], x, y, /*exact=*/true));
  }
  void color(size_t i, const Vec3f& c) const {
    uint8_t* px = out.color.pixels.data() + 3 * i;
    px[0] = lut.toByte(c.x());
    px[1] = lut.toByte(c.y());
    px[2] = lut.toByte(c.z());
  }
};

// One sample per pixel: rasterise straight into the outputs (depth holds the z key first).
void renderSingleSample(const Shader& shader, bool shade, const PixelWriter& w) {
  RenderResult& out = w.out;
  const int W = out.depth.width, H = out.depth.height;
  rasterizeBand(shader.tris, w.proj, w.setup, shader.pinhole, 1, W, 0, H, out.depth.data.data(),
                out.triangle_id.data.data());
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      const size_t i = size_t(y) * W + x;
      const int32_t f = out.triangle_id.data[i];
      if (f < 0) {
        if (shade) w.color(i, shader.background);
        continue;
      }
      out.mask.data[i] = 255;
      const Vec3f b = baryAt(w.setup[f], x + 0.5, y + 0.5, /*exact=*/true);
      if (shade) w.color(i, shader.shade(f, b));
      w.centreBary(i, f, b);
    }
  }
}

// Colour and coverage of pixel (x, y) from its k x k samples in the band's id grid (rows from
// the band's first pixel row).
void resolvePixel(const Shader& shader, bool shade, const PixelWriter& w, const int32_t* id,
                  int grid_w, int k, int x, int y, int band_y) {
  const size_t i = size_t(y) * size_t(w.out.depth.width) + size_t(x);
  const int samples = k * k;
  int covered = 0;
  bool uniform = true;  // all samples on one triangle
  const int32_t first = id[size_t(band_y * k) * size_t(grid_w) + size_t(x * k)];
  for (int sy = 0; sy < k; ++sy) {
    const size_t row = size_t(band_y * k + sy) * size_t(grid_w);
    for (int sx = 0; sx < k; ++sx) {
      const int32_t f = id[row + size_t(x * k + sx)];
      covered += f >= 0;
      uniform = uniform && f == first;
    }
  }
  Vec3f sum = Vec3f::Zero();
  if (shade && covered > 0) {
    if (uniform) {
      // Like MSAA: a pixel inside one triangle is shaded once, at its centre.
      sum = float(samples) * shader.shade(first, x + 0.5, y + 0.5);
    } else {
      for (int sy = 0; sy < k; ++sy) {
        const size_t row = size_t(band_y * k + sy) * size_t(grid_w);
        for (int sx = 0; sx < k; ++sx) {
          const int32_t f = id[row + size_t(x * k + sx)];
          if (f >= 0) sum += shader.shade(f, x + (sx + 0.5) / k, y + (sy + 0.5) / k);
        }
      }
    }
  }
  w.out.mask.data[i] = uint8_t((255 * covered + samples / 2) / samples);
  if (shade)
    w.color(i, (sum + float(samples - covered) * shader.background) * (1.0f / float(samples)));
  // With an odd factor the middle sample of each pixel is its centre.
  if (k % 2 == 1) {
    const int32_t f = id[size_t(band_y * k + k / 2) * size_t(grid_w) + size_t(x * k + k / 2)];
    if (f >= 0) w.centre(i, x + 0.5, y + 0.5, f);
  }
}

// k x k samples per pixel, the sample grid processed in bands of pixel rows to bound its
// memory. With an even factor the pixel-centre buffers come from a separate 1x pass.
void renderSupersampled(const Shader& shader, bool shade, int k, const PixelWriter& w) {
  const int W = w.out.depth.width, H = w.out.depth.height;
  thread_local std::vector<float> key;
  thread_local std::vector<int32_t> id;
  const int grid_w = W * k;
  const int band_px = int(std::clamp<int64_t>(kMaxBandSamples / (int64_t(grid_w) * k), 1, H));
  const size_t band_samples = size_t(grid_w) * size_t(band_px) * k;
  if (key.size() < band_samples) {
    key.resize(band_samples);
    id.resize(band_samples);
  }
  for (int py0 = 0; py0 < H; py0 += band_px) {
    const int py1 = std::min(H, py0 + band_px);
    rasterizeBand(shader.tris, w.proj, w.setup, shader.pinhole, k, grid_w, py0 * k, py1 * k,
                  key.data(), id.data());
    for (int y = py0; y < py1; ++y)
      for (int x = 0; x < W; ++x)
        resolvePixel(shader, shade, w, id.data(), grid_w, k, x, y, y - py0);
  }
  if (k % 2 == 0) {
    const size_t n = size_t(W) * H;
    if (key.size() < n) {
      key.resize(n);
      id.resize(n);
    }
    rasterizeBand(shader.tris, w.proj, w.setup, shader.pinhole, 1, W, 0, H, key.data(), id.data());
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const size_t i = size_t(y) * W + x;
        if (id[i] >= 0) w.centre(i, x + 0.5, y + 0.5, id[i]);
      }
  }
}

}  // namespace

Status renderMesh(const Mesh& mesh, const Camera& camera, const RenderOptions& options,
                  RenderResult* result) {
  assert(result);
  PH_RETURN_IF_ERROR(options.check());
  PH_RETURN_IF_ERROR(checkCamera(camera));
  if (mesh.numFaces() == 0 || mesh.numVertices() == 0)
    return makeError(ErrorCode::kInvalidMesh, "cannot render an empty mesh");
  const bool pinhole = camera.projection == Projection::kPinhole;
  const int k = options.supersample;
  const std::vector<Projected> proj = projectVertices(mesh, camera, k);
  const auto tris = mesh.triangles();
  const std::vector<TriSetup> setup = setupTriangles(tris, proj, pinhole, options.cull_backfaces);
  Shader shader{tris,
                mesh.cornerUvs(),
                options,
                setup,
                {},
                {},
                std::vector<const PartMaterial*>(tris.size()),
                Vec3f(),
                pinhole};
  prepareShading(mesh, options, &shader);
  resetResult(camera.width, camera.height, options.shade, result);
  const PixelWriter writer{tris, proj, setup, *result};
  if (k == 1)
    renderSingleSample(shader, options.shade, writer);
  else
    renderSupersampled(shader, options.shade, k, writer);
  return {};
}

Expected<RenderResult> renderMesh(const Mesh& mesh, const Camera& camera,
                                  const RenderOptions& options) {
  RenderResult out;
  PH_RETURN_IF_ERROR(renderMesh(mesh, camera, options, &out));
  return out;
}

}  // namespace ph
