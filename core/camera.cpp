#include "core/camera.h"

#include <cmath>
#include <numbers>

namespace ph {

Vec3f Camera::project(const Vec3f& world) const {
  const Vec3f c = toCamera(world);
  if (projection == Projection::kOrthographic) return {fx * c.x() + cx, fy * c.y() + cy, c.z()};
  return {fx * c.x() / c.z() + cx, fy * c.y() / c.z() + cy, c.z()};
}

void Camera::pixelRay(const Vec2f& pixel, Vec3f* origin, Vec3f* direction) const {
  const Mat3f rt = rotation.transpose();
  const Vec3f center = position();
  if (projection == Projection::kOrthographic) {
    const Vec3f offset((pixel.x() - cx) / fx, (pixel.y() - cy) / fy, 0.0f);
    *origin = center + rt * offset;
    *direction = viewDirection();
  } else {
    *origin = center;
    *direction = (rt * Vec3f((pixel.x() - cx) / fx, (pixel.y() - cy) / fy, 1.0f)).normalized();
  }
}

namespace {

// Rows: camera right, down and forward in world coordinates.
Mat3f orbitRotation(float yaw_deg, float pitch_deg) {
  const float yaw = yaw_deg * std::numbers::pi_v<float> / 180.0f;
  const float pitch = pitch_deg * std::numbers::pi_v<float> / 180.0f;
  // Direction from the target to the camera.
  const Vec3f back(std::sin(yaw) * std::cos(pitch), std::sin(pitch),
                   std::cos(yaw) * std::cos(pitch));
  const Vec3f forward = -back;
  Vec3f right = forward.cross(Vec3f::UnitY());
  right.normalize();
  const Vec3f down = forward.cross(right);
  Mat3f r;
  r.row(0) = right.transpose();
  r.row(1) = down.transpose();
  r.row(2) = forward.transpose();
  return r;
}

}  // namespace

Camera Camera::orbitOrthographic(float yaw_deg, float pitch_deg, const Vec3f& target,
                                 float pixels_per_unit, int width, int height) {
  Camera cam;
  cam.projection = Projection::kOrthographic;
  cam.rotation = orbitRotation(yaw_deg, pitch_deg);
  // Depth 10 units in front of the target keeps every head vertex at positive depth.
  cam.translation = -cam.rotation * target + Vec3f(0, 0, 10.0f);
  cam.fx = cam.fy = pixels_per_unit;
  cam.cx = width * 0.5f;
  cam.cy = height * 0.5f;
  cam.width = width;
  cam.height = height;
  return cam;
}

Camera Camera::orbitPinhole(float yaw_deg, float pitch_deg, const Vec3f& target, float distance,
                            float focal_px, int width, int height) {
  Camera cam;
  cam.projection = Projection::kPinhole;
  cam.rotation = orbitRotation(yaw_deg, pitch_deg);
  cam.translation = -cam.rotation * target + Vec3f(0, 0, distance);
  cam.fx = cam.fy = focal_px;
  cam.cx = width * 0.5f;
  cam.cy = height * 0.5f;
  cam.width = width;
  cam.height = height;
  return cam;
}

float Camera::focalPixelsFrom35mm(float focal_35mm, int width, int height) {
  // 35 mm film is 36 x 24 mm; the equivalent focal length refers to the diagonal (43.27 mm).
  const float diag_px = std::hypot(float(width), float(height));
  return focal_35mm * diag_px / std::hypot(36.0f, 24.0f);
}

}  // namespace ph
