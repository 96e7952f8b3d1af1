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
  std::vector<Vec2f> points;  // boundary points, pixels, on the inside/outside edge
  // width*height: index into points of the nearest boundary point; -1 for a pixel inside the
  // mask whose nearest boundary is not the head's own (buildContourTarget's `skin`): the skull
  // under hair is somewhere inside the hair's outline, so a head point there has no target,
  // while one outside the mask is still pulled in.
  std::vector<int32_t> nearest;
  bool empty() const { return points.empty(); }
  // The silhouette term's target for a head point projected at `pixel`: its nearest boundary
  // point; nullptr outside the image, without contour, or under hair (above).
  const Vec2f* nearestTo(const Vec2f& pixel) const;
};
// `skin` (optional, mask size; ignored without any skin pixel, since a labelling that found no
// skin says nothing): FitView::skin. A boundary point is the head's own when a skin pixel lies
// within `skin_reach_px` of it. Chosen on the realistic bench (bench/RESULTS.md): a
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
