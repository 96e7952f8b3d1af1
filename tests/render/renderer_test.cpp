#include "render/renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "tests/render/test_meshes.h"

namespace ph {
namespace {

using testing::makeSphere;

// A camera looking along world -Z (from +Z at the face) with image x = world x, image y = -world y.
Camera frontOrtho(float ppu, int w, int h) {
  return Camera::orbitOrthographic(0, 0, Vec3f::Zero(), ppu, w, h);
}

Mesh quad(float x0, float y0, float x1, float y1, float z) {
  // Counter-clockwise seen from +Z, so it faces the default camera.
  return std::move(Mesh::create({{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}},
                                {{0, 1, 2}, {0, 2, 3}},
                                {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}}))
      .value();
}

int64_t maskSum(const RenderResult& r) {
  int64_t s = 0;
  for (uint8_t m : r.mask.data) s += m;
  return s;
}
int countCovered(const RenderResult& r) {
  int n = 0;
  for (int32_t id : r.triangle_id.data) n += id >= 0;
  return n;
}

float srgbByte(float linear) {
  const float s =
      linear <= 0.0031308f ? linear * 12.92f : 1.055f * std::pow(linear, 1 / 2.4f) - 0.055f;
  return s * 255.0f;
}

TEST(Renderer, PixelAlignedQuadCoversExactAreaAtKnownDepth) {
  // 100 px per unit; the quad spans pixels [50, 150) in x and [60, 140) in y.
  const Camera cam = frontOrtho(100, 200, 200);
  const Mesh m = quad(-0.5f, -0.4f, 0.5f, 0.4f, 0.25f);
  auto r = renderMesh(m, cam);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  EXPECT_EQ(countCovered(*r), 100 * 80);
  EXPECT_EQ(maskSum(*r), int64_t(255) * 100 * 80);
  const float expected_depth = cam.toCamera(Vec3f(0, 0, 0.25f)).z();
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x) {
      const bool inside = x >= 50 && x < 150 && y >= 60 && y < 140;
      ASSERT_EQ(r->triangle_id.at(x, y) >= 0, inside) << x << "," << y;
      const float depth = r->depth.at(x, y);
      ASSERT_TRUE(inside ? std::abs(depth - expected_depth) < 1e-5f : std::isinf(depth)) << depth;
    }
}

TEST(Renderer, PinholeTriangleAreaMatchesProjection) {
  const float f = 400, d = 2.0f;
  const Camera cam = Camera::orbitPinhole(0, 0, Vec3f::Zero(), d, f, 400, 400);
  // A right triangle with legs 0.6 at world z = 0 (distance d): legs of f*0.6/d = 120 px.
  const Mesh m =
      std::move(Mesh::create({{-0.3f, -0.3f, 0}, {0.3f, -0.3f, 0}, {-0.3f, 0.3f, 0}}, {{0, 1, 2}}))
          .value();
  auto r = renderMesh(m, cam);
  ASSERT_TRUE(r.ok());
  const double legs = f * 0.6 / d;
  const double area = 0.5 * legs * legs;
  EXPECT_NEAR(countCovered(*r), area, 2.0 * legs * 0.5);  // within half a pixel of perimeter
  for (int y = 0; y < 400; ++y)
    for (int x = 0; x < 400; ++x)
      if (r->triangle_id.at(x, y) >= 0) {
        ASSERT_NEAR(r->depth.at(x, y), d, 1e-4f);
      }
}

TEST(Renderer, SphereMaskAreaMatchesDisc) {
  const float radius = 0.8f, ppu = 150;
  const Mesh sphere = makeSphere(radius, 96, 192);
  const Camera cam = frontOrtho(ppu, 300, 300);
  const double disc = std::numbers::pi * (radius * ppu) * (radius * ppu);
  for (int k : {1, 2, 3, 4}) {
    RenderOptions opt;
    opt.supersample = k;
    auto r = renderMesh(sphere, cam, opt);
    ASSERT_TRUE(r.ok());
    EXPECT_NEAR(double(maskSum(*r)) / 255.0, disc, 0.01 * disc) << "supersample " << k;
    EXPECT_NEAR(double(countCovered(*r)), disc, 0.01 * disc) << "supersample " << k;
  }
}

