#pragma once
// Analytic test meshes for the renderer tests and benchmark.

#include <cmath>
#include <numbers>
#include <vector>

#include "core/mesh.h"

namespace ph::testing {

// Closed UV sphere: `rings` latitude bands, `segments` longitude slices, outward-facing
// (counter-clockwise seen from outside), with corner UVs (u = longitude, v = latitude, v up).
// 2 * segments * (rings - 1) triangles.
inline Mesh makeSphere(float radius, int rings, int segments, Vec3f center = Vec3f::Zero()) {
  std::vector<Vec3f> p;
  const float pi = std::numbers::pi_v<float>;
  p.push_back(center + Vec3f(0, radius, 0));  // north pole
  for (int r = 1; r < rings; ++r) {
    const float theta = pi * r / rings;
    for (int s = 0; s < segments; ++s) {
      const float phi = 2 * pi * s / segments;
      p.push_back(center + radius * Vec3f(std::sin(theta) * std::sin(phi), std::cos(theta),
                                          std::sin(theta) * std::cos(phi)));
    }
  }
  p.push_back(center + Vec3f(0, -radius, 0));  // south pole
  const int south = int(p.size()) - 1;
  auto ring = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  std::vector<Vec3i> t;
  std::vector<Vec2f> uv;
  auto uvAt = [&](int r, int s) { return Vec2f(float(s) / segments, 1.0f - float(r) / rings); };
  for (int s = 0; s < segments; ++s) {
    t.emplace_back(0, ring(1, s), ring(1, s + 1));
    uv.insert(uv.end(), {uvAt(0, s), uvAt(1, s), uvAt(1, s + 1)});
    t.emplace_back(south, ring(rings - 1, s + 1), ring(rings - 1, s));
    uv.insert(uv.end(), {uvAt(rings, s), uvAt(rings - 1, s + 1), uvAt(rings - 1, s)});
  }
  for (int r = 1; r + 1 < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const int a = ring(r, s), b = ring(r, s + 1), c = ring(r + 1, s), d = ring(r + 1, s + 1);
      t.emplace_back(a, c, d);
      uv.insert(uv.end(), {uvAt(r, s), uvAt(r + 1, s), uvAt(r + 1, s + 1)});
      t.emplace_back(a, d, b);
      uv.insert(uv.end(), {uvAt(r, s), uvAt(r + 1, s + 1), uvAt(r, s + 1)});
    }
  return std::move(Mesh::create(std::move(p), std::move(t), std::move(uv))).value();
}

}  // namespace ph::testing
