#include "texturing/uv_raster.h"

#include <gtest/gtest.h>

#include <vector>

namespace ph {
namespace {

// Two triangles covering the unit square: every texel is covered once, and barycentric
// interpolation of the corner UVs gives back the texel centre.
TEST(UvRaster, SquareIsCoveredAndBarycentricsInterpolateUv) {
  const std::vector<Vec2f> uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
  const int n = 32;
  const TexelMap map = rasterizeUv(uvs, n, n, 0);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const int f = map.face.at(x, y);
      ASSERT_GE(f, 0) << x << "," << y;
      EXPECT_EQ(map.inside.at(x, y), 1);
      const Vec3f w = map.barycentric(x, y);
      EXPECT_NEAR(w.sum(), 1.0f, 1e-5);
      const Vec2f uv = w[0] * uvs[3 * f] + w[1] * uvs[3 * f + 1] + w[2] * uvs[3 * f + 2];
      const Vec2f expect = texelToUv(Vec2f(x + 0.5f, y + 0.5f), n, n);
      EXPECT_NEAR(uv.x(), expect.x(), 1e-5);
      EXPECT_NEAR(uv.y(), expect.y(), 1e-5);
    }
}

TEST(UvRaster, VUpConventionAndDilation) {
  // A small triangle near u = 0.25, v = 0.75: upper-left quarter of the image.
  const std::vector<Vec2f> uvs = {{0.2f, 0.7f}, {0.3f, 0.7f}, {0.25f, 0.8f}};
  const int n = 100;
  const TexelMap plain = rasterizeUv(uvs, n, n, 0);
  const TexelMap grown = rasterizeUv(uvs, n, n, 3);
  int inside = 0, grown_count = 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      if (plain.face.at(x, y) >= 0) {
        ++inside;
        EXPECT_LT(x, 50);
        EXPECT_LT(y, 50);
        EXPECT_EQ(grown.face.at(x, y), 0);
        EXPECT_EQ(grown.inside.at(x, y), 1);
      }
      if (grown.face.at(x, y) >= 0) {
        ++grown_count;
        const Vec3f w = grown.barycentric(x, y);
        EXPECT_GE(w.minCoeff(), 0.0f);  // clamped into the triangle
      }
    }
  EXPECT_NEAR(inside, 0.5 * 10 * 10, 8);    // area in texels
  EXPECT_GT(grown_count, inside + 3 * 30);  // a ring of 3 texels around a ~34-texel perimeter
  EXPECT_EQ(grown.face.at(0, 0), -1);
}

}  // namespace
}  // namespace ph