TEST(Renderer, SupersampledEdgeGivesFractionalCoverage) {
  // Quad edge at x = 100.5 px: that pixel column is half covered.
  const Camera cam = frontOrtho(100, 200, 200);
  const Mesh m = quad(-0.5f, -0.5f, 0.005f, 0.5f, 0);
  RenderOptions opt;
  opt.supersample = 4;
  auto r = renderMesh(m, cam, opt);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->mask.at(99, 100), 255);
  EXPECT_NEAR(r->mask.at(100, 100), 128, 1);
  EXPECT_EQ(r->mask.at(101, 100), 0);
}

TEST(Renderer, BarycentricsReproduceTheSurfacePoint) {
  const Mesh sphere = makeSphere(0.7f, 40, 80, Vec3f(0.05f, -0.02f, 0.1f));
  const auto pos = sphere.positions();
  const auto tris = sphere.triangles();
  for (Projection proj : {Projection::kOrthographic, Projection::kPinhole}) {
    const Camera cam = proj == Projection::kOrthographic
                           ? Camera::orbitOrthographic(30, 15, Vec3f::Zero(), 120, 240, 200)
                           : Camera::orbitPinhole(30, 15, Vec3f::Zero(), 2.5f, 300, 240, 200);
    for (int k : {1, 2, 3}) {
      RenderOptions opt;
      opt.supersample = k;
      auto r = renderMesh(sphere, cam, opt);
      ASSERT_TRUE(r.ok());
      int checked = 0;
      for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
          const int f = r->triangle_id.at(x, y);
          if (f < 0) continue;
          const Vec3f b = r->barycentric.at(x, y);
          ASSERT_NEAR(b.sum(), 1.0f, 1e-5f);
          ASSERT_GE(b.minCoeff(), 0.0f);
          const Vec3i& t = tris[f];
          const Vec3f p = b[0] * pos[t[0]] + b[1] * pos[t[1]] + b[2] * pos[t[2]];
          const Vec3f q = cam.project(p);
          ASSERT_NEAR(q.x(), x + 0.5f, 2e-2f) << "pixel " << x << "," << y;
          ASSERT_NEAR(q.y(), y + 0.5f, 2e-2f) << "pixel " << x << "," << y;
          ASSERT_NEAR(r->depth.at(x, y), q.z(), 1e-4f * q.z());
          ++checked;
        }
      EXPECT_GT(checked, 10000);
    }
  }
}

TEST(Renderer, NearestSurfaceWins) {
  const Camera cam = frontOrtho(100, 100, 100);
  // Far quad first in the face list, near quad second: the near one must show everywhere.
  Mesh far = quad(-0.3f, -0.3f, 0.3f, 0.3f, -0.1f);
  std::vector<Vec3f> p(far.positions().begin(), far.positions().end());
  const Mesh near = quad(-0.2f, -0.2f, 0.2f, 0.2f, 0.1f);
  for (Vec3f v : near.positions()) p.push_back(v);
  const Mesh both =
      std::move(Mesh::create(p, {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}})).value();
  auto r = renderMesh(both, cam);
  ASSERT_TRUE(r.ok());
  EXPECT_GE(r->triangle_id.at(50, 50), 2);
  EXPECT_LT(r->triangle_id.at(25, 50), 2);
  EXPECT_GE(r->triangle_id.at(25, 50), 0);
}

