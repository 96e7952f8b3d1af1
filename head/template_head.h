#pragma once
// photohead's neutral generic head: derived from Debian's assimp-testmodels Collada/human.zae
// (BSD-3-clause) and annotated by the project (head/annotations/*.json).
// Units: metres; +Y up; the face looks along +Z; the person's left is +X.

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/image.h"
#include "core/landmarks.h"
#include "core/mesh.h"

namespace ph {

// A point on the template surface: a vertex, or a barycentric point inside a triangle.
struct SurfacePoint {
  Vec3i vertices = Vec3i(-1, -1, -1);      // vertices[1..2] == -1 for a plain vertex
  Vec3f weights = Vec3f(1, 0, 0);          // barycentric weights, summing to 1
  Vec3f position(const Mesh& mesh) const;  // evaluated on any mesh with the template's topology
};

struct FeaturePoint {
  std::string id;  // "fdp.9.3", "ibug.30" ...
  SurfacePoint point;
};

struct TemplateHead {
  // Parts (Mesh::partNames): "skin" (head, ears, upper neck), "eye_l", "eye_r",
  // "mouth_cavity", and "teeth_upper", "teeth_lower", "tongue" where the source has them.
  Mesh mesh;
  std::vector<FeaturePoint> fdp;   // MPEG-4 FDP feature points of groups 2..11
  std::vector<FeaturePoint> ibug;  // 68 entries in iBUG order; jaw points lie on the
                                   // frontal silhouette of the neutral head
  std::vector<int> symmetry;       // #V: the mirror vertex of each vertex (itself on the midline)
  std::vector<int>
      front_outline;  // vertices of the frontal face outline (jaw, cheeks, temples, skull)
  std::vector<int> profile_outline;  // vertices of the midline profile (forehead to neck)
  // Named vertex sets: "lips_upper", "lips_lower", "eyelid_upper_l", "eyelid_lower_l",
  // "eyelid_upper_r", "eyelid_lower_r", "eye_l", "eye_r", "brow_l", "brow_r", "nose",
  // "ear_l", "ear_r", "jaw", "scalp", "neck", "mouth_cavity".
  std::map<std::string, std::vector<int>> regions;
  Image skin_texture;  // the source model's skin texture (for synthetic renders)
  Image eye_texture;   // the source model's eye texture (iris and sclera)
  // Eyeball rotation centres and radius (sphere fit of the eye parts), for gaze and eyelids.
  Vec3f eyeball_center_l = Vec3f::Zero();
  Vec3f eyeball_center_r = Vec3f::Zero();
  float eyeball_radius = 0.0f;

  const FeaturePoint* findFeature(std::string_view id) const;   // searches fdp then ibug
  const std::vector<int>& region(std::string_view name) const;  // asserts it exists
  Landmarks3D fdpPositions(const Mesh& deformed) const;         // FDP points on a deformed copy
};

// Loads the derived template from the asset cache (built from human.zae at build time).
// Errors: ASSET_MISSING, ASSET_CORRUPT.
Expected<TemplateHead> loadTemplateHead();

}  // namespace ph
