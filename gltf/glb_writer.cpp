// GLB writer on nlohmann::json: one buffer (the binary chunk), one bufferView per array.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "gltf/gltf_scene.h"

namespace ph {

namespace {

using nlohmann::json;

constexpr int kFloat = 5126, kUnsignedInt = 5125, kUnsignedShort = 5123, kUnsignedByte = 5121;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

Error invalid(const std::string& what) {
  return makeError(ErrorCode::kInvalidArgument, "glTF scene: " + what);
}
Error badMesh(const std::string& what) {
  return makeError(ErrorCode::kInvalidMesh, "glTF scene: " + what);
}

class Builder {
 public:
  std::vector<uint8_t> bin;
  json buffer_views = json::array();
  json accessors = json::array();
  GlbWriteStats stats;

  // Appends raw bytes 4-byte aligned; target 0 means none.
  int addView(const void* data, size_t bytes, int target = 0) {
    while (bin.size() % 4) bin.push_back(0);
    json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes}};
    if (target) v["target"] = target;
    const auto* p = static_cast<const uint8_t*>(data);
    bin.insert(bin.end(), p, p + bytes);
    buffer_views.push_back(std::move(v));
    return int(buffer_views.size()) - 1;
  }

  template <int N>
  static void minMax(const float* data, size_t count, json* mn, json* mx) {
    std::array<float, N> lo, hi;
    lo.fill(std::numeric_limits<float>::infinity());
    hi.fill(-std::numeric_limits<float>::infinity());
    for (size_t i = 0; i < count; ++i)
      for (int c = 0; c < N; ++c) {
        lo[c] = std::min(lo[c], data[i * N + c]);
        hi[c] = std::max(hi[c], data[i * N + c]);
      }
    *mn = json::array();
    *mx = json::array();
    for (int c = 0; c < N; ++c) {
      mn->push_back(double(lo[c]));
      mx->push_back(double(hi[c]));
    }
  }

  // A float accessor of `count` elements of N components ("SCALAR", "VEC2", ...).
  template <int N>
  int addFloat(const float* data, size_t count, const char* type, bool with_min_max, int target) {
    json a = {{"bufferView", addView(data, count * N * sizeof(float), target)},
              {"componentType", kFloat},
              {"count", count},
              {"type", type}};
    if (with_min_max) minMax<N>(data, count, &a["min"], &a["max"]);
    accessors.push_back(std::move(a));
    return int(accessors.size()) - 1;
  }

  int addIndices(const std::vector<uint32_t>& indices, size_t num_vertices) {
    json a = {{"componentType", kUnsignedInt}, {"count", indices.size()}, {"type", "SCALAR"}};
    // 65535 is the primitive-restart value for uint16, so it may not be a vertex index.
    if (num_vertices <= 65535) {
      std::vector<uint16_t> small(indices.begin(), indices.end());
      a["bufferView"] = addView(small.data(), small.size() * 2, kElementArrayBuffer);
      a["componentType"] = kUnsignedShort;
    } else {
      a["bufferView"] = addView(indices.data(), indices.size() * 4, kElementArrayBuffer);
    }
    accessors.push_back(std::move(a));
    return int(accessors.size()) - 1;
  }