TEST(Renderer, TextureLookupReturnsCheckerTexels) {
  // 8x8 texels, each a distinct colour; a pixel-aligned quad maps each texel to 20x20 pixels.
  Image tex(8, 8, 3);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      uint8_t* p = tex.pixel(x, y);
      p[0] = uint8_t(x * 32 + 7);
      p[1] = uint8_t(y * 32 + 3);
      p[2] = uint8_t((x + y) % 2 ? 250 : 10);
    }
  const Camera cam = frontOrtho(100, 200, 200);
  // Pixels 19.5 .. 179.5: texel centres fall on pixel centres 29.5 + 20 * t.
  const Mesh m = quad(-0.805f, -0.795f, 0.795f, 0.805f, 0);
  RenderOptions opt;
  opt.default_material.texture = &tex;
  opt.light.ambient = 1.0f;
  opt.light.diffuse = 0.0f;
  auto r = renderMesh(m, cam, opt);
  ASSERT_TRUE(r.ok());
  for (int ty = 0; ty < 8; ++ty)
    for (int tx = 0; tx < 8; ++tx) {
      // v grows upwards and so does world Y, so texture row ty shows in image row band ty.
      const uint8_t* got = r->color.pixel(29 + 20 * tx, 29 + 20 * ty);
      const uint8_t* want = tex.pixel(tx, ty);
      for (int c = 0; c < 3; ++c)
        ASSERT_NEAR(got[c], want[c], 1) << "texel " << tx << "," << ty << " channel " << c;
    }
  // Half way between two texel centres: bilinear gives the mean in linear light.
  auto lin = [](float b) {
    const float s = b / 255.0f;
    return s <= 0.04045f ? s / 12.92f : std::pow((s + 0.055f) / 1.055f, 2.4f);
  };
  const float mean = 0.5f * (lin(tex.pixel(2, 3)[2]) + lin(tex.pixel(3, 3)[2]));
  EXPECT_NEAR(r->color.pixel(29 + 20 * 2 + 10, 29 + 20 * 3)[2], srgbByte(mean), 1.0f);
  // Outside the quad: the (black) background.
  EXPECT_EQ(r->color.pixel(5, 5)[0], 0);
}

TEST(Renderer, LambertShadingAndPartMaterials) {
  const Camera cam = frontOrtho(100, 200, 100);
  // Left quad part 0, right quad part 1; both face +Z.
  Mesh m = std::move(Mesh::create({{-0.9f, -0.4f, 0},
                                   {-0.1f, -0.4f, 0},
                                   {-0.1f, 0.4f, 0},
                                   {-0.9f, 0.4f, 0},
                                   {0.1f, -0.4f, 0},
                                   {0.9f, -0.4f, 0},
                                   {0.9f, 0.4f, 0},
                                   {0.1f, 0.4f, 0}},
                                  {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}}))
               .value();
  m.setFaceParts({"a", "b"}, {0, 0, 1, 1});
  RenderOptions opt;
  opt.part_materials = {PartMaterial{nullptr, Vec3f(0.5f, 0.2f, 0.1f)},
                        PartMaterial{nullptr, Vec3f(0.1f, 0.6f, 0.3f)}};
  opt.light.direction = Vec3f(std::sin(1.0f), 0, std::cos(1.0f));  // 1 rad off the normal
  opt.light.ambient = 0.2f;
  opt.light.diffuse = 0.7f;
  opt.background = Vec3f(0.25f, 0.5f, 1.0f);
  auto r = renderMesh(m, cam, opt);
  ASSERT_TRUE(r.ok());
  const float shade = 0.2f + 0.7f * std::cos(1.0f);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(r->color.pixel(50, 50)[c], srgbByte(opt.part_materials[0].color[c] * shade), 0.6f);
    EXPECT_NEAR(r->color.pixel(150, 50)[c], srgbByte(opt.part_materials[1].color[c] * shade), 0.6f);
    EXPECT_NEAR(r->color.pixel(100, 50)[c], srgbByte(opt.background[c]), 0.6f);
  }
}

