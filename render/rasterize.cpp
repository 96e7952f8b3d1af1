#include "render/rasterize.h"

#include <utility>

namespace ph {

void fillTriangles(std::span<const Vec2f> points, std::span<const Vec3i> triangles, uint8_t value,
                   Raster<uint8_t>* mask) {
  for (const Vec3i& t : triangles)
    forEachPixelInTriangle(points[size_t(t[0])], points[size_t(t[1])], points[size_t(t[2])],
                           mask->width, mask->height,
                           [&](int x, int y) { mask->at(x, y) = value; });
}

namespace {
constexpr int64_t kHalfSample = kSubpixel / 2;

// Smallest i with i * kSubpixel + kHalfSample >= v.
int64_t firstSample(int64_t v) {
  const int64_t num = v - kHalfSample;
  return num >= 0 ? (num + kSubpixel - 1) >> kSubpixelBits : -((-num) >> kSubpixelBits);
}
// Largest i with i * kSubpixel + kHalfSample <= v.
int64_t lastSample(int64_t v) {
  const int64_t num = v - kHalfSample;
  return num >= 0 ? num >> kSubpixelBits : -((-num + kSubpixel - 1) >> kSubpixelBits);
}
}  // namespace

bool setupExactTriangle(const int64_t X[3], const int64_t Y[3], int columns, int row0, int row1,
                        ExactTriangle* t) {
  int64_t area = (X[1] - X[0]) * (Y[2] - Y[0]) - (Y[1] - Y[0]) * (X[2] - X[0]);
  if (area == 0) return false;
  // Orient so that the inside has non-negative edge functions.
  int* o = t->order;
  o[0] = 0, o[1] = 1, o[2] = 2;
  if (area < 0) {
    std::swap(o[1], o[2]);
    area = -area;
  }
  t->area = area;
  const int64_t x0 = X[o[0]], y0 = Y[o[0]], x1 = X[o[1]], y1 = Y[o[1]], x2 = X[o[2]], y2 = Y[o[2]];
  const int64_t minx = std::min({x0, x1, x2}), maxx = std::max({x0, x1, x2});
  const int64_t miny = std::min({y0, y1, y2}), maxy = std::max({y0, y1, y2});
  t->ix0 = int(std::max<int64_t>(firstSample(minx), 0));
  t->ix1 = int(std::min<int64_t>(lastSample(maxx), columns - 1));
  t->iy0 = int(std::max<int64_t>(firstSample(miny), row0));
  t->iy1 = int(std::min<int64_t>(lastSample(maxy), row1 - 1));
  if (t->ix0 > t->ix1 || t->iy0 > t->iy1) return false;

  // Edge k is opposite corner k: E_k(p) = (b - a) x (p - a) for the edge a -> b.
  const int64_t ax[3] = {x1, x2, x0}, ay[3] = {y1, y2, y0};
  const int64_t bx[3] = {x2, x0, x1}, by[3] = {y2, y0, y1};
  const int64_t px0 = int64_t(t->ix0) * kSubpixel + kHalfSample;
  const int64_t py0 = int64_t(t->iy0) * kSubpixel + kHalfSample;
  for (int k = 0; k < 3; ++k) {
    const int64_t dx = bx[k] - ax[k], dy = by[k] - ay[k];
    // Top-left rule: an edge owns the samples exactly on it only for one of its two
    // directions, so a shared edge is covered exactly once.
    const bool owns = dy > 0 || (dy == 0 && dx < 0);
    t->edge0[k] = dx * (py0 - ay[k]) - dy * (px0 - ax[k]) - (owns ? 0 : 1);
    t->step_x[k] = -dy * kSubpixel;
    t->step_y[k] = dx * kSubpixel;
  }
  return true;
}

}  // namespace ph
