// The occluding contour of a sphere, whose exact answer is known: the great circle across the
// view for an orthographic camera, the tangent cone's circle for a pinhole one.
#include "fitting/occluding_contour.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/render/test_meshes.h"

namespace ph {
namespace {

using fitting_internal::ContourPoint;
using fitting_internal::meshEdges;
using fitting_internal::nearestContourPoint;
using fitting_internal::occludingContour;

constexpr float kRadius = 0.1f;

struct Traced {
  Mesh mesh;
  std::vector<ContourPoint> contour;
};

Traced trace(const Camera& cam) {
  Traced t{testing::makeSphere(kRadius, 48, 64), {}};
  const auto edges = meshEdges(t.mesh.triangles());
  t.contour = occludingContour(t.mesh.positions(), t.mesh.vertexNormals(), edges, cam);
  return t;
}

TEST(OccludingContour, EdgesAreUniqueAndFiltered) {
  const Mesh m = testing::makeSphere(kRadius, 12, 16);
  // A closed genus-0 mesh: V - E + F = 2.
  const auto edges = meshEdges(m.triangles());
  EXPECT_EQ(long(edges.size()), long(m.numVertices()) + long(m.triangles().size()) - 2);
  std::vector<char> eligible(size_t(m.numVertices()), 1);
  eligible[0] = 0;  // the north pole: its 16 spokes go
  EXPECT_EQ(meshEdges(m.triangles(), eligible).size(), edges.size() - 16);
}

TEST(OccludingContour, OrthographicSphereGivesTheGreatCircleAcrossTheView) {
  const Camera cam = Camera::orbitOrthographic(0, 0, Vec3f::Zero(), 1000.0f, 400, 400);
  const Traced t = trace(cam);
  ASSERT_GE(t.contour.size(), 64u);
  for (const ContourPoint& c : t.contour) {
    EXPECT_NEAR(c.position.z(), 0.0f, 2e-3f);          // across the view direction (+Z)
    EXPECT_NEAR(c.position.norm(), kRadius, 1e-3f);    // on the surface
    EXPECT_NEAR(std::abs(c.normal.z()), 0.0f, 0.05f);  // the surface seen edge-on
    EXPECT_NEAR((c.pixel - Vec2f(200, 200)).norm(), 100.0f, 1.0f);  // the disc's outline
  }
}

TEST(OccludingContour, PinholeSphereGivesTheTangentConesCircle) {
  const float d = 0.5f;  // camera on +Z
  const Camera cam = Camera::orbitPinhole(0, 0, Vec3f::Zero(), d, 800.0f, 400, 400);
  const Traced t = trace(cam);
  ASSERT_GE(t.contour.size(), 64u);
  // Rays from the eye graze the sphere where (x - eye) . x = 0: the plane z = r^2 / d.
  for (const ContourPoint& c : t.contour) EXPECT_NEAR(c.position.z(), kRadius * kRadius / d, 2e-3f);
}

TEST(OccludingContour, NearestPointIsSoughtNearTheGivenPlace) {
  const Camera cam = Camera::orbitOrthographic(0, 0, Vec3f::Zero(), 1000.0f, 400, 400);
  const Traced t = trace(cam);
  // The image's +x is the sphere's +X: a pixel right of the disc finds its rightmost point.
  const ContourPoint* c =
      nearestContourPoint(t.contour, Vec3f(kRadius, 0, 0.02f), 0.03f, Vec2f(320, 200));
  ASSERT_NE(c, nullptr);
  EXPECT_NEAR(c->position.x(), kRadius, 2e-3f);
  EXPECT_NEAR(c->position.y(), 0.0f, 0.01f);
  // Searched near the left side, the same pixel finds the left side's point, not the right's.
  c = nearestContourPoint(t.contour, Vec3f(-kRadius, 0, 0), 0.03f, Vec2f(320, 200));
  ASSERT_NE(c, nullptr);
  EXPECT_LT(c->position.x(), -0.09f);
  // Nothing within the radius of the sphere's front pole.
  EXPECT_EQ(nearestContourPoint(t.contour, Vec3f(0, 0, kRadius), 0.03f, Vec2f(320, 200)), nullptr);
}

}  // namespace
}  // namespace ph
