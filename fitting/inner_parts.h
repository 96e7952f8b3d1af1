#pragma once
// Inner surfaces (the mouth cavity) kept behind the skin after a fit: the non-rigid stage moves
// the skin by its landmarks and silhouettes, and where it sinks the skin around a surface that
// no landmark drives (the alar base over the cavity's upper corners, the cheeks), that surface
// shows through it.

#include <span>
#include <vector>

#include "core/types.h"

namespace ph {

struct InnerPartOptions {
  float margin = 0.0015f;  // model units (metres): the most depth behind the skin a push restores
  int falloff_rings = 3;   // neighbour rings over which a push fades out (halving per ring)
};

// Depth of each `inner` vertex behind the surface of `outer_faces` (indices into tris, outward
// winding) at the nearest outer face, in model units; <= 0 where it is not behind the surface.
// pos: #V positions. Returns #inner depths.
std::vector<float> depthsBehindSurface(std::span<const Vec3i> tris, std::span<const int> inner,
                                       std::span<const int> outer_faces,
                                       std::span<const Vec3f> pos);

// x: #V positions after the fit, updated in place; rest_depth: #inner depthsBehindSurface of the
// rest shape. Each inner vertex's required depth is its rest depth, at most `margin`; one the fit
// brought to less than half of it (or in front of the surface) moves along the nearest outer
// face's normal back to it, and its inner neighbours follow with a falloff. Vertices not behind
// the surface at rest (the mouth's opening) are left alone. Returns the number of vertices that
// had to be moved.
int keepInnerPartsInside(std::span<const Vec3i> tris, std::span<const int> inner,
                         std::span<const float> rest_depth, std::span<const int> outer_faces,
                         const InnerPartOptions& options, std::vector<Vec3f>* x);

}  // namespace ph
