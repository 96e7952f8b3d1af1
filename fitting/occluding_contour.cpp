#include "fitting/occluding_contour.h"

#include <algorithm>
#include <limits>

namespace ph::fitting_internal {

std::vector<std::pair<int, int>> meshEdges(std::span<const Vec3i> triangles,
                                           const std::vector<char>& eligible) {
  std::vector<std::pair<int, int>> edges;
  edges.reserve(triangles.size() * 3);
  const auto ok = [&](int v) { return eligible.empty() || eligible[size_t(v)] != 0; };
  for (const Vec3i& t : triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      if (ok(a) && ok(b)) edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

std::vector<ContourPoint> occludingContour(std::span<const Vec3f> positions,
                                           std::span<const Vec3f> normals,
                                           std::span<const std::pair<int, int>> edges,
                                           const Camera& camera) {
  const bool ortho = camera.projection == Projection::kOrthographic;
  const Vec3f view = camera.viewDirection(), eye = camera.position();
  // n . ray once per vertex: every vertex is on several edges.
  std::vector<float> facing(positions.size());
  for (size_t v = 0; v < positions.size(); ++v)
    facing[v] = normals[v].dot(ortho ? view : Vec3f((positions[v] - eye).normalized()));
  std::vector<ContourPoint> out;
  for (const auto& [a, b] : edges) {
    const float sa = facing[size_t(a)], sb = facing[size_t(b)];
    if (!(sa * sb < 0)) continue;
    ContourPoint c;
    c.a = a, c.b = b;
    c.t = sa / (sa - sb);
    c.position = (1 - c.t) * positions[size_t(a)] + c.t * positions[size_t(b)];
    const Vec3f n = (1 - c.t) * normals[size_t(a)] + c.t * normals[size_t(b)];
    c.normal = n.norm() > 1e-12f ? Vec3f(n.normalized()) : normals[size_t(a)];
    c.pixel = camera.project(c.position).head<2>();
    out.push_back(c);
  }
  return out;
}

const ContourPoint* nearestContourPoint(std::span<const ContourPoint> contour, const Vec3f& near,
                                        float radius, const Vec2f& pixel) {
  const ContourPoint* best = nullptr;
  float best_d = std::numeric_limits<float>::max();
  for (const ContourPoint& c : contour) {
    if ((c.position - near).squaredNorm() > radius * radius) continue;
    const float d = (c.pixel - pixel).squaredNorm();
    if (d < best_d) best_d = d, best = &c;
  }
  return best;
}

}  // namespace ph::fitting_internal
