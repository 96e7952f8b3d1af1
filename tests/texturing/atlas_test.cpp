#include "texturing/atlas.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "texturing/internal/atlas_pack.h"
#include "texturing/uv_raster.h"

namespace ph {
namespace {

struct Builder {
  std::vector<Vec3f> pos;
  std::vector<Vec3i> tris;
  std::vector<Vec2f> uvs;
  std::vector<int> parts;
  // A planar w x h quad (metres) at z, with source UVs squeezed into a tiny corner of the
  // source atlas like MakeHuman's head islands. Returns its first face.
  int quad(float w, float h, float z, Vec2f uv0, float uv_scale, int part) {
    const int v = int(pos.size());
    pos.insert(pos.end(), {{0, 0, z}, {w, 0, z}, {w, h, z}, {0, h, z}});
    const int f = int(tris.size());
    tris.push_back({v, v + 1, v + 2});
    tris.push_back({v, v + 2, v + 3});
    auto uv = [&](float x, float y) -> Vec2f { return uv0 + uv_scale * Vec2f(x, y); };
    uvs.insert(uvs.end(), {uv(0, 0), uv(w, 0), uv(w, h), uv(0, 0), uv(w, h), uv(0, h)});
    parts.push_back(part);
    parts.push_back(part);
    return f;
  }
  Mesh mesh() {
    auto m = Mesh::create(pos, tris, uvs);
    EXPECT_TRUE(m.ok());
    m->setFaceParts({"skin", "mouth_cavity"}, parts);
    return std::move(m).value();
  }
};

float uvArea(const Atlas& a, int f) {
  const Vec2f* c = &a.corner_uvs[3 * f];
  const Vec2f e1 = c[1] - c[0], e2 = c[2] - c[0];
  return 0.5f * std::abs(e1.x() * e2.y() - e1.y() * e2.x());
}

TEST(Atlas, RepacksIslandsWithUniformDensityAndNoOverlap) {
  Builder b;
  // Different source UV scales: the packer must equalise texel density by 3D area.
  const int big = b.quad(0.20f, 0.25f, 0.0f, {0.10f, 0.10f}, 0.2f, 0);
  const int mid = b.quad(0.10f, 0.06f, 0.1f, {0.40f, 0.10f}, 0.5f, 0);
  const int small = b.quad(0.04f, 0.03f, 0.2f, {0.60f, 0.10f}, 1.0f, 0);
  const int mouth = b.quad(0.05f, 0.05f, 0.3f, {0.80f, 0.10f}, 1.0f, 1);
  const Mesh mesh = b.mesh();
  AtlasOptions opt;
  opt.size = 1024;
  opt.back_cut_deg = 0.0f;  // packing only: no extra cuts in these flat quads
  auto atlas = buildAtlas(mesh, opt);
  ASSERT_TRUE(atlas.ok());
  EXPECT_EQ(atlas->islands.size(), 4u);
  for (const Vec2f& uv : atlas->corner_uvs) {
    EXPECT_GE(uv.minCoeff(), 0.0f);
    EXPECT_LE(uv.maxCoeff(), 1.0f);
  }
  // Texel density: UV area per 3D area equal for skin islands, 0.35^2 of it for the mouth.
  const float d_big = uvArea(*atlas, big) / (0.5f * 0.20f * 0.25f);
  EXPECT_NEAR(uvArea(*atlas, mid) / (0.5f * 0.10f * 0.06f), d_big, 1e-3f * d_big);
  EXPECT_NEAR(uvArea(*atlas, small) / (0.5f * 0.04f * 0.03f), d_big, 1e-3f * d_big);
  EXPECT_NEAR(uvArea(*atlas, mouth) / (0.5f * 0.05f * 0.05f), 0.35f * 0.35f * d_big, 1e-3f * d_big);
  // Islands keep the gutter: grown by just under half of it, no two islands touch a texel.
  const int g = opt.gutter();
  Raster<uint8_t> owners(1024, 1024, 0);
  for (const AtlasIsland& island : atlas->islands) {
    std::vector<Vec2f> uvs;
    for (int f : island.faces)
      for (int k = 0; k < 3; ++k) uvs.push_back(atlas->corner_uvs[3 * f + k]);
    const TexelMap one = rasterizeUv(uvs, 1024, 1024, g / 2 - 1);
    for (size_t i = 0; i < one.face.data.size(); ++i) owners.data[i] += one.face.data[i] >= 0;
  }
  EXPECT_LE(*std::max_element(owners.data.begin(), owners.data.end()), 1);
  // Fill: rectangles are the best case, most of the square must be used.
  EXPECT_GT(atlas->fill, 0.6f);
  // Rasterised, no texel is claimed by two islands' triangles at once.
  const TexelMap map = rasterizeUv(atlas->corner_uvs, 1024, 1024, 0);
  int covered = 0;
  for (int f : map.face.data) covered += f >= 0;
  EXPECT_NEAR(covered / (1024.0 * 1024.0), atlas->fill, 0.01);
}

TEST(Atlas, SplitsIslandsAtUvSeams) {
  // Two triangles sharing the edge (1, 2) in 3D; UVs agree on it in the first mesh only.
  const std::vector<Vec3f> pos = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  const std::vector<Vec3i> tris = {{0, 1, 2}, {1, 3, 2}};
  const std::vector<Vec2f> joined = {{0, 0}, {1, 0}, {0, 1}, {1, 0}, {1, 1}, {0, 1}};
  std::vector<Vec2f> cut = joined;
  cut[3] = {2, 0};
  cut[5] = {2, 1};
  cut[4] = {3, 1};
  auto a = Mesh::create(pos, tris, joined);
  auto b = Mesh::create(pos, tris, cut);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(uvIslands(*a).size(), 1u);
  EXPECT_EQ(uvIslands(*b).size(), 2u);
}

TEST(Atlas, OptionsAreChecked) {
  AtlasOptions opt;
  opt.size = 3000;
  EXPECT_EQ(opt.check().code(), ErrorCode::kInvalidArgument);
  opt.size = 4096;
  EXPECT_TRUE(opt.check().ok());
  auto mesh = Mesh::create({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
  ASSERT_TRUE(mesh.ok());
  EXPECT_EQ(buildAtlas(*mesh).code(), ErrorCode::kInvalidMesh);
}

}  // namespace
}  // namespace ph

namespace ph {
namespace {

// Four equal 1 m squares on a 1024 atlas with an 8-texel gutter: the best packing is 2 x 2,
// each square plus its gutter half of the bin (1024 - 8): 500 texels per metre.
TEST(AtlasPacking, BoxSearchFindsTheKnownBestScale) {
  AtlasOptions opt;
  opt.size = 1024;
  opt.gutter_px = 8;
  std::vector<internal::IslandShape> shapes(4);
  for (auto& s : shapes) {
    s.pts = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
    s.extent = Vec2f(1, 1);
  }
  const internal::Packing boxes = internal::packBoxes(shapes, opt);
  ASSERT_EQ(boxes.origin.size(), 4u);
  EXPECT_NEAR(boxes.scale, 500.0f, 0.01f);
  // Squares have no concavities to nest into: the mask packer cannot beat the boxes by more
  // than its grid's rounding, and it never overlaps them.
  const internal::Packing masks = internal::packMasks(shapes, boxes.scale, opt);
  EXPECT_LE(masks.scale, 500.0f * 1.01f);
  opt.mask_search_steps = 0;  // no search: no mask packing
  EXPECT_EQ(internal::packMasks(shapes, boxes.scale, opt).scale, 0.0f);
}

}  // namespace
}  // namespace ph