TEST(Renderer, ClosedMeshHasNoCracks) {
  const float radius = 0.8f, ppu = 200;
  const Mesh sphere = makeSphere(radius, 64, 128);
  for (float yaw : {0.0f, 33.0f, 90.0f}) {
    const Camera cam = Camera::orbitOrthographic(yaw, 20, Vec3f::Zero(), ppu, 400, 400);
    auto r = renderMesh(sphere, cam);
    ASSERT_TRUE(r.ok());
    // Every pixel centre well inside the silhouette must be covered.
    const float inner = radius * ppu * std::cos(std::numbers::pi_v<float> / 64) - 1.5f;
    for (int y = 0; y < 400; ++y)
      for (int x = 0; x < 400; ++x) {
        const float dx = x + 0.5f - 200, dy = y + 0.5f - 200;
        if (dx * dx + dy * dy < inner * inner) {
          ASSERT_GE(r->triangle_id.at(x, y), 0) << "hole at " << x << "," << y << " yaw " << yaw;
          ASSERT_EQ(r->mask.at(x, y), 255);
        }
      }
  }
}

TEST(Renderer, SharedEdgesAreCoveredExactlyOnce) {
  // A 20 x 20 grid of pixel-aligned cells (every vertex on a pixel centre, the worst case for
  // fill rules) plus jittered interior vertices: rendering each triangle alone must cover as
  // many pixels in total as rendering the mesh, which covers the analytic square.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> jitter(-0.3f, 0.3f);
  for (bool jittered : {false, true}) {
    const int n = 20;
    const float cell = 0.05f;  // 5 px at 100 px/unit
    std::vector<Vec3f> p;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        // Pixel centres are at world (k + 0.5 - 100) / 100 for the 200 px camera.
        Vec3f v(-0.5f + 0.005f + i * cell, -0.5f + 0.005f + j * cell, 0);
        if (jittered && i > 0 && j > 0 && i < n && j < n)
          v += Vec3f(jitter(rng), jitter(rng), 0) * cell;
        p.push_back(v);
      }
    std::vector<Vec3i> t;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
        if ((i + j) % 2) {
          t.emplace_back(a, b, d);
          t.emplace_back(a, d, c);
        } else {
          t.emplace_back(a, b, c);
          t.emplace_back(b, d, c);
        }
      }
    const Camera cam = frontOrtho(100, 200, 200);
    const Mesh mesh = std::move(Mesh::create(p, t)).value();
    auto whole = renderMesh(mesh, cam);
    ASSERT_TRUE(whole.ok());
    int sum = 0;
    for (const Vec3i& tri : t) {
      const Mesh one =
          std::move(Mesh::create({p[tri[0]], p[tri[1]], p[tri[2]]}, {{0, 1, 2}})).value();
      auto r = renderMesh(one, cam);
      ASSERT_TRUE(r.ok());
      sum += countCovered(*r);
    }
    EXPECT_EQ(sum, countCovered(*whole)) << (jittered ? "jittered" : "aligned");
    // The square's corners are on pixel centres 50.5 .. 150.5: the top-left rule keeps one
    // boundary row and column, so 100 x 100 pixels.
    EXPECT_EQ(countCovered(*whole), 100 * 100);
  }
}

TEST(Renderer, BackfaceCulling) {
  const Camera cam = frontOrtho(100, 200, 200);
  const Mesh front = quad(-0.5f, -0.5f, 0.5f, 0.5f, 0);
  const Mesh back =
      std::move(Mesh::create({{-0.5f, -0.5f, 0}, {0.5f, 0.5f, 0}, {0.5f, -0.5f, 0}}, {{0, 1, 2}}))
          .value();
  RenderOptions opt;
  opt.cull_backfaces = true;
  EXPECT_EQ(countCovered(*renderMesh(front, cam, opt)), 100 * 100);
  EXPECT_EQ(countCovered(*renderMesh(back, cam, opt)), 0);
  opt.cull_backfaces = false;
  EXPECT_GT(countCovered(*renderMesh(back, cam, opt)), 4000);
  // A closed sphere looks the same with and without culling.
  const Mesh sphere = makeSphere(0.8f, 32, 64);
  RenderOptions cull;
  cull.cull_backfaces = true;
  auto culled = renderMesh(sphere, cam, cull);
  auto all = renderMesh(sphere, cam);
  EXPECT_EQ(culled->mask.data, all->mask.data);
  EXPECT_EQ(culled->triangle_id.data, all->triangle_id.data);
}