  // A morph-target VEC3 accessor: sparse when that is smaller, zero-initialised without any
  // data when all deltas are zero.
  int addTargetVec3(const std::vector<Vec3f>& deltas, bool with_min_max, bool allow_sparse) {
    const size_t n = deltas.size();
    std::vector<uint32_t> nonzero;
    for (size_t i = 0; i < n; ++i)
      if (deltas[i] != Vec3f::Zero()) nonzero.push_back(uint32_t(i));
    const size_t index_size = n <= 256 ? 1 : n <= 65536 ? 2 : 4;
    // Padding to 4 bytes between the two sparse views is counted too.
    const size_t sparse_bytes = (nonzero.size() * index_size + 3) / 4 * 4 + nonzero.size() * 12;
    const size_t dense_bytes = n * 12;
    json a = {{"componentType", kFloat}, {"count", n}, {"type", "VEC3"}};
    if (with_min_max) minMax<3>(deltas.data()->data(), n, &a["min"], &a["max"]);
    if (nonzero.empty() && allow_sparse) {
      ++stats.sparse_accessors;  // no bufferView: glTF defines the accessor as all zeros
    } else if (allow_sparse && sparse_bytes < dense_bytes) {
      std::vector<uint8_t> idx(nonzero.size() * index_size);
      for (size_t i = 0; i < nonzero.size(); ++i) {
        if (index_size == 1) idx[i] = uint8_t(nonzero[i]);
        if (index_size == 2) {
          const uint16_t v = uint16_t(nonzero[i]);
          std::memcpy(&idx[2 * i], &v, 2);
        }
        if (index_size == 4) std::memcpy(&idx[4 * i], &nonzero[i], 4);
      }
      std::vector<Vec3f> values;
      values.reserve(nonzero.size());
      for (uint32_t i : nonzero) values.push_back(deltas[i]);
      const int iv = addView(idx.data(), idx.size());
      const int vv = addView(values.data(), values.size() * 12);
      a["sparse"] = {{"count", nonzero.size()},
                     {"indices",
                      {{"bufferView", iv},
                       {"componentType", index_size == 1   ? kUnsignedByte
                                         : index_size == 2 ? kUnsignedShort
                                                           : kUnsignedInt}}},
                     {"values", {{"bufferView", vv}}}};
      ++stats.sparse_accessors;
    } else {
      a["bufferView"] = addView(deltas.data(), dense_bytes, kArrayBuffer);
      ++stats.dense_target_accessors;
    }
    accessors.push_back(std::move(a));
    return int(accessors.size()) - 1;
  }
};

bool isUnit(const Eigen::Quaternionf& q) { return std::abs(q.norm() - 1.0f) < 1e-4f; }

void putExtras(json& object, const json& extras) {
  if (!extras.is_null()) object["extras"] = extras;
}

Status checkImagesAndMaterials(const GltfScene& s) {
  const int ni = int(s.images.size());
  for (const GltfImage& im : s.images) {
    if (im.mime_type != "image/png" && im.mime_type != "image/jpeg")
      return invalid("image mime type must be image/png or image/jpeg, got " + im.mime_type);
    if (im.bytes.empty()) return invalid("image '" + im.name + "' has no bytes");
  }
  for (const GltfMaterial& m : s.materials) {
    if (m.base_color_image < -1 || m.base_color_image >= ni)
      return invalid("material image index out of range");
    if (m.metallic < 0 || m.metallic > 1 || m.roughness < 0 || m.roughness > 1)
      return invalid("material metallic/roughness must be in 0..1");
    for (int c = 0; c < 4; ++c)
      if (!(m.base_color_factor[c] >= 0 && m.base_color_factor[c] <= 1))
        return invalid("material base colour factor must be in 0..1");
  }
  return {};
}

