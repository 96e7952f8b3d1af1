#include "fitting/inner_parts.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <limits>

#include "core/mesh.h"

namespace ph {

namespace {

// Nearest-face queries against the outer surface: the faces around the few outer vertices
// nearest to the query point (on a smooth, evenly meshed skin the nearest face is among them).
class OuterSurface {
 public:
  OuterSurface(std::span<const Vec3i> tris, std::span<const int> outer_faces,
               std::span<const Vec3f> pos)
      : tris_(tris), pos_(pos) {
    std::vector<int> slot(pos.size(), -1);
    for (int f : outer_faces)
      for (int k = 0; k < 3; ++k) {
        const int v = tris[size_t(f)][k];
        if (slot[size_t(v)] < 0) {
          slot[size_t(v)] = int(vertices_.size());
          vertices_.push_back(v);
          faces_of_.emplace_back();
        }
        faces_of_[size_t(slot[size_t(v)])].push_back(f);
      }
  }

  // Depth of p behind the nearest face (> 0: behind) and that face's unit normal.
  std::pair<float, Vec3f> depth(const Vec3f& p) const {
    constexpr int kNearest = 4;
    std::array<std::pair<float, int>, kNearest> best;
    best.fill({std::numeric_limits<float>::infinity(), -1});
    for (size_t i = 0; i < vertices_.size(); ++i) {
      const float d = (pos_[size_t(vertices_[i])] - p).squaredNorm();
      if (d >= best.back().first) continue;
      best.back() = {d, int(i)};
      std::sort(best.begin(), best.end());
    }
    float nearest = std::numeric_limits<float>::infinity();
    std::pair<float, Vec3f> out(0.0f, Vec3f::UnitZ());
    for (const auto& [d, i] : best) {
      if (i < 0) continue;
      for (int f : faces_of_[size_t(i)]) {
        const Vec3i& t = tris_[size_t(f)];
        const Vec3f &a = pos_[size_t(t[0])], &b = pos_[size_t(t[1])], &c = pos_[size_t(t[2])];
        Vec3f n = (b - a).cross(c - a);
        if (!(n.norm() > 0)) continue;
        n.normalize();
        const Vec3f q = closestPointOnTriangle(p, a, b, c);
        const float e = (p - q).squaredNorm();
        if (e < nearest) nearest = e, out = {-n.dot(p - q), n};
      }
    }
    return out;
  }

 private:
  std::span<const Vec3i> tris_;
  std::span<const Vec3f> pos_;
  std::vector<int> vertices_;               // outer vertices
  std::vector<std::vector<int>> faces_of_;  // per outer vertex, its outer faces
};

}  // namespace

std::vector<float> depthsBehindSurface(std::span<const Vec3i> tris, std::span<const int> inner,
                                       std::span<const int> outer_faces,
                                       std::span<const Vec3f> pos) {
  std::vector<float> depth(inner.size(), 0.0f);
  if (outer_faces.empty()) return depth;
  const OuterSurface outer(tris, outer_faces, pos);
  for (size_t i = 0; i < inner.size(); ++i) depth[i] = outer.depth(pos[size_t(inner[i])]).first;
  return depth;
}

int keepInnerPartsInside(std::span<const Vec3i> tris, std::span<const int> inner,
                         std::span<const float> rest_depth, std::span<const int> outer_faces,
                         const InnerPartOptions& options, std::vector<Vec3f>* x) {
  assert(x != nullptr && rest_depth.size() == inner.size());
  assert(options.margin >= 0 && options.falloff_rings >= 0);
  if (inner.empty() || outer_faces.empty()) return 0;
  std::vector<Vec3f>& pos = *x;
  const OuterSurface outer(tris, outer_faces, pos);

  // The push each inner vertex needs, along the nearest face's normal.
  std::vector<Vec3f> push(inner.size(), Vec3f::Zero());
  int moved = 0;
  for (size_t i = 0; i < inner.size(); ++i) {
    const float required = std::min(options.margin, rest_depth[i]);
    if (!(required > 0)) continue;
    const auto [depth, normal] = outer.depth(pos[size_t(inner[i])]);
    // Half the required depth triggers the push, so that a vertex just put back stays put.
    if (depth < 0.5f * required) {
      push[i] = (required - depth) * -normal;
      ++moved;
    }
  }
  if (moved == 0) return 0;

  // Falloff over the inner part's own edges, so that the pushed patch does not crease.
  std::vector<int> slot(pos.size(), -1);
  for (size_t i = 0; i < inner.size(); ++i) slot[size_t(inner[i])] = int(i);
  std::vector<std::vector<int>> ring(inner.size());
  for (const Vec3i& t : tris)
    for (int k = 0; k < 3; ++k) {
      const int a = slot[size_t(t[k])], b = slot[size_t(t[(k + 1) % 3])];
      if (a >= 0 && b >= 0) ring[size_t(a)].push_back(b), ring[size_t(b)].push_back(a);
    }
  for (int r = 0; r < options.falloff_rings; ++r) {
    std::vector<Vec3f> next = push;
    for (size_t i = 0; i < inner.size(); ++i)
      for (int j : ring[i]) {
        const Vec3f half = 0.5f * push[size_t(j)];
        if (half.squaredNorm() > next[i].squaredNorm()) next[i] = half;
      }
    push = std::move(next);
  }
  for (size_t i = 0; i < inner.size(); ++i) pos[size_t(inner[i])] += push[i];
  return moved;
}

}  // namespace ph
