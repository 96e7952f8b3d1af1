// GLB reader: tinygltf (Debian's shared libtinygltf) parses, this file maps its model onto
// GltfScene. Images are kept encoded: a pass-through image loader stops tinygltf decoding them.

#include <tiny_gltf.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <map>

#include "gltf/gltf_scene.h"

namespace ph {

namespace {

using nlohmann::json;

Error parseError(const std::string& what) {
  return makeError(ErrorCode::kParseError, "glTF: " + what);
}
Error meshError(const std::string& what) {
  return makeError(ErrorCode::kInvalidMesh, "glTF: " + what);
}

bool keepEncoded(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                 const unsigned char*, int, void*) {
  return true;  // bytes stay in their bufferView; readGlb copies them
}

json extrasOf(const std::string& text) {
  if (text.empty()) return json();
  return json::parse(text, nullptr, /*allow_exceptions=*/false);
}

float normalizedComponent(const uint8_t* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? *p / 255.0f : float(*p);
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const float v = float(int8_t(*p));
      return normalized ? std::max(v / 127.0f, -1.0f) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0f : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0f, -1.0f) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return float(v);
    }
  }
  return 0.0f;
}

uint32_t indexComponent(const uint8_t* p, int type) {
  if (type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) return *p;
  if (type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
    uint16_t v;
    std::memcpy(&v, p, 2);
    return v;
  }
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

// Bytes of a bufferView from `offset` for `count` elements of `elem` bytes at `stride`.
Expected<const uint8_t*> viewData(const tinygltf::Model& m, int view, size_t offset, size_t count,
                                  size_t elem, size_t stride) {
  if (view < 0 || view >= int(m.bufferViews.size()))
    return parseError("bufferView index out of range");
  const tinygltf::BufferView& bv = m.bufferViews[view];
  if (bv.buffer < 0 || bv.buffer >= int(m.buffers.size()))
    return parseError("buffer index out of range");
  const auto& data = m.buffers[bv.buffer].data;
  const size_t need = count == 0 ? 0 : offset + (count - 1) * stride + elem;
  if (bv.byteOffset + bv.byteLength > data.size() || need > bv.byteLength)
    return parseError("accessor reads past its bufferView");
  return data.data() + bv.byteOffset + offset;
}

// Accessor as #count * ncomp floats (dense, sparse applied).
Expected<std::vector<float>> readFloats(const tinygltf::Model& m, int index, int ncomp) {
  if (index < 0 || index >= int(m.accessors.size()))
    return parseError("accessor index out of range");
  const tinygltf::Accessor& a = m.accessors[index];
  if (tinygltf::GetNumComponentsInType(uint32_t(a.type)) != ncomp)
    return parseError("accessor has " +
                      std::to_string(tinygltf::GetNumComponentsInType(uint32_t(a.type))) +
                      " components, expected " + std::to_string(ncomp));
  const int csize = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
  if (csize <= 0) return parseError("bad accessor component type");
  std::vector<float> out(a.count * size_t(ncomp), 0.0f);
  const size_t elem = size_t(csize) * ncomp;
  if (a.bufferView >= 0) {
    const tinygltf::BufferView& bv = m.bufferViews.at(a.bufferView);
    const size_t stride = bv.byteStride ? bv.byteStride : elem;
    auto p = viewData(m, a.bufferView, a.byteOffset, a.count, elem, stride);
    if (!p.ok()) return p.error();
    for (size_t i = 0; i < a.count; ++i)
      for (int c = 0; c < ncomp; ++c)
        out[i * ncomp + c] =
            normalizedComponent(*p + i * stride + size_t(c) * csize, a.componentType, a.normalized);
  }
  if (a.sparse.isSparse) {
    const size_t n = size_t(a.sparse.count);
    const int isize = tinygltf::GetComponentSizeInBytes(uint32_t(a.sparse.indices.componentType));
    if (isize <= 0) return parseError("bad sparse index type");
    auto ip =
        viewData(m, a.sparse.indices.bufferView, a.sparse.indices.byteOffset, n, isize, isize);
    if (!ip.ok()) return ip.error();
    auto vp = viewData(m, a.sparse.values.bufferView, a.sparse.values.byteOffset, n, elem, elem);
    if (!vp.ok()) return vp.error();
    for (size_t i = 0; i < n; ++i) {
      const uint32_t at = indexComponent(*ip + i * isize, a.sparse.indices.componentType);
      if (at >= a.count) return parseError("sparse index out of range");
      for (int c = 0; c < ncomp; ++c)
        out[at * ncomp + c] =
            normalizedComponent(*vp + i * elem + size_t(c) * csize, a.componentType, a.normalized);
    }
  }
  return out;
}

Expected<std::vector<uint32_t>> readIndices(const tinygltf::Model& m, int index) {
  if (index < 0 || index >= int(m.accessors.size()))
    return parseError("index accessor out of range");
  const tinygltf::Accessor& a = m.accessors[index];
  const int csize = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
  if (a.type != TINYGLTF_TYPE_SCALAR || a.bufferView < 0 || csize <= 0 || a.sparse.isSparse)
    return parseError("unsupported index accessor");
  const tinygltf::BufferView& bv = m.bufferViews.at(a.bufferView);
  const size_t stride = bv.byteStride ? bv.byteStride : size_t(csize);
  auto p = viewData(m, a.bufferView, a.byteOffset, a.count, csize, stride);
  if (!p.ok()) return p.error();
  std::vector<uint32_t> out(a.count);
  for (size_t i = 0; i < a.count; ++i) out[i] = indexComponent(*p + i * stride, a.componentType);
  return out;
}

std::vector<Vec3f> toVec3(const std::vector<float>& f) {
  std::vector<Vec3f> v(f.size() / 3);
  for (size_t i = 0; i < v.size(); ++i) v[i] = Vec3f(f[3 * i], f[3 * i + 1], f[3 * i + 2]);
  return v;
}

Expected<std::vector<GltfImage>> convertImages(const tinygltf::Model& m) {
  std::vector<GltfImage> images;
  for (const tinygltf::Image& im : m.images) {
    GltfImage out;
    out.name = im.name;
    out.mime_type = im.mimeType;
    if (im.bufferView < 0)
      return parseError("image '" + im.name + "' is not embedded in a bufferView");
    const tinygltf::BufferView& bv = m.bufferViews.at(im.bufferView);
    auto p = viewData(m, im.bufferView, 0, 1, bv.byteLength, bv.byteLength);
    if (!p.ok()) return p.error();
    out.bytes.assign(*p, *p + bv.byteLength);
    images.push_back(std::move(out));
  }
  return images;
}

GltfMaterial convertMaterial(const tinygltf::Model& m, const tinygltf::Material& mat) {
  GltfMaterial out;
  out.name = mat.name;
  const auto& pbr = mat.pbrMetallicRoughness;
  for (int c = 0; c < 4 && c < int(pbr.baseColorFactor.size()); ++c)
    out.base_color_factor[c] = float(pbr.baseColorFactor[c]);
  if (pbr.baseColorTexture.index >= 0 && pbr.baseColorTexture.index < int(m.textures.size()))
    out.base_color_image = m.textures[pbr.baseColorTexture.index].source;
  out.metallic = float(pbr.metallicFactor);
  out.roughness = float(pbr.roughnessFactor);
  out.double_sided = mat.doubleSided;
  out.alpha_mode = mat.alphaMode == "MASK"    ? GltfAlphaMode::kMask
                   : mat.alphaMode == "BLEND" ? GltfAlphaMode::kBlend
                                              : GltfAlphaMode::kOpaque;
  out.alpha_cutoff = float(mat.alphaCutoff);
  out.extras = extrasOf(mat.extras_json_string);
  return out;
}

// NORMAL, TEXCOORD_0 and _VERTEX_ID of a primitive whose positions are read.
Status readOptionalAttributes(const tinygltf::Model& m, const tinygltf::Primitive& p,
                              GltfPrimitive* gp) {
  const size_t nv = gp->positions.size();
  if (auto it = p.attributes.find("NORMAL"); it != p.attributes.end()) {
    auto n = readFloats(m, it->second, 3);
    if (!n.ok()) return n.error();
    gp->normals = toVec3(*n);
  }
  if (auto it = p.attributes.find("TEXCOORD_0"); it != p.attributes.end()) {
    auto t = readFloats(m, it->second, 2);
    if (!t.ok()) return t.error();
    gp->uvs.resize(t->size() / 2);
    for (size_t i = 0; i < gp->uvs.size(); ++i) gp->uvs[i] = Vec2f((*t)[2 * i], (*t)[2 * i + 1]);
  }
  if (auto it = p.attributes.find("_VERTEX_ID"); it != p.attributes.end()) {
    auto ids = readFloats(m, it->second, 1);
    if (!ids.ok()) return ids.error();
    gp->vertex_ids.reserve(ids->size());
    for (float f : *ids) {
      if (!(f >= 0 && f < float(1 << 24))) return meshError("bad _VERTEX_ID");
      gp->vertex_ids.push_back(int(f));
    }
    if (gp->vertex_ids.size() != nv) return meshError("_VERTEX_ID count differs from vertex count");
  }
  return {};
}

Expected<GltfMorphTarget> readMorphTarget(const tinygltf::Model& m,
                                          const std::map<std::string, int>& t, size_t nv,
                                          const std::string& mesh_name) {
  GltfMorphTarget gt;
  if (auto it = t.find("POSITION"); it != t.end()) {
    auto d = readFloats(m, it->second, 3);
    if (!d.ok()) return d.error();
    gt.position_deltas = toVec3(*d);
  } else {
    gt.position_deltas.assign(nv, Vec3f::Zero());
  }
  if (auto it = t.find("NORMAL"); it != t.end()) {
    auto d = readFloats(m, it->second, 3);
    if (!d.ok()) return d.error();
    gt.normal_deltas = toVec3(*d);
  }
  if (gt.position_deltas.size() != nv ||
      (!gt.normal_deltas.empty() && gt.normal_deltas.size() != nv))
    return meshError("mesh '" + mesh_name + "': morph target size differs from vertex count");
  return gt;
}

Expected<GltfPrimitive> convertPrimitive(const tinygltf::Model& m, const tinygltf::Primitive& p,
                                         const std::string& mesh_name) {
  if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != -1)
    return meshError("mesh '" + mesh_name + "' has a non-triangle primitive");
  GltfPrimitive gp;
  auto pos_it = p.attributes.find("POSITION");
  if (pos_it == p.attributes.end()) return meshError("primitive without POSITION");
  auto pos = readFloats(m, pos_it->second, 3);
  if (!pos.ok()) return pos.error();
  gp.positions = toVec3(*pos);
  const size_t nv = gp.positions.size();
  PH_RETURN_IF_ERROR(readOptionalAttributes(m, p, &gp));
  if (p.indices >= 0) {
    auto idx = readIndices(m, p.indices);
    if (!idx.ok()) return idx.error();
    gp.indices = std::move(idx).value();
  } else {
    gp.indices.resize(nv);
    for (size_t i = 0; i < nv; ++i) gp.indices[i] = uint32_t(i);
  }
  if ((!gp.normals.empty() && gp.normals.size() != nv) ||
      (!gp.uvs.empty() && gp.uvs.size() != nv) || gp.indices.size() % 3)
    return meshError("mesh '" + mesh_name + "': inconsistent attribute counts");
  for (uint32_t i : gp.indices)
    if (i >= nv) return meshError("mesh '" + mesh_name + "': index out of range");
  for (const auto& t : p.targets) {
    auto gt = readMorphTarget(m, t, nv, mesh_name);
    if (!gt.ok()) return gt.error();
    gp.targets.push_back(std::move(*gt));
  }
  gp.material = p.material;
  gp.extras = extrasOf(p.extras_json_string);
  return gp;
}

