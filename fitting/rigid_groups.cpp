#include "fitting/internal/rigid_groups.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "core/union_find.h"

namespace ph::fitting_internal {

std::vector<RigidGroup> buildRigidGroups(const std::vector<char>& rigid, std::span<const Vec3f> pos,
                                         std::span<const Vec3i> tris, int anchor_count) {
  const int nv = int(pos.size());
  UnionFind sets(nv);
  for (const Vec3i& t : tris) {
    if (!rigid[size_t(t[0])] || !rigid[size_t(t[1])] || !rigid[size_t(t[2])]) continue;
    for (int k = 1; k < 3; ++k) sets.join(t[0], t[k]);
  }
  std::map<int, int> root_to_group;
  std::vector<RigidGroup> groups;
  for (int v = 0; v < nv; ++v) {
    if (!rigid[size_t(v)]) continue;
    const int r = sets.find(v);
    auto [it, inserted] = root_to_group.emplace(r, int(groups.size()));
    if (inserted) groups.emplace_back();
    groups[size_t(it->second)].vertices.push_back(v);
  }
  for (RigidGroup& g : groups) {
    Vec3f c = Vec3f::Zero();
    for (int v : g.vertices) c += pos[size_t(v)];
    c /= float(g.vertices.size());
    std::vector<std::pair<float, int>> d;
    for (int v = 0; v < nv; ++v)
      if (!rigid[size_t(v)]) d.emplace_back((pos[size_t(v)] - c).squaredNorm(), v);
    const size_t k = std::min<size_t>(size_t(anchor_count), d.size());
    std::partial_sort(d.begin(), d.begin() + long(k), d.end());
    for (size_t i = 0; i < k; ++i) g.anchors.push_back(d[i].second);
  }
  return groups;
}

void similarity(const std::vector<Vec3f>& src, const std::vector<Vec3f>& dst, float* s, Mat3f* R,
                Vec3f* t) {
  const int n = int(src.size());
  Eigen::Matrix3Xf a(3, n), b(3, n);
  for (int i = 0; i < n; ++i) a.col(i) = src[size_t(i)], b.col(i) = dst[size_t(i)];
  const Eigen::Matrix4f T = Eigen::umeyama(a, b, true);
  *R = T.block<3, 3>(0, 0);
  *s = std::cbrt(R->determinant());
  *R /= *s;
  *t = T.block<3, 1>(0, 3);
}

void placeRigid(const std::vector<RigidGroup>& groups, std::span<const Vec3f> rest,
                std::vector<Vec3f>& current, int min_anchors) {
  for (const RigidGroup& g : groups) {
    if (int(g.anchors.size()) < min_anchors) continue;
    std::vector<Vec3f> a, b;
    for (int v : g.anchors) a.push_back(rest[size_t(v)]), b.push_back(current[size_t(v)]);
    float s;
    Mat3f R;
    Vec3f t;
    similarity(a, b, &s, &R, &t);
    for (int v : g.vertices) current[size_t(v)] = s * (R * rest[size_t(v)]) + t;
  }
}

DeformableSplit splitDeformable(const std::vector<char>& rigid, std::span<const Vec3i> tris,
                                std::span<const int> handle_vertices) {
  const int nv = int(rigid.size());
  UnionFind sets(nv);
  for (const Vec3i& t : tris) {
    if (rigid[size_t(t[0])] || rigid[size_t(t[1])] || rigid[size_t(t[2])]) continue;
    for (int k = 1; k < 3; ++k) sets.join(t[0], t[k]);
  }
  std::set<int> handled;
  for (int h : handle_vertices) handled.insert(sets.find(h));
  DeformableSplit split;
  split.follow = rigid;
  for (int v = 0; v < nv; ++v) {
    if (rigid[size_t(v)]) continue;
    if (handled.count(sets.find(v)))
      split.roi.push_back(v);
    else
      split.follow[size_t(v)] = 1;
  }
  return split;
}

}  // namespace ph::fitting_internal