TEST(Renderer, OrthographicAndDistantPinholeAgree) {
  const Mesh sphere = makeSphere(0.5f, 48, 96, Vec3f(0.1f, 0.05f, 0));
  const float ppu = 150, dist = 2000;
  const Camera ortho = Camera::orbitOrthographic(20, 10, Vec3f::Zero(), ppu, 200, 200);
  const Camera pin = Camera::orbitPinhole(20, 10, Vec3f::Zero(), dist, ppu * dist, 200, 200);
  auto a = renderMesh(sphere, ortho);
  auto b = renderMesh(sphere, pin);
  ASSERT_TRUE(a.ok() && b.ok());
  int uni = 0, inter = 0, same_tri = 0;
  for (size_t i = 0; i < a->mask.data.size(); ++i) {
    const bool ia = a->mask.data[i] > 0, ib = b->mask.data[i] > 0;
    uni += ia || ib;
    inter += ia && ib;
    same_tri += ia && ib && a->triangle_id.data[i] == b->triangle_id.data[i];
  }
  EXPECT_GT(double(inter) / uni, 0.995);
  EXPECT_GT(double(same_tri) / inter, 0.98);
  // Where both see the same triangle, the shading (normals, light) is the same.
  for (size_t i = 0; i < a->mask.data.size(); ++i)
    if (a->triangle_id.data[i] >= 0 && a->triangle_id.data[i] == b->triangle_id.data[i]) {
      for (int c = 0; c < 3; ++c)
        ASSERT_NEAR(a->color.pixels[3 * i + c], b->color.pixels[3 * i + c], 2);
    }
}

TEST(Renderer, VisibilityOnlySkipsColour) {
  const Camera cam = frontOrtho(100, 64, 64);
  RenderOptions opt;
  opt.shade = false;
  auto r = renderMesh(quad(-0.2f, -0.2f, 0.2f, 0.2f, 0), cam, opt);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->color.empty());
  EXPECT_EQ(countCovered(*r), 40 * 40);
}

TEST(Renderer, RejectsBadInput) {
  const Mesh m = quad(-0.2f, -0.2f, 0.2f, 0.2f, 0);
  Camera cam = frontOrtho(100, 64, 64);
  RenderOptions opt;
  opt.supersample = 5;
  EXPECT_EQ(renderMesh(m, cam, opt).code(), ErrorCode::kInvalidArgument);
  opt = {};
  opt.background = Vec3f(2, 0, 0);
  EXPECT_EQ(renderMesh(m, cam, opt).code(), ErrorCode::kInvalidArgument);
  cam.width = 0;
  EXPECT_EQ(renderMesh(m, cam).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(renderMesh(Mesh(), frontOrtho(100, 64, 64)).code(), ErrorCode::kInvalidMesh);
}

TEST(Renderer, PinholeDropsTrianglesBehindTheCamera) {
  const Camera cam = Camera::orbitPinhole(0, 0, Vec3f::Zero(), 1.0f, 100, 100, 100);
  // Camera at z = 1 looking down -Z: a quad at z = 2 is behind it.
  auto r = renderMesh(quad(-0.5f, -0.5f, 0.5f, 0.5f, 2.0f), cam);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(countCovered(*r), 0);
}

}  // namespace
}  // namespace ph
