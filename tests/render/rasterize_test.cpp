#include "render/rasterize.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace ph {
namespace {

// Exact (double) point-in-closed-triangle test, the reference for the closed rule.
bool insideClosed(const Vec2f& a, const Vec2f& b, const Vec2f& c, double px, double py) {
  auto edge = [&](const Vec2f& p, const Vec2f& q) {
    return (double(q.x()) - p.x()) * (py - p.y()) - (double(q.y()) - p.y()) * (px - p.x());
  };
  const double e0 = edge(a, b), e1 = edge(b, c), e2 = edge(c, a);
  return (e0 >= 0 && e1 >= 0 && e2 >= 0) || (e0 <= 0 && e1 <= 0 && e2 <= 0);
}

TEST(Rasterize, ClosedRuleCoversExactlyTheCentresInsideAKnownTriangle) {
  // Right triangle with legs of 10 px: the centres (x + 0.5, y + 0.5) with x + y <= 9 lie
  // inside, those with x + y = 9 exactly on the hypotenuse (x + 0.5 + y + 0.5 = 10).
  const Vec2f a(0, 0), b(10, 0), c(0, 10);
  Raster<uint8_t> mask(16, 16, 0);
  const std::vector<Vec2f> pts = {a, b, c};
  const std::vector<Vec3i> tris = {Vec3i(0, 1, 2)};
  fillTriangles(pts, tris, 255, &mask);
  int covered = 0;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      EXPECT_EQ(mask.at(x, y) == 255, x + y <= 9) << x << "," << y;
      covered += mask.at(x, y) == 255;
    }
  EXPECT_EQ(covered, 55);  // 10 + 9 + ... + 1
}

TEST(Rasterize, ClosedRuleMatchesAPointInTriangleTestEitherWinding) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-5.0f, 45.0f);
  for (int t = 0; t < 200; ++t) {
    const Vec2f a(u(rng), u(rng)), b(u(rng), u(rng)), c(u(rng), u(rng));
    std::vector<uint8_t> hit(40 * 40, 0);
    forEachPixelInTriangle(a, b, c, 40, 40, [&](int x, int y) { hit[size_t(y * 40 + x)]++; });
    for (int y = 0; y < 40; ++y)
      for (int x = 0; x < 40; ++x) {
        const bool ref = insideClosed(a, b, c, x + 0.5, y + 0.5);
        const uint8_t h = hit[size_t(y * 40 + x)];
        EXPECT_LE(h, 1);  // each pixel visited once
        // Float edge functions may differ from the exact test only at centres within
        // rounding of an edge; those are rare enough to count.
        if (h != ref) {
          const double d = 1e-3;
          EXPECT_TRUE(insideClosed(a, b, c, x + 0.5 + d, y + 0.5) !=
                          insideClosed(a, b, c, x + 0.5 - d, y + 0.5) ||
                      insideClosed(a, b, c, x + 0.5, y + 0.5 + d) !=
                          insideClosed(a, b, c, x + 0.5, y + 0.5 - d))
              << "pixel " << x << "," << y << " away from any edge disagrees";
        }
      }
  }
}

TEST(Rasterize, ClosedRuleZeroAreaCoversNothing) {
  int n = 0;
  forEachPixelInTriangle(Vec2f(1, 1), Vec2f(5, 5), Vec2f(9, 9), 16, 16, [&](int, int) { ++n; });
  EXPECT_EQ(n, 0);
}

// Counts per sample of the exact rule over a grid of `w` x `h` samples.
std::vector<int> exactCounts(const std::vector<Vec2f>& pts, const std::vector<Vec3i>& tris, int w,
                             int h, int row0 = 0, int row1 = -1) {
  if (row1 < 0) row1 = h;
  std::vector<int> count(size_t(w) * size_t(h), 0);
  for (const Vec3i& t : tris) {
    int64_t X[3], Y[3];
    for (int k = 0; k < 3; ++k) {
      X[k] = snapToSubpixel(pts[size_t(t[k])].x());
      Y[k] = snapToSubpixel(pts[size_t(t[k])].y());
    }
    ExactTriangle et;
    if (!setupExactTriangle(X, Y, w, row0, row1, &et)) continue;
    forEachExactSample(et, [&](int ix, int iy, int64_t e0, int64_t e1, int64_t e2) {
      EXPECT_GE(e0, 0);
      EXPECT_GE(e1, 0);
      EXPECT_GE(e2, 0);
      EXPECT_GE(iy, row0);
      EXPECT_LT(iy, row1);
      count[size_t(iy) * size_t(w) + size_t(ix)]++;
    });
  }
  return count;
}

