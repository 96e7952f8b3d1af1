#pragma once
// Headless CPU rasteriser. Used for synthetic test photos, visibility, thumbnails and QA.
// Edge-function rasteriser on a 1/256-sample fixed-point grid with the top-left fill rule: a
// closed mesh renders without cracks and no sample is covered twice by one surface.
// Shading is deferred (only the visible sample is shaded) and done in linear light: texels
// are decoded from sRGB, the result is encoded back to sRGB. A surface facing the light with
// ambient + diffuse = 1 (or ambient 1, diffuse 0) reproduces its texel colour. Lighting is ambient
// + Lambert evaluated at the vertices with the mesh's vertex normals and interpolated (Gouraud),
// two-sided (a back face seen through an opening is lit as if its normal were flipped).
// UV convention (as in OBJ/Collada and core's OBJ reader): (0,0) is the texture image's
// bottom-left corner, v grows upwards; coordinates outside [0,1] repeat.
// Pinhole triangles with a corner behind the near plane (camera z <= 1e-4) are dropped.

#include <vector>

#include "core/camera.h"
#include "core/error.h"
#include "core/image.h"
#include "core/mesh.h"
#include "core/types.h"

namespace ph {

struct Light {
  Vec3f direction = Vec3f(0.3f, 0.4f, 1.0f).normalized();  // world, pointing towards the light
  float ambient = 0.35f;                                   // 0..1
  float diffuse = 0.65f;                                   // 0..1; 0 gives unlit texture colour
};

// What a part is drawn with: a texture sampled by the mesh's corner UVs, or a flat colour.
struct PartMaterial {
  const Image* texture = nullptr;         // not owned; nullptr means use `color`
  Vec3f color = Vec3f(0.8f, 0.8f, 0.8f);  // linear 0..1 when there is no texture
};

struct RenderOptions {
  Light light;
  // Indexed like Mesh::partNames(); parts without an entry use `default_material`.
  std::vector<PartMaterial> part_materials;
  PartMaterial default_material;
  Vec3f background = Vec3f(0, 0, 0);  // linear 0..1, like material colours
  int supersample = 1;                // 1..4; k*k samples per pixel for colour and mask (a pixel
                                      // whose samples all hit one triangle is shaded once, as MSAA)
  bool cull_backfaces = false;        // true hides triangles facing away from the camera
  bool shade = true;  // false skips colour (result.color stays empty): visibility only

  Status check() const;
};

struct RenderResult {
  Image color;                  // RGB, camera.width x camera.height
  Raster<float> depth;          // camera-space z of the nearest surface; +inf where empty
  Raster<uint8_t> mask;         // 255 inside the mesh's silhouette (coverage with supersampling)
  Raster<int32_t> triangle_id;  // nearest triangle per pixel centre; -1 where empty
  Raster<Vec3f> barycentric;    // weights of that triangle's corners at the pixel centre
                                // (perspective-correct: they interpolate 3D positions)
};

// Errors: INVALID_ARGUMENT (bad options or camera size), INVALID_MESH.
Expected<RenderResult> renderMesh(const Mesh& mesh, const Camera& camera,
                                  const RenderOptions& options = {});
// The same into `result`, reusing its buffers (no page faults when rendering many frames of
// one size). Single-threaded; concurrent calls from different threads are safe.
Status renderMesh(const Mesh& mesh, const Camera& camera, const RenderOptions& options,
                  RenderResult* result);

}  // namespace ph