Expected<GltfMesh> convertMesh(const tinygltf::Model& m, const tinygltf::Mesh& mesh) {
  GltfMesh out;
  out.name = mesh.name;
  out.weights.assign(mesh.weights.begin(), mesh.weights.end());
  out.extras = extrasOf(mesh.extras_json_string);
  if (out.extras.is_object() && out.extras.contains("targetNames") &&
      out.extras["targetNames"].is_array()) {
    for (const json& n : out.extras["targetNames"])
      out.target_names.push_back(n.is_string() ? n.get<std::string>() : std::string());
    out.extras.erase("targetNames");
    if (out.extras.empty()) out.extras = json();
  }
  for (const tinygltf::Primitive& p : mesh.primitives) {
    auto gp = convertPrimitive(m, p, mesh.name);
    if (!gp.ok()) return gp.error();
    out.primitives.push_back(std::move(*gp));
  }
  return out;
}

GltfNode convertNode(const tinygltf::Node& n) {
  GltfNode out;
  out.name = n.name;
  out.mesh = n.mesh;
  out.children = n.children;
  out.weights.assign(n.weights.begin(), n.weights.end());
  if (n.matrix.size() == 16) {
    Mat4f t;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) t(r, c) = float(n.matrix[c * 4 + r]);  // column-major
    out.translation = t.block<3, 1>(0, 3);
    Mat3f l = t.block<3, 3>(0, 0);
    for (int c = 0; c < 3; ++c) out.scale[c] = l.col(c).norm();
    for (int c = 0; c < 3; ++c)
      if (out.scale[c] > 0) l.col(c) /= out.scale[c];
    out.rotation = Eigen::Quaternionf(l).normalized();
  }
  if (n.translation.size() == 3)
    out.translation =
        Vec3f(float(n.translation[0]), float(n.translation[1]), float(n.translation[2]));
  if (n.rotation.size() == 4)
    out.rotation = Eigen::Quaternionf(float(n.rotation[3]), float(n.rotation[0]),
                                      float(n.rotation[1]), float(n.rotation[2]));
  if (n.scale.size() == 3)
    out.scale = Vec3f(float(n.scale[0]), float(n.scale[1]), float(n.scale[2]));
  out.extras = extrasOf(n.extras_json_string);
  return out;
}