// Primitives: attribute and target counts, index and value ranges.
Status checkMeshes(const GltfScene& s) {
  const int nm = int(s.materials.size());
  for (const GltfMesh& mesh : s.meshes) {
    if (mesh.primitives.empty()) return badMesh("mesh '" + mesh.name + "' has no primitives");
    const size_t nt = mesh.primitives[0].targets.size();
    if (!mesh.target_names.empty() && mesh.target_names.size() != nt)
      return badMesh("mesh '" + mesh.name + "': target name count differs from target count");
    if (!mesh.weights.empty() && mesh.weights.size() != nt)
      return badMesh("mesh '" + mesh.name + "': default weight count differs from target count");
    if (!mesh.extras.is_null() && !mesh.extras.is_object())
      return invalid("mesh extras must be an object");
    for (const GltfPrimitive& p : mesh.primitives) {
      const size_t nv = p.positions.size();
      if (nv == 0 || p.indices.empty() || p.indices.size() % 3)
        return badMesh("mesh '" + mesh.name +
                       "': a primitive has no vertices or a partial triangle");
      if ((!p.normals.empty() && p.normals.size() != nv) ||
          (!p.uvs.empty() && p.uvs.size() != nv) ||
          (!p.vertex_ids.empty() && p.vertex_ids.size() != nv))
        return badMesh("mesh '" + mesh.name + "': attribute counts differ");
      for (uint32_t i : p.indices)
        if (i >= nv) return badMesh("mesh '" + mesh.name + "': index out of range");
      for (int id : p.vertex_ids)
        if (id < 0 || id >= (1 << 24))
          return badMesh("mesh '" + mesh.name + "': vertex id out of range");
      for (const Vec3f& v : p.positions)
        if (!v.allFinite()) return badMesh("mesh '" + mesh.name + "': non-finite position");
      for (const Vec3f& n : p.normals)
        if (std::abs(n.norm() - 1.0f) > 1e-3f)
          return badMesh("mesh '" + mesh.name + "': normals must be unit length");
      if (p.material < -1 || p.material >= nm)
        return invalid("primitive material index out of range");
      if (p.targets.size() != nt)
        return badMesh("mesh '" + mesh.name + "': primitives differ in target count");
      for (const GltfMorphTarget& t : p.targets) {
        if (t.position_deltas.size() != nv ||
            (!t.normal_deltas.empty() && t.normal_deltas.size() != nv))
          return badMesh("mesh '" + mesh.name + "': morph target size differs from vertex count");
        if (!t.normal_deltas.empty() != !p.targets[0].normal_deltas.empty())
          return badMesh("mesh '" + mesh.name + "': targets must all have normals or none");
      }
    }
  }
  return {};
}

// Node indices, transforms and weights; every node has at most one parent.
Status checkNodes(const GltfScene& s) {
  const int nme = int(s.meshes.size()), nn = int(s.nodes.size());
  std::vector<int> parents(nn, 0);
  for (const GltfNode& n : s.nodes) {
    if (n.mesh < -1 || n.mesh >= nme) return invalid("node mesh index out of range");
    if (!isUnit(n.rotation))
      return invalid("node '" + n.name + "' rotation is not a unit quaternion");
    if (!n.translation.allFinite() || !n.scale.allFinite())
      return invalid("node transform is not finite");
    for (int c : n.children) {
      if (c < 0 || c >= nn) return invalid("node child index out of range");
      ++parents[c];
    }
    if (!n.weights.empty() &&
        (n.mesh < 0 || n.weights.size() != s.meshes[n.mesh].primitives[0].targets.size()))
      return invalid("node '" + n.name + "' weights do not match its mesh's targets");
  }
  for (int r : s.roots) {
    if (r < 0 || r >= nn) return invalid("root node index out of range");
    ++parents[r];
  }
  for (int i = 0; i < nn; ++i)
    if (parents[i] > 1) return invalid("node " + std::to_string(i) + " has several parents");
  return {};
}

// Channels: targets, strictly increasing times, value counts, unit rotations.
Status checkAnimations(const GltfScene& s) {
  const int nn = int(s.nodes.size());
  for (const GltfAnimation& a : s.animations) {
    if (a.channels.empty()) return invalid("animation '" + a.name + "' has no channels");
    for (const GltfChannel& c : a.channels) {
      if (c.node < 0 || c.node >= nn) return invalid("animation channel node out of range");
      if (c.times.empty()) return invalid("animation channel has no keyframes");
      for (size_t i = 1; i < c.times.size(); ++i)
        if (!(c.times[i] > c.times[i - 1]))
          return invalid("animation times must increase strictly");
      if (c.times[0] < 0) return invalid("animation times must be non-negative");
      size_t width = 0;
      switch (c.path) {
        case GltfPath::kWeights: {
          const int m = s.nodes[c.node].mesh;
          if (m < 0 || s.meshes[m].primitives[0].targets.empty())
            return invalid("weights channel on a node without morph targets");
          width = s.meshes[m].primitives[0].targets.size();
          break;
        }
        case GltfPath::kRotation:
          width = 4;
          break;
        case GltfPath::kTranslation:
        case GltfPath::kScale:
          width = 3;
          break;
      }
      if (c.values.size() != c.times.size() * width)
        return invalid("animation channel value count is not #times x " + std::to_string(width));
      if (c.path == GltfPath::kRotation)
        for (size_t i = 0; i < c.times.size(); ++i) {
          const float* q = &c.values[4 * i];
          if (std::abs(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]) - 1.0f) >
              1e-4f)
            return invalid("animation rotation keyframe is not a unit quaternion");
        }
      for (float v : c.values)
        if (!std::isfinite(v)) return invalid("animation value is not finite");
    }
  }
  return {};
}

