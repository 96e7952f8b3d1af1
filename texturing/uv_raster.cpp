#include "texturing/uv_raster.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace ph {
namespace {

// Barycentric coordinates of p in triangle (a, b, c); false when the triangle is degenerate.
bool barycentricOf(const Vec2f& a, const Vec2f& b, const Vec2f& c, const Vec2f& p, Vec3f* w) {
  const float d = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
  if (std::abs(d) < 1e-12f) return false;
  const float w1 = ((p.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (p.y() - a.y())) / d;
  const float w2 = ((b.x() - a.x()) * (p.y() - a.y()) - (p.x() - a.x()) * (b.y() - a.y())) / d;
  *w = Vec3f(1.0f - w1 - w2, w1, w2);
  return true;
}

// Nearest point of the triangle in barycentric terms: clamp and renormalise. Exact inside, a
// good approximation a few texels outside, which is all the gutter needs.
Vec3f clampBarycentric(Vec3f w) {
  w = w.cwiseMax(0.0f);
  const float s = w.sum();
  return s > 0 ? Vec3f(w / s) : Vec3f(1.0f / 3, 1.0f / 3, 1.0f / 3);
}

}  // namespace

Vec3f TexelMap::barycentric(int x, int y) const {
  const int f = face.at(x, y);
  if (f < 0) return Vec3f(1.0f / 3, 1.0f / 3, 1.0f / 3);
  Vec3f w;
  if (!barycentricOf(corner_texels[size_t(3 * f)], corner_texels[size_t(3 * f + 1)],
                     corner_texels[size_t(3 * f + 2)], Vec2f(x + 0.5f, y + 0.5f), &w))
    return Vec3f(1.0f / 3, 1.0f / 3, 1.0f / 3);
  return clampBarycentric(w);
}

TexelMap rasterizeUv(std::span<const Vec2f> corner_uvs, int width, int height, int dilate_px) {
  TexelMap map;
  map.width = width;
  map.height = height;
  map.face = Raster<int32_t>(width, height, -1);
  map.inside = Raster<uint8_t>(width, height, 0);
  const int num_faces = int(corner_uvs.size() / 3);
  std::vector<Vec2f>& texel_pos = map.corner_texels;
  texel_pos.resize(corner_uvs.size());
  for (size_t i = 0; i < corner_uvs.size(); ++i)
    texel_pos[i] = uvToTexel(corner_uvs[i], width, height);

  for (int f = 0; f < num_faces; ++f) {
    const Vec2f& a = texel_pos[3 * f];
    const Vec2f& b = texel_pos[3 * f + 1];
    const Vec2f& c = texel_pos[3 * f + 2];
    const float d = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (std::abs(d) < 1e-12f) continue;
    const int x0 = std::max(0, int(std::floor(std::min({a.x(), b.x(), c.x()}) - 0.5f)));
    const int x1 = std::min(width - 1, int(std::ceil(std::max({a.x(), b.x(), c.x()}) - 0.5f)));
    const int y0 = std::max(0, int(std::floor(std::min({a.y(), b.y(), c.y()}) - 0.5f)));
    const int y1 = std::min(height - 1, int(std::ceil(std::max({a.y(), b.y(), c.y()}) - 0.5f)));
    // w1, w2 are affine in the texel centre: step them instead of solving per texel.
    const float inv = 1.0f / d;
    const float w1_dx = (c.y() - a.y()) * inv, w1_dy = -(c.x() - a.x()) * inv;
    const float w2_dx = -(b.y() - a.y()) * inv, w2_dy = (b.x() - a.x()) * inv;
    for (int y = y0; y <= y1; ++y) {
      const float px = x0 + 0.5f - a.x(), py = y + 0.5f - a.y();
      float w1 = px * w1_dx + py * w1_dy;
      float w2 = px * w2_dx + py * w2_dy;
      int32_t* face_row = &map.face.at(0, y);
      uint8_t* inside_row = &map.inside.at(0, y);
      for (int x = x0; x <= x1; ++x, w1 += w1_dx, w2 += w2_dx) {
        // A small negative tolerance closes hairline cracks between neighbouring triangles.
        if (w1 < -1e-5f || w2 < -1e-5f || 1.0f - w1 - w2 < -1e-5f) continue;
        face_row[x] = f;
        inside_row[x] = 1;
      }
    }
  }

  // Gutter: breadth-first rings; each new texel extrapolates from a covered neighbour's triangle.
  // The first ring grows from covered texels on an island's border only.
  std::vector<int32_t> frontier;
  const auto uncovered = [&](int x, int y) {
    return map.face.contains(x, y) && map.face.at(x, y) < 0;
  };
  for (int y = 0; y < height && dilate_px > 0; ++y)
    for (int x = 0; x < width; ++x)
      if (map.face.at(x, y) >= 0 && (uncovered(x - 1, y) || uncovered(x + 1, y) ||
                                     uncovered(x, y - 1) || uncovered(x, y + 1)))
        frontier.push_back(y * width + x);
  std::vector<int32_t> next;
  for (int ring = 0; ring < dilate_px; ++ring) {
    next.clear();
    for (int c : frontier) {
      const int x = c % width, y = c / width;
      const int f = map.face.data[c];
      const int nb[4][2] = {{x - 1, y}, {x + 1, y}, {x, y - 1}, {x, y + 1}};
      for (const auto& n : nb) {
        if (!map.face.contains(n[0], n[1]) || map.face.at(n[0], n[1]) >= 0) continue;
        map.face.at(n[0], n[1]) = f;
        next.push_back(n[1] * width + n[0]);
      }
    }
    frontier.swap(next);
  }
  return map;
}

}  // namespace ph