// One channel; false in *known for an extension's target path (skipped).
Expected<GltfChannel> convertChannel(const tinygltf::Model& m, const tinygltf::Animation& a,
                                     const tinygltf::AnimationChannel& c, bool* known) {
  *known = true;
  if (c.sampler < 0 || c.sampler >= int(a.samplers.size()))
    return parseError("animation sampler out of range");
  const tinygltf::AnimationSampler& smp = a.samplers[c.sampler];
  GltfChannel gc;
  gc.node = c.target_node;
  int width = 1;
  if (c.target_path == "weights") {
    gc.path = GltfPath::kWeights;
  } else if (c.target_path == "rotation") {
    gc.path = GltfPath::kRotation;
    width = 4;
  } else if (c.target_path == "translation") {
    gc.path = GltfPath::kTranslation;
    width = 3;
  } else if (c.target_path == "scale") {
    gc.path = GltfPath::kScale;
    width = 3;
  } else {
    *known = false;
    return gc;
  }
  if (smp.interpolation == "CUBICSPLINE")
    return parseError("CUBICSPLINE animation is not supported");
  gc.interpolation =
      smp.interpolation == "STEP" ? GltfInterpolation::kStep : GltfInterpolation::kLinear;
  auto t = readFloats(m, smp.input, 1);
  if (!t.ok()) return t.error();
  auto v = readFloats(m, smp.output, width);
  if (!v.ok()) return v.error();
  gc.times = std::move(t).value();
  gc.values = std::move(v).value();
  return gc;
}

