#include "gltf/gltf_mesh.h"

#include <cstring>
#include <map>
#include <tuple>
#include <unordered_map>

namespace ph {

namespace {

Error meshError(const std::string& what) { return makeError(ErrorCode::kInvalidMesh, what); }

// Bit pattern of a float pair, so seams split on exact UV identity.
uint64_t uvKey(const Vec2f& uv) {
  uint32_t a, b;
  std::memcpy(&a, &uv.x(), 4);
  std::memcpy(&b, &uv.y(), 4);
  return (uint64_t(a) << 32) | b;
}

struct PosKey {
  uint32_t x, y, z;
  bool operator<(const PosKey& o) const { return std::tie(x, y, z) < std::tie(o.x, o.y, o.z); }
};
PosKey posKey(const Vec3f& p) {
  PosKey k;
  std::memcpy(&k.x, &p.x(), 4);
  std::memcpy(&k.y, &p.y(), 4);
  std::memcpy(&k.z, &p.z(), 4);
  return k;
}

}  // namespace

Status MeshToGltfOptions::check() const {
  for (int m : part_materials)
    if (m < -1) return makeError(ErrorCode::kInvalidArgument, "part material index must be >= -1");
  return {};
}

std::vector<Vec3f> expandToPrimitive(std::span<const Vec3f> per_mesh_vertex,
                                     std::span<const int> mesh_vertex) {
  std::vector<Vec3f> out(mesh_vertex.size());
  for (size_t i = 0; i < mesh_vertex.size(); ++i) out[i] = per_mesh_vertex[mesh_vertex[i]];
  return out;
}

Expected<GltfMesh> meshToGltf(const Mesh& mesh, std::string name, const MeshToGltfOptions& options,
                              std::span<const MeshMorphTarget> targets,
                              std::vector<std::vector<int>>* primitive_mesh_vertex) {
  PH_RETURN_IF_ERROR(options.check());
  const int nv = mesh.numVertices();
  if (nv == 0 || mesh.numFaces() == 0) return meshError("cannot export an empty mesh");
  for (const MeshMorphTarget& t : targets)
    if (int(t.position_deltas.size()) != nv ||
        (!t.normal_deltas.empty() && int(t.normal_deltas.size()) != nv))
      return meshError("morph target '" + t.name + "' is not one delta per mesh vertex");
  for (const MeshMorphTarget& t : targets)
    if (t.normal_deltas.empty() != targets[0].normal_deltas.empty())
      return meshError("morph targets must all have normal deltas or none");

  const auto pos = mesh.positions();
  const auto tris = mesh.triangles();
  const auto uvs = mesh.cornerUvs();
  const auto parts = mesh.faceParts();
  const std::vector<Vec3f> normals = options.normals ? mesh.vertexNormals() : std::vector<Vec3f>();
  GltfMesh out;
  out.name = std::move(name);
  for (const MeshMorphTarget& t : targets) out.target_names.push_back(t.name);
  if (!targets.empty()) out.weights.assign(targets.size(), 0.0f);
  if (primitive_mesh_vertex) primitive_mesh_vertex->clear();

  for (int part = 0; part < int(mesh.partNames().size()); ++part) {
    GltfPrimitive prim;
    std::vector<int> mesh_vertex;
    // Per mesh vertex: the glTF vertices made for it so far, keyed by UV.
    std::unordered_map<int, std::vector<std::pair<uint64_t, uint32_t>>> made;
    for (size_t f = 0; f < tris.size(); ++f) {
      if ((parts.empty() ? 0 : parts[f]) != part) continue;
      for (int k = 0; k < 3; ++k) {
        const int v = tris[f][k];
        const Vec2f uv = uvs.empty() ? Vec2f::Zero() : uvs[3 * f + k];
        const uint64_t key = uvKey(uv);
        auto& list = made[v];
        uint32_t index = UINT32_MAX;
        for (const auto& [kk, idx] : list)
          if (kk == key) index = idx;
        if (index == UINT32_MAX) {
          index = uint32_t(mesh_vertex.size());
          list.emplace_back(key, index);
          mesh_vertex.push_back(v);
          prim.positions.push_back(pos[v]);
          if (options.normals) prim.normals.push_back(normals[v]);
          if (!uvs.empty()) prim.uvs.emplace_back(uv.x(), 1.0f - uv.y());
        }
        prim.indices.push_back(index);
      }
    }
    if (prim.indices.empty()) continue;
    prim.material = part < int(options.part_materials.size()) ? options.part_materials[part] : -1;
    prim.extras = {{"part", mesh.partNames()[part]}};
    if (options.vertex_ids) prim.vertex_ids = mesh_vertex;
    for (const MeshMorphTarget& t : targets) {
      GltfMorphTarget gt;
      gt.position_deltas = expandToPrimitive(t.position_deltas, mesh_vertex);
      if (!t.normal_deltas.empty())
        gt.normal_deltas = expandToPrimitive(t.normal_deltas, mesh_vertex);
      prim.targets.push_back(std::move(gt));
    }
    out.primitives.push_back(std::move(prim));
    if (primitive_mesh_vertex) primitive_mesh_vertex->push_back(std::move(mesh_vertex));
  }
  return out;
}

Expected<MeshFromGltf> meshFromGltf(const GltfMesh& mesh, std::span<const GltfMaterial> materials) {
  if (mesh.primitives.empty()) return meshError("glTF mesh '" + mesh.name + "' has no primitives");
  bool have_ids = true;
  for (const GltfPrimitive& p : mesh.primitives) have_ids = have_ids && !p.vertex_ids.empty();
  MeshFromGltf out;
  std::vector<Vec3f> positions;
  std::map<int, int> id_to_vertex;
  std::map<PosKey, int> pos_to_vertex;
  std::vector<Vec3i> tris;
  std::vector<Vec2f> corner_uvs;
  std::vector<std::string> part_names;
  std::vector<int> face_parts;
  const size_t nt = mesh.primitives[0].targets.size();
  std::vector<std::vector<Vec3f>> pos_deltas(nt), nrm_deltas(nt);
  bool has_uvs = true, has_normal_deltas = nt > 0;
  for (const GltfPrimitive& p : mesh.primitives) {
    has_uvs = has_uvs && !p.uvs.empty();
    if (p.targets.size() != nt) return meshError("glTF primitives differ in morph target count");
    for (const GltfMorphTarget& t : p.targets)
      has_normal_deltas = has_normal_deltas && !t.normal_deltas.empty();
  }

  for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
    const GltfPrimitive& p = mesh.primitives[pi];
    std::string part;
    if (p.extras.is_object() && p.extras.contains("part") && p.extras["part"].is_string())
      part = p.extras["part"].get<std::string>();
    else if (p.material >= 0 && p.material < int(materials.size()) &&
             !materials[p.material].name.empty())
      part = materials[p.material].name;
    else
      part = "part" + std::to_string(pi);
    int part_index = -1;
    for (size_t i = 0; i < part_names.size(); ++i)
      if (part_names[i] == part) part_index = int(i);
    if (part_index < 0) {
      part_index = int(part_names.size());
      part_names.push_back(part);
      out.part_materials.push_back(p.material);
    }
    std::vector<int> map(p.positions.size());
    for (size_t v = 0; v < p.positions.size(); ++v) {
      int* slot = have_ids ? &id_to_vertex.try_emplace(p.vertex_ids[v], -1).first->second
                           : &pos_to_vertex.try_emplace(posKey(p.positions[v]), -1).first->second;
      if (*slot < 0) {
        *slot = int(positions.size());
        positions.push_back(p.positions[v]);
        for (size_t t = 0; t < nt; ++t) {
          pos_deltas[t].push_back(p.targets[t].position_deltas[v]);
          if (has_normal_deltas) nrm_deltas[t].push_back(p.targets[t].normal_deltas[v]);
        }
      }
      map[v] = *slot;
    }
    for (size_t i = 0; i + 2 < p.indices.size(); i += 3) {
      const Vec3i t(map[p.indices[i]], map[p.indices[i + 1]], map[p.indices[i + 2]]);
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;  // welded away
      tris.push_back(t);
      face_parts.push_back(part_index);
      if (has_uvs)
        for (int k = 0; k < 3; ++k) {
          const Vec2f& uv = p.uvs[p.indices[i + k]];
          corner_uvs.emplace_back(uv.x(), 1.0f - uv.y());
        }
    }
    out.primitive_mesh_vertex.push_back(std::move(map));
  }
  if (have_ids) {
    // Ids are the original vertex numbers: keep that order when it is a permutation.
    bool dense =
        !id_to_vertex.empty() && id_to_vertex.rbegin()->first == int(id_to_vertex.size()) - 1;
    if (dense) {
      std::vector<int> remap(positions.size());
      for (const auto& [id, v] : id_to_vertex) remap[v] = id;
      std::vector<Vec3f> p2(positions.size());
      for (size_t v = 0; v < positions.size(); ++v) p2[remap[v]] = positions[v];
      positions = std::move(p2);
      for (size_t t = 0; t < nt; ++t) {
        std::vector<Vec3f> d(positions.size()), n(has_normal_deltas ? positions.size() : 0);
        for (size_t v = 0; v < positions.size(); ++v) {
          d[remap[v]] = pos_deltas[t][v];
          if (has_normal_deltas) n[remap[v]] = nrm_deltas[t][v];
        }
        pos_deltas[t] = std::move(d);
        nrm_deltas[t] = std::move(n);
      }
      for (Vec3i& t : tris)
        for (int k = 0; k < 3; ++k) t[k] = remap[t[k]];
      for (auto& map : out.primitive_mesh_vertex)
        for (int& v : map) v = remap[v];
    }
  }
  auto created = Mesh::create(std::move(positions), std::move(tris), std::move(corner_uvs));
  if (!created.ok()) return created.error();
  out.mesh = std::move(created).value();
  out.mesh.setFaceParts(std::move(part_names), std::move(face_parts));
  for (size_t t = 0; t < nt; ++t) {
    MeshMorphTarget mt;
    mt.name = t < mesh.target_names.size() ? mesh.target_names[t] : "target" + std::to_string(t);
    mt.position_deltas = std::move(pos_deltas[t]);
    if (has_normal_deltas) mt.normal_deltas = std::move(nrm_deltas[t]);
    out.targets.push_back(std::move(mt));
  }
  return out;
}

}  // namespace ph

