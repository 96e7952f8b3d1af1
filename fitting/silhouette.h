#pragma once
// Internal to photohead_fitting: silhouette contours of photos and of the mesh being fitted.

#include <memory>
#include <span>
#include <vector>

#include "core/camera.h"
#include "core/types.h"
#include "fitting/fit.h"

namespace ph::fitting_internal {

// Boundary pixels of a mask, with a nearest-boundary-point lookup for every pixel.
struct ContourTarget {
  int width = 0;
  int height = 0;
  std::vector<Vec2f> points;     // boundary points, pixels, on the inside/outside edge
  std::vector<int32_t> nearest;  // width*height: index into points of the nearest boundary point
  // Per point: 1 on the head's own outline (skin inside), 0 on hair or clothing. Empty: all own.
  std::vector<uint8_t> own;
  std::vector<uint8_t> inside;  // width*height, 1 inside the mask (only with `own`)
  bool empty() const { return points.empty(); }
  // Nearest boundary point to a pixel position; nullptr outside the image or without contour.
  const Vec2f* nearestTo(const Vec2f& pixel) const;
  // The silhouette term's target for a head point projected at `pixel`: the nearest boundary
  // point, except for a point inside the mask whose nearest boundary is not the head's own
  // (the skull under hair is somewhere inside the hair's outline): nullptr then.
  const Vec2f* targetFor(const Vec2f& pixel) const;
};
// `skin` (optional, mask size): FitView::skin. A boundary point is the head's own when a skin
// pixel lies within `skin_reach_px` of it. Chosen on the realistic bench (bench/RESULTS.md): a
// wider reach or a skin majority keeps more of a bald head's edge (its pixels blend with the
// background), but lets thin hair at the temples pull the skull again.
ContourTarget buildContourTarget(const Raster<uint8_t>& mask, const Raster<uint8_t>& skin = {},
                                 int skin_reach_px = 2);
// The view's shared target (FitView::contour) when it has one, else one built from its mask;
// never null (an empty mask gives an empty target).
std::shared_ptr<const ContourTarget> contourTargetOf(const FitView& view);

// Vertex-to-face adjacency, built once per topology.
struct VertexFaces {
  std::vector<int> offsets;  // #V+1
  std::vector<int> faces;
};
VertexFaces buildVertexFaces(int num_vertices, std::span<const Vec3i> triangles);

// Vertices on the outer silhouette of the mesh seen by `camera`: rim vertices (front- and
// back-facing faces meet) whose projection is within two raster cells of the background of the
// mesh's own rasterised silhouette. `eligible` (#V) filters the candidates.
// The raster covers the mesh's projected extent with at most `max_raster` cells along its
// longer side (a resolution relative to the head, not to the photo).
std::vector<int> outerContourVertices(std::span<const Vec3f> positions,
                                      std::span<const Vec3i> triangles,
                                      const VertexFaces& adjacency, const Camera& camera,
                                      const std::vector<char>& eligible, int max_raster);

}  // namespace ph::fitting_internal
