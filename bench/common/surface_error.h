#pragma once
// bench helpers shared by the ICT-FaceKit accuracy benches (e2e, realistic): the similarity
// alignment of a head onto the truth on the iBUG points 17..67, a brute-force closest-point
// query on a triangle set (bounding-box pruned, exact), and percentiles.
#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "core/mesh.h"

namespace ph::bench {

// Triangles with their bounding boxes, for exact point-to-surface distances.
class TriangleSet {
 public:
  void add(const Vec3f& a, const Vec3f& b, const Vec3f& c) {
    tris_.push_back({a, b, c, a.cwiseMin(b).cwiseMin(c), a.cwiseMax(b).cwiseMax(c)});
  }
  // Squared distance from p to the nearest triangle (1e9 when empty).
  float distance2(const Vec3f& p) const {
    float best = 1e9f;
    for (const Tri& t : tris_) {
      const Vec3f q = p.cwiseMax(t.lo).cwiseMin(t.hi);
      if ((q - p).squaredNorm() >= best) continue;
      best = std::min(best, (p - closestPointOnTriangle(p, t.a, t.b, t.c)).squaredNorm());
    }
    return best;
  }
  // The nearest surface point to p (p itself when empty).
  Vec3f closest(const Vec3f& p) const {
    float best = 1e9f;
    Vec3f at = p;
    for (const Tri& t : tris_) {
      const Vec3f b = p.cwiseMax(t.lo).cwiseMin(t.hi);
      if ((b - p).squaredNorm() >= best) continue;
      const Vec3f c = closestPointOnTriangle(p, t.a, t.b, t.c);
      if ((c - p).squaredNorm() < best) best = (c - p).squaredNorm(), at = c;
    }
    return at;
  }
  bool empty() const { return tris_.empty(); }

 private:
  struct Tri {
    Vec3f a, b, c, lo, hi;
  };
  std::vector<Tri> tris_;
};

// The similarity (Umeyama, with scale) taking `src` onto `dst`, point for point.
inline Eigen::Matrix4f similarity(std::span<const Vec3f> src, std::span<const Vec3f> dst) {
  Eigen::Matrix3Xf s(3, long(src.size())), d(3, long(dst.size()));
  for (size_t i = 0; i < src.size(); ++i) {
    s.col(long(i)) = src[i];
    d.col(long(i)) = dst[i];
  }
  return Eigen::umeyama(s, d, true);
}

inline Vec3f apply(const Eigen::Matrix4f& T, const Vec3f& p) {
  return T.block<3, 3>(0, 0) * p + T.block<3, 1>(0, 3);
}

inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return -1;
  const size_t k = std::min(v.size() - 1, size_t(q * double(v.size())));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}
inline double median(std::vector<double> v) { return percentile(std::move(v), 0.5); }

}  // namespace ph::bench
