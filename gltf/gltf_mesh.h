#pragma once
// ph::Mesh <-> glTF primitives. glTF has no per-corner UVs, so a mesh vertex with several UVs
// (a UV seam) becomes several glTF vertices: one per unique (mesh vertex, UV) pair in a part.
// The map back to mesh vertices expands per-mesh-vertex data (morph targets) consistently.
// UVs: ph::Mesh corner UVs have v up (OBJ/Collada, origin bottom-left); glTF TEXCOORD_0 has
// v down, so v_gltf = 1 - v_mesh both ways.

#include <span>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/mesh.h"
#include "gltf/gltf_scene.h"

namespace ph {

// A morph target of a ph::Mesh: displacements per mesh vertex.
struct MeshMorphTarget {
  std::string name;
  std::vector<Vec3f> position_deltas;  // #V
  std::vector<Vec3f> normal_deltas;    // empty or #V
};

struct MeshToGltfOptions {
  // Indexed like Mesh::partNames(); a part without an entry (or -1) uses no material.
  std::vector<int> part_materials;
  bool normals = true;     // NORMAL from Mesh::vertexNormals()
  bool vertex_ids = true;  // _VERTEX_ID, so meshFromGltf restores the exact topology
  Status check() const;
};

// One primitive per non-empty part (in part order), with extras {"part": name}. Morph targets
// are per mesh vertex and become mesh.target_names and per-primitive targets.
// primitive_mesh_vertex (optional): per primitive, #Vp mesh vertex of each glTF vertex.
// Errors: INVALID_MESH (targets of the wrong size), INVALID_ARGUMENT.
Expected<GltfMesh> meshToGltf(const Mesh& mesh, std::string name,
                              const MeshToGltfOptions& options = {},
                              std::span<const MeshMorphTarget> targets = {},
                              std::vector<std::vector<int>>* primitive_mesh_vertex = nullptr);

// Per-mesh-vertex values (#V) -> per-glTF-vertex values through a primitive_mesh_vertex map.
std::vector<Vec3f> expandToPrimitive(std::span<const Vec3f> per_mesh_vertex,
                                     std::span<const int> mesh_vertex);

struct MeshFromGltf {
  Mesh mesh;  // parts named by primitive extras.part, else material name, else "part<i>"
  std::vector<MeshMorphTarget> targets;  // per mesh vertex, named by target_names
  std::vector<int> part_materials;       // per part: the material of its first primitive
  std::vector<std::vector<int>> primitive_mesh_vertex;  // per primitive, #Vp
};

// Rebuilds a welded mesh: through _VERTEX_ID when every primitive has it, else by welding
// vertices with bit-identical positions. Primitives with the same part name merge into one part.
// Errors: INVALID_MESH.
Expected<MeshFromGltf> meshFromGltf(const GltfMesh& mesh,
                                    std::span<const GltfMaterial> materials = {});

}  // namespace ph

namespace ph {

// A scene flattened for rendering: every node's mesh instance in world space (default morph
// weights applied), one part per primitive instance, materials resolved.
struct FlatScene {
  Mesh mesh;                      // parts named by extras.part, else material name, else "prim<i>"
  std::vector<Image> images;      // decoded GltfScene::images (RGB)
  std::vector<int> part_image;    // per part: index into images, -1 for none
  std::vector<Vec3f> part_color;  // per part: base colour factor (linear RGB)
};

// Errors: INVALID_MESH (no geometry), NOT_AN_IMAGE / TRUNCATED_IMAGE (bad embedded image).
Expected<FlatScene> flattenScene(const GltfScene& scene, bool apply_default_weights = true);

}  // namespace ph
