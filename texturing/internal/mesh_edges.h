#pragma once
// Edge adjacency of a triangle mesh and corner lookups, shared by the atlas (UV islands) and
// the texture builder (partition smoothing, UV seam links). Internal to photohead_texturing.

#include <map>
#include <span>
#include <utility>
#include <vector>

#include "core/types.h"

namespace ph::internal {

// Corner UVs closer than this (in [0,1] units) are one point: the edge is no UV seam.
constexpr float kSameUv = 1e-6f;

// Undirected edge (smaller vertex first) -> the faces that use it, in face order.
using EdgeFaces = std::map<std::pair<int, int>, std::vector<int>>;

inline EdgeFaces edgeFaces(std::span<const Vec3i> tris) {
  EdgeFaces edges;
  for (int f = 0; f < int(tris.size()); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = tris[f][k], c = tris[f][(k + 1) % 3];
      edges[{std::min(a, c), std::max(a, c)}].push_back(f);
    }
  return edges;
}

// The UV (corner_uvs: #F*3) of face f at its vertex v; `missing` when f does not use v.
inline Vec2f cornerUv(std::span<const Vec3i> tris, std::span<const Vec2f> corner_uvs, int f, int v,
                      const Vec2f& missing) {
  for (int k = 0; k < 3; ++k)
    if (tris[f][k] == v) return corner_uvs[3 * f + k];
  return missing;
}

}  // namespace ph::internal
