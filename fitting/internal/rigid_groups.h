#pragma once
// Rigid groups of the fit: connected pieces of a vertex set that move only by a similarity of
// their surroundings (eyeballs, teeth, and deformable pieces no landmark reaches). Internal to
// photohead_fitting.

#include <span>
#include <vector>

#include "core/types.h"

namespace ph::fitting_internal {

struct RigidGroup {
  std::vector<int> vertices;  // one connected piece of the rigid set
  std::vector<int> anchors;   // the nearest non-rigid vertices, which the piece follows
};

// Connected pieces of the vertices flagged in `rigid` (#V; triangles whose corners are all rigid
// join them), in order of their lowest vertex, each with the `anchor_count` non-rigid vertices
// nearest its centroid at `pos` (ties by index).
std::vector<RigidGroup> buildRigidGroups(const std::vector<char>& rigid, std::span<const Vec3f> pos,
                                         std::span<const Vec3i> tris, int anchor_count);

// Similarity (Umeyama) taking src to dst: dst ~ s R src + t.
void similarity(const std::vector<Vec3f>& src, const std::vector<Vec3f>& dst, float* s, Mat3f* R,
                Vec3f* t);

// Moves every group with at least `min_anchors` anchors by the similarity that takes its anchors
// from `rest` to `current`.
void placeRigid(const std::vector<RigidGroup>& groups, std::span<const Vec3f> rest,
                std::vector<Vec3f>& current, int min_anchors);

// The non-rigid stage's split of the deformable vertices: the pieces that some feature handle
// reaches are solved (roi), the others follow rigidly like the rigid parts.
struct DeformableSplit {
  std::vector<char> follow;  // #V: rigid, or in a piece without a handle
  std::vector<int> roi;      // solved vertices, ascending
};
DeformableSplit splitDeformable(const std::vector<char>& rigid, std::span<const Vec3i> tris,
                                std::span<const int> handle_vertices);

}  // namespace ph::fitting_internal
