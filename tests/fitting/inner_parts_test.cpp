#include "fitting/inner_parts.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/mesh.h"
#include "fitting/fit.h"
#include "head/template_head.h"

namespace ph {
namespace {

// An n x n grid of quads in the plane z = `z` over [-1, 1]^2 (scaled by `half`), faces wound to
// face +z; vertex indices start at `first`.
void addGrid(int n, float half, float z, int first, std::vector<Vec3f>* pos,
             std::vector<Vec3i>* tris) {
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      pos->emplace_back(half * (2.0f * float(i) / float(n) - 1),
                        half * (2.0f * float(j) / float(n) - 1), z);
  const auto id = [&](int i, int j) { return first + j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      tris->push_back(Vec3i(id(i, j), id(i + 1, j), id(i + 1, j + 1)));
      tris->push_back(Vec3i(id(i, j), id(i + 1, j + 1), id(i, j + 1)));
    }
}

// Signed depth of p behind the surface of `faces` (> 0: behind), at the nearest face.
float depthBehind(const Vec3f& p, const std::vector<Vec3f>& pos, const std::vector<Vec3i>& tris,
                  const std::vector<int>& faces) {
  float best = INFINITY, depth = 0;
  for (int f : faces) {
    const Vec3i& t = tris[size_t(f)];
    const Vec3f &a = pos[size_t(t[0])], &b = pos[size_t(t[1])], &c = pos[size_t(t[2])];
    const Vec3f q = closestPointOnTriangle(p, a, b, c);
    if ((p - q).norm() < best) {
      best = (p - q).norm();
      depth = -(b - a).cross(c - a).normalized().dot(p - q);
    }
  }
  return depth;
}

// A skin sheet with an inner sheet 4 mm behind it; a dent sinks the skin's centre 7 mm, through
// the inner sheet. Afterwards every inner vertex lies at least the margin behind the skin, the
// skin has not moved, and inner vertices far from the dent stay where they were.
TEST(KeepInnerPartsInside, PushesWhatTheSkinPassedBackBehindIt) {
  std::vector<Vec3f> pos;
  std::vector<Vec3i> tris;
  const int n = 20;
  addGrid(n, 0.05f, 0.0f, 0, &pos, &tris);
  const int skin_vertices = int(pos.size());
  const int skin_faces = int(tris.size());
  addGrid(n, 0.03f, -0.004f, skin_vertices, &pos, &tris);
  const std::vector<Vec3f> undented = pos;
  for (int v = 0; v < skin_vertices; ++v) {
    const float r2 = pos[size_t(v)].head<2>().squaredNorm();
    pos[size_t(v)].z() -= 0.007f * std::exp(-r2 / (2 * 0.01f * 0.01f));
  }
  std::vector<int> inner, outer;
  for (int v = skin_vertices; v < int(pos.size()); ++v) inner.push_back(v);
  for (int f = 0; f < skin_faces; ++f) outer.push_back(f);
  const std::vector<float> rest_depth = depthsBehindSurface(tris, inner, outer, undented);
  for (float d : rest_depth) EXPECT_NEAR(d, 0.004f, 1e-6f);
  const std::vector<Vec3f> before = pos;
  int outside_before = 0;
  for (int v : inner) outside_before += depthBehind(pos[size_t(v)], pos, tris, outer) < 0;
  ASSERT_GT(outside_before, 5) << "the dent must pass through the inner sheet";

  InnerPartOptions o;
  const int moved = keepInnerPartsInside(tris, inner, rest_depth, outer, o, &pos);
  EXPECT_GE(moved, outside_before);
  for (int v = 0; v < skin_vertices; ++v) EXPECT_EQ(pos[size_t(v)], before[size_t(v)]);
  for (int v : inner) {
    EXPECT_GE(depthBehind(pos[size_t(v)], pos, tris, outer), o.margin - 1e-5f) << v;
    if (before[size_t(v)].head<2>().norm() > 0.028f)  // the dent is 0.3 mm deep there
      EXPECT_EQ(pos[size_t(v)], before[size_t(v)]) << v;
  }
  // Nothing to do the second time.
  EXPECT_EQ(keepInnerPartsInside(tris, inner, rest_depth, outer, o, &pos), 0);
}

// The step leaves the template's rest shape alone, even where its mouth cavity lies within the
// margin of the skin or in front of the lips' inner faces (the opening).
// (Skipped when the derived template is not installed.)
TEST(KeepInnerPartsInside, TemplateRestShapeIsUntouched) {
  auto head = loadTemplateHead();
  if (!head) GTEST_SKIP() << "template head not installed: " << head.error().toString();
  const FitTemplate t = makeFitTemplate(*head);
  ASSERT_GT(t.inner.size(), 100u);
  ASSERT_FALSE(t.outer_faces.empty());
  const auto rest = t.mesh.positions();
  std::vector<Vec3f> x(rest.begin(), rest.end());
  const InnerPartOptions o;
  ASSERT_EQ(t.inner_rest_depth.size(), t.inner.size());
  EXPECT_EQ(
      keepInnerPartsInside(t.mesh.triangles(), t.inner, t.inner_rest_depth, t.outer_faces, o, &x),
      0);
}

}  // namespace
}  // namespace ph