Expected<GltfAnimation> convertAnimation(const tinygltf::Model& m, const tinygltf::Animation& a) {
  GltfAnimation out;
  out.name = a.name;
  out.extras = extrasOf(a.extras_json_string);
  for (const tinygltf::AnimationChannel& c : a.channels) {
    bool known = true;
    auto gc = convertChannel(m, a, c, &known);
    if (!gc.ok()) return gc.error();
    if (known) out.channels.push_back(std::move(*gc));
  }
  return out;
}

Expected<GltfScene> convert(const tinygltf::Model& m) {
  GltfScene s;
  s.generator = m.asset.generator;
  s.copyright = m.asset.copyright;
  s.asset_extras = extrasOf(m.asset.extras_json_string);
  auto images = convertImages(m);
  if (!images.ok()) return images.error();
  s.images = std::move(*images);
  for (const tinygltf::Material& mat : m.materials) s.materials.push_back(convertMaterial(m, mat));
  for (const tinygltf::Mesh& mesh : m.meshes) {
    auto out = convertMesh(m, mesh);
    if (!out.ok()) return out.error();
    s.meshes.push_back(std::move(*out));
  }
  for (const tinygltf::Node& n : m.nodes) s.nodes.push_back(convertNode(n));
  if (!m.scenes.empty()) {
    const tinygltf::Scene& sc =
        m.scenes[m.defaultScene >= 0 && m.defaultScene < int(m.scenes.size()) ? m.defaultScene : 0];
    s.roots = sc.nodes;
    s.scene_extras = extrasOf(sc.extras_json_string);
  }
  for (const tinygltf::Animation& a : m.animations) {
    auto out = convertAnimation(m, a);
    if (!out.ok()) return out.error();
    s.animations.push_back(std::move(*out));
  }
  return s;
}

}  // namespace

Expected<GltfScene> readGlb(std::span<const uint8_t> bytes) {
  if (bytes.size() < 12) return parseError("file too short to be glTF");
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&keepEncoded, nullptr);
  loader.SetStoreOriginalJSONForExtrasAndExtensions(true);
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  if (std::memcmp(bytes.data(), "glTF", 4) == 0) {
    ok = loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), unsigned(bytes.size()));
  } else {
    ok =
        loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes.data()),
                                   unsigned(bytes.size()), "");
  }
  if (!ok) return parseError(err.empty() ? "cannot parse" : err);
  return convert(model);
}

Expected<GltfScene> readGlbFile(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return makeError(ErrorCode::kIoError, "cannot open " + path.string());
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return readGlb(bytes);
}

}  // namespace ph
