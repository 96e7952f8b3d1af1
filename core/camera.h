#pragma once
// Cameras for photos and renders. Camera space: x right, y down, z along the viewing
// direction (OpenCV's convention). World space: metres, +Y up, the face looks along +Z.

#include "core/types.h"

namespace ph {

enum class Projection { kOrthographic, kPinhole };

struct Camera {
  Projection projection = Projection::kOrthographic;
  Mat3f rotation = Mat3f::Identity();  // world -> camera
  Vec3f translation = Vec3f::Zero();   // camera = rotation * world + translation
  // Orthographic: pixels per world unit. Pinhole: focal length in pixels.
  float fx = 1.0f;
  float fy = 1.0f;
  float cx = 0.0f;  // principal point, pixels
  float cy = 0.0f;
  int width = 0;
  int height = 0;

  Vec3f toCamera(const Vec3f& world) const { return rotation * world + translation; }
  // Pixel coordinates (x, y) and camera-space depth z.
  Vec3f project(const Vec3f& world) const;
  // World-space ray through a pixel: origin and unit direction.
  void pixelRay(const Vec2f& pixel, Vec3f* origin, Vec3f* direction) const;
  Vec3f viewDirection() const { return rotation.row(2).transpose(); }  // world, unit
  Vec3f position() const { return -rotation.transpose() * translation; }

  // A camera orbiting `target` about the world Y axis. yaw 0 looks at the face from +Z;
  // yaw +90 looks from +X (the person's left side). pitch > 0 looks from above.
  static Camera orbitOrthographic(float yaw_deg, float pitch_deg, const Vec3f& target,
                                  float pixels_per_unit, int width, int height);
  static Camera orbitPinhole(float yaw_deg, float pitch_deg, const Vec3f& target, float distance,
                             float focal_px, int width, int height);
  // Focal length in pixels from a 35 mm-equivalent focal length and the image size.
  static float focalPixelsFrom35mm(float focal_35mm, int width, int height);
};

}  // namespace ph
