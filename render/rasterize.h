#pragma once
// Scan conversion of one 2D triangle over a grid of pixel (or sample) centres: the one copy of
// the triangle rasteriser, used by the renderer, the fit's silhouettes, tests and benchmarks.
// Pixel (x, y) has its centre at (x + 0.5, y + 0.5). Two coverage rules:
//  - closed (float): `forEachPixelInTriangle`, `fillTriangles`. A centre inside the triangle or
//    on one of its edges is covered, by the signs of three float edge functions. Both triangles
//    of a shared edge cover the centres on it, so a union mask has no cracks, but per-triangle
//    counts double-count edge pixels. For masks only.
//  - exact (fixed point, top-left): `setupExactTriangle`, `forEachExactSample`. Corners are
//    snapped to 1/256 of a sample so edge functions are exact integers, and a centre on an
//    edge belongs to one side only (top-left rule): every sample of a closed mesh is covered by
//    exactly one triangle of each surface layer. What renderMesh uses.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>

#include "core/types.h"

namespace ph {

// ---- closed rule ------------------------------------------------------------------------

// Calls visit(x, y) for every pixel of [0, width) x [0, height) whose centre lies inside the
// triangle (a, b, c) or on its edges; either winding. A zero-area triangle covers nothing.
template <typename Visit>
void forEachPixelInTriangle(const Vec2f& a, const Vec2f& b, const Vec2f& c, int width, int height,
                            Visit&& visit) {
  const float area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  if (area == 0.0f) return;
  const float s = area > 0 ? 1.0f : -1.0f;
  // Only centres within the triangle's box can be covered: a triangle smaller than a pixel
  // (the fit's silhouette raster) then tests one centre or none instead of four.
  const int x0 = std::max(0, int(std::ceil(std::min({a.x(), b.x(), c.x()}) - 0.5f)));
  const int x1 = std::min(width - 1, int(std::floor(std::max({a.x(), b.x(), c.x()}) - 0.5f)));
  const int y0 = std::max(0, int(std::ceil(std::min({a.y(), b.y(), c.y()}) - 0.5f)));
  const int y1 = std::min(height - 1, int(std::floor(std::max({a.y(), b.y(), c.y()}) - 0.5f)));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const Vec2f p(x + 0.5f, y + 0.5f);
      const float w0 = s * ((b - p).x() * (c - p).y() - (b - p).y() * (c - p).x());
      const float w1 = s * ((c - p).x() * (a - p).y() - (c - p).y() * (a - p).x());
      const float w2 = s * ((a - p).x() * (b - p).y() - (a - p).y() * (b - p).x());
      if (w0 >= 0 && w1 >= 0 && w2 >= 0) visit(x, y);
    }
  }
}

// Sets every pixel of `mask` covered (closed rule) by one of `triangles` over `points` (pixel
// positions) to `value`; other pixels keep theirs.
void fillTriangles(std::span<const Vec2f> points, std::span<const Vec3i> triangles, uint8_t value,
                   Raster<uint8_t>* mask);

// ---- exact rule -------------------------------------------------------------------------

// Corner coordinates are in units of 1/kSubpixel sample: snapToSubpixel(pixels * samples).
constexpr int kSubpixelBits = 8;
constexpr int64_t kSubpixel = int64_t(1) << kSubpixelBits;
// Snapped coordinates beyond this many samples could overflow the 64-bit edge products.
constexpr float kMaxSnappedSamples = float(1 << 22);

inline int64_t snapToSubpixel(double samples) { return std::llround(samples * double(kSubpixel)); }

// A snapped triangle ready for scanning: corners reordered so the inside has non-negative edge
// functions, its bounding box of samples clipped to the grid, and the edge functions at the
// box's first sample.
struct ExactTriangle {
  int order[3] = {0, 1, 2};                  // corner k of the scan is input corner order[k]
  int64_t area = 0;                          // twice the area, 1/kSubpixel^2 samples, > 0
  int ix0 = 0, ix1 = -1, iy0 = 0, iy1 = -1;  // inclusive sample box
  int64_t edge0[3] = {0, 0, 0};              // edge k (opposite corner k) at (ix0, iy0)
  int64_t step_x[3] = {0, 0, 0}, step_y[3] = {0, 0, 0};
};

// False when the triangle has zero area or covers no sample of columns [0, columns) and rows
// [row0, row1). x, y: snapped corners.
bool setupExactTriangle(const int64_t x[3], const int64_t y[3], int columns, int row0, int row1,
                        ExactTriangle* t);

// Calls visit(ix, iy, e0, e1, e2) for every sample of the box that the triangle covers (exact
// rule); e_k >= 0 is edge k's function there, e_k / area the barycentric weight of corner
// order[k] (exact to within 1 in 2^40 for edges that do not own their samples).
template <typename Visit>
void forEachExactSample(const ExactTriangle& t, Visit&& visit) {
  int64_t row_e[3] = {t.edge0[0], t.edge0[1], t.edge0[2]};
  for (int iy = t.iy0; iy <= t.iy1; ++iy) {
    int64_t e0 = row_e[0], e1 = row_e[1], e2 = row_e[2];
    for (int ix = t.ix0; ix <= t.ix1; ++ix) {
      if ((e0 | e1 | e2) >= 0) visit(ix, iy, e0, e1, e2);
      e0 += t.step_x[0];
      e1 += t.step_x[1];
      e2 += t.step_x[2];
    }
    row_e[0] += t.step_y[0];
    row_e[1] += t.step_y[1];
    row_e[2] += t.step_y[2];
  }
}

}  // namespace ph