Status checkScene(const GltfScene& s) {
  PH_RETURN_IF_ERROR(checkImagesAndMaterials(s));
  PH_RETURN_IF_ERROR(checkMeshes(s));
  PH_RETURN_IF_ERROR(checkNodes(s));
  return checkAnimations(s);
}

}  // namespace

Status GlbWriteOptions::check() const { return {}; }

Expected<GltfImage> makeGltfImage(const Image& image, std::string_view format, std::string name,
                                  int jpeg_quality) {
  if (format != "png" && format != "jpg")
    return makeError(ErrorCode::kInvalidArgument, "glTF image format must be png or jpg");
  auto bytes = encodeImage(image, format, jpeg_quality);
  if (!bytes.ok()) return bytes.error();
  GltfImage out;
  out.name = std::move(name);
  out.mime_type = format == "png" ? "image/png" : "image/jpeg";
  out.bytes = std::move(bytes).value();
  return out;
}

Expected<std::vector<uint8_t>> writeGlb(const GltfScene& scene, const GlbWriteOptions& options) {
  return writeGlb(scene, options, nullptr);
}

namespace {

// The images and textures (one per image) with the one sampler they share, into doc.
void writeImages(const GltfScene& scene, Builder& b, json& doc) {
  if (scene.images.empty()) return;
  json images = json::array(), textures = json::array();
  for (size_t i = 0; i < scene.images.size(); ++i) {
    const GltfImage& im = scene.images[i];
    json j = {{"bufferView", b.addView(im.bytes.data(), im.bytes.size())},
              {"mimeType", im.mime_type}};
    if (!im.name.empty()) j["name"] = im.name;
    images.push_back(std::move(j));
    textures.push_back({{"sampler", 0}, {"source", i}});
  }
  doc["images"] = std::move(images);
  doc["textures"] = std::move(textures);
  // LINEAR / LINEAR_MIPMAP_LINEAR, REPEAT: what the renderer does.
  doc["samplers"] =
      json::array({{{"magFilter", 9729}, {"minFilter", 9987}, {"wrapS", 10497}, {"wrapT", 10497}}});
}

json materialJson(const GltfMaterial& m) {
  json pbr = {{"metallicFactor", m.metallic}, {"roughnessFactor", m.roughness}};
  if (m.base_color_factor != Vec4f::Ones())
    pbr["baseColorFactor"] = {m.base_color_factor[0], m.base_color_factor[1],
                              m.base_color_factor[2], m.base_color_factor[3]};
  if (m.base_color_image >= 0) pbr["baseColorTexture"] = {{"index", m.base_color_image}};
  json j = {{"pbrMetallicRoughness", std::move(pbr)}};
  if (!m.name.empty()) j["name"] = m.name;
  if (m.double_sided) j["doubleSided"] = true;
  if (m.alpha_mode == GltfAlphaMode::kMask) {
    j["alphaMode"] = "MASK";
    j["alphaCutoff"] = m.alpha_cutoff;
  } else if (m.alpha_mode == GltfAlphaMode::kBlend) {
    j["alphaMode"] = "BLEND";
  }
  putExtras(j, m.extras);
  return j;
}

// A primitive's attributes, indices and morph targets, appended to the binary chunk in that
// order.
json primitiveJson(const GltfPrimitive& p, const GlbWriteOptions& options, Builder& b) {
  const size_t nv = p.positions.size();
  json attrs;
  attrs["POSITION"] = b.addFloat<3>(p.positions.data()->data(), nv, "VEC3", true, kArrayBuffer);
  if (!p.normals.empty())
    attrs["NORMAL"] = b.addFloat<3>(p.normals.data()->data(), nv, "VEC3", false, kArrayBuffer);
  if (!p.uvs.empty())
    attrs["TEXCOORD_0"] = b.addFloat<2>(p.uvs.data()->data(), nv, "VEC2", false, kArrayBuffer);
  if (!p.vertex_ids.empty()) {
    std::vector<float> ids(p.vertex_ids.begin(), p.vertex_ids.end());
    attrs["_VERTEX_ID"] = b.addFloat<1>(ids.data(), nv, "SCALAR", false, kArrayBuffer);
  }
  json j = {
      {"attributes", std::move(attrs)}, {"indices", b.addIndices(p.indices, nv)}, {"mode", 4}};
  if (p.material >= 0) j["material"] = p.material;
  if (!p.targets.empty()) {
    json targets = json::array();
    for (const GltfMorphTarget& t : p.targets) {
      json tj = {{"POSITION", b.addTargetVec3(t.position_deltas, true, options.allow_sparse)}};
      if (!t.normal_deltas.empty())
        tj["NORMAL"] = b.addTargetVec3(t.normal_deltas, false, options.allow_sparse);
      targets.push_back(std::move(tj));
    }
    j["targets"] = std::move(targets);
  }
  putExtras(j, p.extras);
  return j;
}

json meshJson(const GltfMesh& mesh, const GlbWriteOptions& options, Builder& b) {
  json prims = json::array();
  for (const GltfPrimitive& p : mesh.primitives) prims.push_back(primitiveJson(p, options, b));
  json mj = {{"primitives", std::move(prims)}};
  if (!mesh.name.empty()) mj["name"] = mesh.name;
  if (!mesh.weights.empty()) mj["weights"] = mesh.weights;
  json extras = mesh.extras.is_null() ? json() : mesh.extras;
  if (!mesh.target_names.empty()) extras["targetNames"] = mesh.target_names;
  putExtras(mj, extras);
  return mj;
}

json nodeJson(const GltfNode& n) {
  json j = json::object();
  if (!n.name.empty()) j["name"] = n.name;
  if (n.mesh >= 0) j["mesh"] = n.mesh;
  if (n.translation != Vec3f::Zero())
    j["translation"] = {n.translation.x(), n.translation.y(), n.translation.z()};
  if (n.rotation.coeffs() != Eigen::Quaternionf::Identity().coeffs())
    j["rotation"] = {n.rotation.x(), n.rotation.y(), n.rotation.z(), n.rotation.w()};
  if (n.scale != Vec3f::Ones()) j["scale"] = {n.scale.x(), n.scale.y(), n.scale.z()};
  if (!n.children.empty()) j["children"] = n.children;
  if (!n.weights.empty()) j["weights"] = n.weights;
  putExtras(j, n.extras);
  return j;
}

// The nodes and the one scene of their roots, into doc.
void writeNodes(const GltfScene& scene, json& doc) {
  if (scene.nodes.empty()) return;
  json nodes = json::array();
  for (const GltfNode& n : scene.nodes) nodes.push_back(nodeJson(n));
  doc["nodes"] = std::move(nodes);
  json sc = {{"nodes", scene.roots}};
  putExtras(sc, scene.scene_extras);
  doc["scenes"] = json::array({std::move(sc)});
  doc["scene"] = 0;
}

json animationJson(const GltfAnimation& a, Builder& b) {
  json channels = json::array(), samplers = json::array();
  for (const GltfChannel& c : a.channels) {
    const int input = b.addFloat<1>(c.times.data(), c.times.size(), "SCALAR", true, 0);
    int output = -1;
    const char* path = "weights";
    switch (c.path) {
      case GltfPath::kWeights:
        output = b.addFloat<1>(c.values.data(), c.values.size(), "SCALAR", false, 0);
        break;
      case GltfPath::kRotation:
        output = b.addFloat<4>(c.values.data(), c.times.size(), "VEC4", false, 0);
        path = "rotation";
        break;
      case GltfPath::kTranslation:
        output = b.addFloat<3>(c.values.data(), c.times.size(), "VEC3", false, 0);
        path = "translation";
        break;
      case GltfPath::kScale:
        output = b.addFloat<3>(c.values.data(), c.times.size(), "VEC3", false, 0);
        path = "scale";
        break;
    }
    samplers.push_back(
        {{"input", input},
         {"output", output},
         {"interpolation", c.interpolation == GltfInterpolation::kStep ? "STEP" : "LINEAR"}});
    channels.push_back(
        {{"sampler", samplers.size() - 1}, {"target", {{"node", c.node}, {"path", path}}}});
  }
  json j = {{"channels", std::move(channels)}, {"samplers", std::move(samplers)}};
  if (!a.name.empty()) j["name"] = a.name;
  putExtras(j, a.extras);
  return j;
}

// The GLB container: 12-byte header, the JSON chunk padded with spaces, the binary chunk.
std::vector<uint8_t> glbContainer(std::string text, const std::vector<uint8_t>& bin) {
  while (text.size() % 4) text.push_back(' ');
  const uint32_t total = uint32_t(12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin.size()));
  std::vector<uint8_t> out;
  out.reserve(total);
  auto put32 = [&out](uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
  };
  put32(0x46546C67);  // "glTF"
  put32(2);
  put32(total);
  put32(uint32_t(text.size()));
  put32(0x4E4F534A);  // "JSON"
  out.insert(out.end(), text.begin(), text.end());
  if (!bin.empty()) {
    put32(uint32_t(bin.size()));
    put32(0x004E4942);  // "BIN\0"
    out.insert(out.end(), bin.begin(), bin.end());
  }
  return out;
}

}  // namespace

