#include "core/camera.h"

#include <gtest/gtest.h>

namespace ph {
namespace {

TEST(Camera, FrontViewMapsXRightAndYUp) {
  const Camera cam = Camera::orbitOrthographic(0, 0, Vec3f::Zero(), 100.0f, 200, 200);
  const Vec3f center = cam.project(Vec3f::Zero());
  EXPECT_NEAR(center.x(), 100.0f, 1e-4f);
  EXPECT_NEAR(center.y(), 100.0f, 1e-4f);
  const Vec3f right = cam.project(Vec3f(0.1f, 0.2f, 0.0f));
  EXPECT_NEAR(right.x(), 110.0f, 1e-3f);  // +X is image right
  EXPECT_NEAR(right.y(), 80.0f, 1e-3f);   // +Y is image up
  // Points nearer the camera (+Z, the face) have smaller depth.
  EXPECT_LT(cam.project(Vec3f(0, 0, 0.1f)).z(), center.z());
}

TEST(Camera, ProfileViewSeesDepthAsImageX) {
  const Camera cam = Camera::orbitOrthographic(90, 0, Vec3f::Zero(), 100.0f, 200, 200);
  // Looking from +X, the face's +Z direction appears on the image's left.
  EXPECT_NEAR(cam.project(Vec3f(0, 0, 0.1f)).x(), 90.0f, 1e-3f);
  EXPECT_NEAR(cam.project(Vec3f(0.3f, 0, 0)).x(), 100.0f, 1e-3f);
  EXPECT_TRUE(cam.viewDirection().isApprox(Vec3f(-1, 0, 0), 1e-5f));
}

TEST(Camera, PixelRayHitsTheProjectedPoint) {
  for (Projection proj : {Projection::kOrthographic, Projection::kPinhole}) {
    const Camera cam = proj == Projection::kOrthographic
                           ? Camera::orbitOrthographic(30, 10, Vec3f(0, 1.6f, 0), 500, 640, 480)
                           : Camera::orbitPinhole(30, 10, Vec3f(0, 1.6f, 0), 1.0f, 800, 640, 480);
    const Vec3f world(0.05f, 1.62f, 0.08f);
    const Vec3f px = cam.project(world);
    Vec3f origin, dir;
    cam.pixelRay(px.head<2>(), &origin, &dir);
    const Vec3f to = world - origin;
    const Vec3f off = to - dir * to.dot(dir);  // distance of the point from the ray
    EXPECT_LT(off.norm(), 1e-4f);
  }
}

TEST(Camera, FocalFrom35mm) {
  // A 36x24 mm frame at 36x24 pixels: 1 px per mm.
  EXPECT_NEAR(Camera::focalPixelsFrom35mm(50.0f, 36, 24), 50.0f, 1e-3f);
}

}  // namespace
}  // namespace ph
