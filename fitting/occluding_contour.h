#pragma once
// Internal to photohead_fitting: the mesh's occluding contour (where its surface turns from
// facing a camera to facing away), the curve a photo's outline landmarks lie on.

#include <span>
#include <utility>
#include <vector>

#include "core/camera.h"
#include "core/types.h"

namespace ph::fitting_internal {

// A point on the contour, on the mesh edge (a, b): x = (1 - t) pos[a] + t pos[b].
struct ContourPoint {
  int a = -1, b = -1;
  float t = 0;
  Vec3f position = Vec3f::Zero();
  Vec3f normal = Vec3f::UnitZ();  // the surface normal there (unit): across the contour
  Vec2f pixel = Vec2f::Zero();    // the camera's projection of `position`
};

// The mesh's unique edges, with both vertices `eligible` (#V; empty: all), built once per
// topology.
std::vector<std::pair<int, int>> meshEdges(std::span<const Vec3i> triangles,
                                           const std::vector<char>& eligible = {});

// Where n . ray changes sign along each edge (n: the vertex normals, #V unit; ray: the camera's
// viewing ray to the vertex), linearly interpolated. Every such crossing is returned, seen or
// hidden: callers look near a known part of the head, where the nearest crossing is the visible
// one.
std::vector<ContourPoint> occludingContour(std::span<const Vec3f> positions,
                                           std::span<const Vec3f> normals,
                                           std::span<const std::pair<int, int>> edges,
                                           const Camera& camera);

// The contour point within `radius` (model units) of `near` whose projection is nearest to
// `pixel`; nullptr when none is that close.
const ContourPoint* nearestContourPoint(std::span<const ContourPoint> contour, const Vec3f& near,
                                        float radius, const Vec2f& pixel);

}  // namespace ph::fitting_internal
