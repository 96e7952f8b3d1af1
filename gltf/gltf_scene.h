#pragma once
// A glTF 2.0 scene description rich enough for photohead's products (parts as primitives,
// embedded textures, PBR materials, node trees, morph targets, animations, extras), its GLB
// writer (own code on nlohmann::json) and reader (tinygltf).
//
// The scene holds data as it is in the file: glTF conventions, metres, +Y up, the face looks
// along +Z, TEXCOORD_0 with (0,0) at the image's top-left corner. gltf/gltf_mesh.h converts
// between ph::Mesh (welded vertices, corner UVs with v up, parts) and these primitives.

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/image.h"
#include "core/types.h"

namespace ph {

// An embedded image: encoded file bytes (PNG or JPEG), stored in the GLB's binary chunk.
struct GltfImage {
  std::string name;
  std::string mime_type = "image/png";  // "image/png" or "image/jpeg"
  std::vector<uint8_t> bytes;
};
// Encodes `image` (1, 3 or 4 channels) as "png" or "jpg" through core's encodeImage.
Expected<GltfImage> makeGltfImage(const Image& image, std::string_view format = "png",
                                  std::string name = {}, int jpeg_quality = 90);

enum class GltfAlphaMode { kOpaque, kMask, kBlend };

// metallicRoughness PBR material.
struct GltfMaterial {
  std::string name;
  Vec4f base_color_factor = Vec4f(1, 1, 1, 1);  // linear RGBA
  int base_color_image = -1;                    // index into GltfScene::images; -1: none
  float metallic = 0.0f;
  float roughness = 0.7f;  // skin and eyes: matte-ish
  bool double_sided = false;
  GltfAlphaMode alpha_mode = GltfAlphaMode::kOpaque;
  float alpha_cutoff = 0.5f;  // kMask only
  nlohmann::json extras;      // written when not null
};

// One morph target of a primitive: displacements per primitive vertex.
struct GltfMorphTarget {
  std::vector<Vec3f> position_deltas;  // #V of the primitive
  std::vector<Vec3f> normal_deltas;    // empty or #V
};

struct GltfPrimitive {
  std::vector<Vec3f> positions;   // #V
  std::vector<Vec3f> normals;     // empty or #V, unit length
  std::vector<Vec2f> uvs;         // empty or #V, TEXCOORD_0 (v down)
  std::vector<uint32_t> indices;  // #F*3 triangles; written as uint16 when #V <= 65535
  // Empty or #V: the welded ph::Mesh vertex each glTF vertex was split from, written as the
  // application-specific attribute _VERTEX_ID (float SCALAR, exact below 2^24) so a reader
  // can rebuild the mesh's topology exactly.
  std::vector<int> vertex_ids;
  int material = -1;  // index into GltfScene::materials; -1: glTF default material
  std::vector<GltfMorphTarget> targets;  // as many as the mesh's target_names
  nlohmann::json extras;                 // e.g. {"part": "skin"}; written when not null
};

struct GltfMesh {
  std::string name;
  std::vector<GltfPrimitive> primitives;
  std::vector<std::string> target_names;  // written to mesh.extras.targetNames
  std::vector<float> weights;             // empty or one default weight per target
  nlohmann::json extras;                  // merged with targetNames; an object or null
};

struct GltfNode {
  std::string name;
  int mesh = -1;  // index into GltfScene::meshes; -1: none
  Vec3f translation = Vec3f::Zero();
  Eigen::Quaternionf rotation = Eigen::Quaternionf::Identity();
  Vec3f scale = Vec3f::Ones();
  std::vector<int> children;   // indices into GltfScene::nodes
  std::vector<float> weights;  // empty or per-node morph weights overriding the mesh's
  nlohmann::json extras;
};

enum class GltfPath { kWeights, kRotation, kTranslation, kScale };
enum class GltfInterpolation { kLinear, kStep };

// One animated property of one node; each channel gets its own sampler.
struct GltfChannel {
  int node = -1;
  GltfPath path = GltfPath::kWeights;
  GltfInterpolation interpolation = GltfInterpolation::kLinear;
  std::vector<float> times;  // seconds, strictly increasing
  // Keyframe values, row-major per time: weights: #times * #targets of the node's mesh;
  // rotation: #times * 4 (x, y, z, w unit quaternions); translation, scale: #times * 3.
  std::vector<float> values;
};

struct GltfAnimation {
  std::string name;
  std::vector<GltfChannel> channels;
  nlohmann::json extras;
};

struct GltfScene {
  std::vector<GltfImage> images;  // each becomes one texture with a linear-mipmap sampler
  std::vector<GltfMaterial> materials;
  std::vector<GltfMesh> meshes;
  std::vector<GltfNode> nodes;
  std::vector<int> roots;  // the scene's root nodes
  std::vector<GltfAnimation> animations;
  std::string generator = "photohead";
  std::string copyright;        // asset.copyright when not empty
  nlohmann::json asset_extras;  // asset.extras when not null
  nlohmann::json scene_extras;  // scenes[0].extras when not null
};

struct GlbWriteOptions {
  // Write each morph target accessor sparsely when that is smaller than dense.
  bool allow_sparse = true;
  Status check() const;
};

// Validates the scene (indices, counts, unit quaternions, increasing times) and encodes it.
// Errors: INVALID_ARGUMENT (inconsistent scene), INVALID_MESH (bad indices or counts).
Expected<std::vector<uint8_t>> writeGlb(const GltfScene& scene,
                                        const GlbWriteOptions& options = {});
// Errors: as writeGlb, and IO_ERROR.
Status writeGlbFile(const GltfScene& scene, const std::filesystem::path& path,
                    const GlbWriteOptions& options = {});

// Reads a .glb (binary glTF; also JSON .gltf with embedded data URIs) into a scene: triangle
// primitives with float or normalised-integer attributes, sparse accessors applied, images as
// their encoded bytes, extras as JSON. Errors: IO_ERROR, PARSE_ERROR (not glTF or malformed),
// INVALID_MESH (non-triangle primitives, inconsistent counts).
Expected<GltfScene> readGlb(std::span<const uint8_t> bytes);
Expected<GltfScene> readGlbFile(const std::filesystem::path& path);

// Statistics of the last writeGlb (for tests and reports).
struct GlbWriteStats {
  int sparse_accessors = 0;
  int dense_target_accessors = 0;
  size_t json_bytes = 0;
  size_t binary_bytes = 0;
};
Expected<std::vector<uint8_t>> writeGlb(const GltfScene& scene, const GlbWriteOptions& options,
                                        GlbWriteStats* stats);

}  // namespace ph