Expected<std::vector<uint8_t>> writeGlb(const GltfScene& scene, const GlbWriteOptions& options,
                                        GlbWriteStats* stats) {
  PH_RETURN_IF_ERROR(options.check());
  PH_RETURN_IF_ERROR(checkScene(scene));
  Builder b;
  json doc;
  doc["asset"] = {{"version", "2.0"}, {"generator", scene.generator}};
  if (!scene.copyright.empty()) doc["asset"]["copyright"] = scene.copyright;
  putExtras(doc["asset"], scene.asset_extras);
  // Binary data goes in this order: images, mesh attributes and targets, animations.
  writeImages(scene, b, doc);
  if (!scene.materials.empty()) {
    json mats = json::array();
    for (const GltfMaterial& m : scene.materials) mats.push_back(materialJson(m));
    doc["materials"] = std::move(mats);
  }
  if (!scene.meshes.empty()) {
    json meshes = json::array();
    for (const GltfMesh& mesh : scene.meshes) meshes.push_back(meshJson(mesh, options, b));
    doc["meshes"] = std::move(meshes);
  }
  writeNodes(scene, doc);
  if (!scene.animations.empty()) {
    json anims = json::array();
    for (const GltfAnimation& a : scene.animations) anims.push_back(animationJson(a, b));
    doc["animations"] = std::move(anims);
  }
  while (b.bin.size() % 4) b.bin.push_back(0);
  if (!b.bin.empty()) doc["buffers"] = json::array({{{"byteLength", b.bin.size()}}});
  if (!b.buffer_views.empty()) doc["bufferViews"] = std::move(b.buffer_views);
  if (!b.accessors.empty()) doc["accessors"] = std::move(b.accessors);
  std::vector<uint8_t> out = glbContainer(doc.dump(), b.bin);
  if (stats) {
    *stats = b.stats;
    stats->json_bytes = out.size() - 12 - 8 - (b.bin.empty() ? 0 : 8 + b.bin.size());
    stats->binary_bytes = b.bin.size();
  }
  return out;
}

Status writeGlbFile(const GltfScene& scene, const std::filesystem::path& path,
                    const GlbWriteOptions& options) {
  auto bytes = writeGlb(scene, options);
  if (!bytes.ok()) return bytes.error();
  std::ofstream f(path, std::ios::binary);
  if (!f) return makeError(ErrorCode::kIoError, "cannot write " + path.string());
  f.write(reinterpret_cast<const char*>(bytes->data()), std::streamsize(bytes->size()));
  if (!f) return makeError(ErrorCode::kIoError, "write failed: " + path.string());
  return {};
}

}  // namespace ph
