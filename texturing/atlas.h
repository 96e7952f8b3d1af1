#pragma once
// A texture atlas for the head: the template's UV islands (cut where the source model cut
// them, so seams stay where MakeHuman put them: behind the ears, under the chin, at the back of
// the head), rescaled to one texel density and re-packed to fill [0,1]^2.

#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/mesh.h"
#include "core/types.h"

namespace ph {

struct AtlasOptions {
  int size = 2048;    // texture side in texels: 1024, 2048 or 4096
  int gutter_px = 0;  // empty texels between islands; 0 = size / gutter_divisor (16 at 2048)
  // The default gutter as a fraction of the side: 1/128 keeps bilinear and the first mip
  // levels of a texture at any of the allowed sizes from reading a neighbouring island. 16..1024
  int gutter_divisor = 128;
  bool allow_rotation = true;  // islands may turn 90 degrees and to their minimum-area box
  // Pack islands by their occupancy masks (they nest into each other's concavities) when that
  // beats packing their bounding boxes; false packs boxes only.
  bool use_mask_packing = true;
  // Cuts the back of the head off the main island where the azimuth about the vertical axis
  // (0 = straight ahead) exceeds this, on both sides; 0 disables. The cuts run through the
  // hair behind the ears, so the face keeps no new seam.
  float back_cut_deg = 115.0f;
  // Relative texel density (linear) per part name; parts not listed get 1. The mouth interior
  // is procedural and mostly hidden, so it needs few texels.
  std::vector<std::pair<std::string, float>> part_density = {
      {"mouth_cavity", 0.35f}, {"teeth_upper", 0.35f}, {"teeth_lower", 0.35f}, {"tongue", 0.35f}};

  // Packing searches for the largest scale (texels per metre) at which all islands fit.
  // Box packing: bisection steps from [0, the bound of the boxes' total area]; 40 halvings
  // reach float precision. 1..64
  int box_search_steps = 40;
  // Mask packing is slower per trial, so it searches a narrower bracket: from this fraction of
  // the box packing's scale up to the bound of the islands' total area, for at most
  // mask_search_steps bisections, stopping when the bracket's ratio falls below
  // mask_search_stop_ratio (0.2%: below one texel at 2048 on the head island).
  float mask_search_start = 0.9f;         // (0, 1]
  int mask_search_steps = 14;             // 0..64 (0 disables mask packing)
  float mask_search_stop_ratio = 1.002f;  // > 1

  int gutter() const { return gutter_px > 0 ? gutter_px : size / gutter_divisor; }
  Status check() const;
};

struct AtlasIsland {
  std::vector<int> faces;   // face indices
  int part = -1;            // index into Mesh::partNames()
  float area_3d = 0.0f;     // m^2
  Eigen::AlignedBox2f box;  // texels, in the packed atlas (without gutter)
  bool rotated = false;
};

struct Atlas {
  int size = 0;
  std::vector<Vec2f> corner_uvs;  // #F*3 in [0,1]^2, the v-up convention of uv_raster.h
  std::vector<int> face_island;   // #F
  std::vector<AtlasIsland> islands;
  float fill = 0.0f;              // fraction of [0,1]^2 covered by triangles
  float texels_per_metre = 0.0f;  // at density 1
};

// Islands are maximal sets of faces joined by edges whose two corner UVs agree in both faces.
// Islands whose source UVs are degenerate get a planar projection. Errors: INVALID_MESH (no
// UVs), INVALID_ARGUMENT (options).
Expected<Atlas> buildAtlas(const Mesh& mesh, const AtlasOptions& options = {});

// Islands as found in the source UVs (before packing), for tests and QA.
// face_zone (#F, optional): faces of different zones are never joined, which adds cuts.
std::vector<std::vector<int>> uvIslands(const Mesh& mesh, std::span<const int> face_zone = {});

}  // namespace ph