TEST(Rasterize, ExactRuleCoversEverySampleOfASplitSquareOnce) {
  // A 12 x 12 square on sample boundaries, split along a diagonal through sample centres (the
  // centres (i + 0.5, i + 0.5) lie exactly on the shared edge) and fanned around an interior
  // point: every covered centre is covered by exactly one triangle, and the count is the area.
  const std::vector<Vec2f> pts = {{2, 2}, {14, 2}, {14, 14}, {2, 14}, {7.3f, 9.1f}};
  for (const std::vector<Vec3i>& tris :
       {std::vector<Vec3i>{{0, 1, 2}, {0, 2, 3}},
        std::vector<Vec3i>{{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}},
        std::vector<Vec3i>{{0, 2, 1}, {0, 3, 2}}}) {  // clockwise too
    const auto count = exactCounts(pts, tris, 16, 16);
    int total = 0;
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x) {
        const bool inside = x >= 2 && x < 14 && y >= 2 && y < 14;
        EXPECT_EQ(count[size_t(y * 16 + x)], inside ? 1 : 0) << x << "," << y;
        total += count[size_t(y * 16 + x)];
      }
    EXPECT_EQ(total, 144);
  }
}

TEST(Rasterize, ExactRuleCountMatchesAreaAndSharedEdgesOnce) {
  // A random fan of triangles around a centre tiles its polygon: no sample is covered twice
  // and the number of samples approaches the polygon's area.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> jitter(-0.3f, 0.3f);
  const int n = 17;
  std::vector<Vec2f> pts = {{50.25f, 49.75f}};
  for (int i = 0; i < n; ++i) {
    const float a = 2 * 3.14159265f * (i + jitter(rng)) / n;
    const float r = 40.0f + 5.0f * jitter(rng);
    pts.emplace_back(50 + r * std::cos(a), 50 + r * std::sin(a));
  }
  std::vector<Vec3i> tris;
  double area = 0;
  for (int i = 0; i < n; ++i) {
    const int p = 1 + i, q = 1 + (i + 1) % n;
    tris.emplace_back(0, p, q);
    const Vec2f u = pts[size_t(p)] - pts[0], v = pts[size_t(q)] - pts[0];
    area += 0.5 * std::abs(double(u.x()) * v.y() - double(u.y()) * v.x());
  }
  const auto count = exactCounts(pts, tris, 100, 100);
  int total = 0;
  for (int c : count) {
    EXPECT_LE(c, 1);
    total += c;
  }
  EXPECT_NEAR(total, area, 0.01 * area);
  // Bands of rows see the same samples as the whole grid.
  const auto top = exactCounts(pts, tris, 100, 100, 0, 37);
  const auto bottom = exactCounts(pts, tris, 100, 100, 37, 100);
  for (size_t i = 0; i < count.size(); ++i) EXPECT_EQ(top[i] + bottom[i], count[i]);
}

TEST(Rasterize, ExactRuleBarycentricsFromEdgeFunctions) {
  // e_k / area is the weight of corner order[k]: it reproduces the sample position.
  const std::vector<Vec2f> pts = {{1.2f, 0.7f}, {9.8f, 3.1f}, {4.4f, 8.9f}};
  int64_t X[3], Y[3];
  for (int k = 0; k < 3; ++k)
    X[k] = snapToSubpixel(pts[size_t(k)].x()), Y[k] = snapToSubpixel(pts[size_t(k)].y());
  ExactTriangle et;
  ASSERT_TRUE(setupExactTriangle(X, Y, 16, 0, 16, &et));
  int n = 0;
  forEachExactSample(et, [&](int ix, int iy, int64_t e0, int64_t e1, int64_t e2) {
    const double e[3] = {double(e0), double(e1), double(e2)};
    double x = 0, y = 0;
    for (int k = 0; k < 3; ++k) {
      x += e[k] / double(et.area) * double(X[et.order[k]]) / double(kSubpixel);
      y += e[k] / double(et.area) * double(Y[et.order[k]]) / double(kSubpixel);
    }
    EXPECT_NEAR(x, ix + 0.5, 1e-5);
    EXPECT_NEAR(y, iy + 0.5, 1e-5);
    ++n;
  });
  EXPECT_GT(n, 20);
}

}  // namespace
}  // namespace ph