namespace ph {

namespace {

Eigen::Affine3f nodeLocal(const GltfNode& n) {
  Eigen::Affine3f t = Eigen::Affine3f::Identity();
  t.translate(n.translation);
  t.rotate(n.rotation);
  t.scale(n.scale);
  return t;
}

}  // namespace

Expected<FlatScene> flattenScene(const GltfScene& scene, bool apply_default_weights) {
  FlatScene out;
  ImageReadOptions read;
  read.min_dimension = 1;
  read.channels = 3;
  for (const GltfImage& im : scene.images) {
    auto decoded = decodeImage(im.bytes, read);
    if (!decoded.ok()) return decoded.error();
    out.images.push_back(std::move(decoded).value());
  }
  // (mesh, world transform, node) instances.
  struct Instance {
    int mesh;
    Eigen::Affine3f world;
    const GltfNode* node;
  };
  std::vector<Instance> instances;
  const int nn = int(scene.nodes.size());
  std::vector<int> roots = scene.roots;
  if (roots.empty()) {
    std::vector<bool> child(nn, false);
    for (const GltfNode& n : scene.nodes)
      for (int c : n.children)
        if (c >= 0 && c < nn) child[c] = true;
    for (int i = 0; i < nn; ++i)
      if (!child[i]) roots.push_back(i);
  }
  std::vector<std::pair<int, Eigen::Affine3f>> stack;
  for (int r : roots)
    if (r >= 0 && r < nn) stack.emplace_back(r, Eigen::Affine3f::Identity());
  int visited = 0;
  while (!stack.empty() && visited <= nn) {  // the bound stops malformed cycles
    auto [i, parent] = stack.back();
    stack.pop_back();
    ++visited;
    const GltfNode& n = scene.nodes[i];
    const Eigen::Affine3f world = parent * nodeLocal(n);
    if (n.mesh >= 0 && n.mesh < int(scene.meshes.size())) instances.push_back({n.mesh, world, &n});
    for (int c : n.children)
      if (c >= 0 && c < nn) stack.emplace_back(c, world);
  }
  if (scene.nodes.empty())
    for (int m = 0; m < int(scene.meshes.size()); ++m)
      instances.push_back({m, Eigen::Affine3f::Identity(), nullptr});

  std::vector<Vec3f> positions;
  std::vector<Vec3i> tris;
  std::vector<Vec2f> uvs;
  std::vector<std::string> names;
  std::vector<int> face_parts;
  for (const Instance& inst : instances) {
    const GltfMesh& mesh = scene.meshes[inst.mesh];
    std::vector<float> weights = mesh.weights;
    if (inst.node && !inst.node->weights.empty()) weights = inst.node->weights;
    for (const GltfPrimitive& p : mesh.primitives) {
      const int base = int(positions.size());
      for (size_t v = 0; v < p.positions.size(); ++v) {
        Vec3f q = p.positions[v];
        if (apply_default_weights)
          for (size_t t = 0; t < p.targets.size() && t < weights.size(); ++t)
            if (weights[t] != 0) q += weights[t] * p.targets[t].position_deltas[v];
        positions.push_back(inst.world * q);
      }
      const int part = int(names.size());
      std::string name;
      if (p.extras.is_object() && p.extras.contains("part") && p.extras["part"].is_string())
        name = p.extras["part"].get<std::string>();
      else if (p.material >= 0 && p.material < int(scene.materials.size()))
        name = scene.materials[p.material].name;
      if (name.empty()) name = "prim" + std::to_string(part);
      names.push_back(name);
      int image = -1;
      Vec3f color(0.8f, 0.8f, 0.8f);
      if (p.material >= 0 && p.material < int(scene.materials.size())) {
        const GltfMaterial& m = scene.materials[p.material];
        image = m.base_color_image;
        color = m.base_color_factor.head<3>();
      }
      if (p.uvs.empty()) image = -1;
      out.part_image.push_back(image);
      out.part_color.push_back(color);
      for (size_t i = 0; i + 2 < p.indices.size(); i += 3) {
        const Vec3i t(base + int(p.indices[i]), base + int(p.indices[i + 1]),
                      base + int(p.indices[i + 2]));
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
        tris.push_back(t);
        face_parts.push_back(part);
        for (int k = 0; k < 3; ++k) {
          const uint32_t v = p.indices[i + k];
          uvs.push_back(p.uvs.empty() ? Vec2f(0, 0) : Vec2f(p.uvs[v].x(), 1.0f - p.uvs[v].y()));
        }
      }
    }
  }
  if (tris.empty()) return meshError("the glTF scene has no triangles to render");
  auto created = Mesh::create(std::move(positions), std::move(tris), std::move(uvs));
  if (!created.ok()) return created.error();
  out.mesh = std::move(created).value();
  out.mesh.setFaceParts(std::move(names), std::move(face_parts));
  return out;
}

}  // namespace ph
