#include "rig/rig_gltf.h"

#include <algorithm>
#include <map>

#include "gltf/gltf_mesh.h"

namespace ph::rig {

using json = nlohmann::json;

Status RigGltfOptions::check() const {
  if (jpeg_quality < 1 || jpeg_quality > 100)
    return makeError(ErrorCode::kInvalidArgument, "jpeg_quality must be in 1..100");
  return Status::success();
}

namespace {

// The faces of `parts` as their own mesh; `old_index` receives the source vertex of each new
// vertex.
Expected<Mesh> subMesh(const Mesh& mesh, const std::vector<int>& part_ids,
                       std::vector<int>* old_index) {
  const auto tris = mesh.triangles();
  const auto fparts = mesh.faceParts();
  const auto uvs = mesh.cornerUvs();
  std::vector<int> remap(size_t(mesh.numVertices()), -1);
  std::vector<Vec3f> pos;
  std::vector<Vec3i> t;
  std::vector<Vec2f> cuv;
  std::vector<int> fp;
  std::map<int, int> part_remap;
  std::vector<std::string> names;
  old_index->clear();
  for (size_t f = 0; f < tris.size(); ++f) {
    const int part = fparts.empty() ? 0 : fparts[f];
    if (std::find(part_ids.begin(), part_ids.end(), part) == part_ids.end()) continue;
    Vec3i tri;
    for (int k = 0; k < 3; ++k) {
      const int v = tris[f][k];
      if (remap[size_t(v)] < 0) {
        remap[size_t(v)] = int(pos.size());
        pos.push_back(mesh.positions()[size_t(v)]);
        old_index->push_back(v);
      }
      tri[k] = remap[size_t(v)];
      if (!uvs.empty()) cuv.push_back(uvs[3 * f + size_t(k)]);
    }
    t.push_back(tri);
    auto [it, fresh] = part_remap.try_emplace(part, int(names.size()));
    if (fresh) names.push_back(mesh.partNames()[size_t(part)]);
    fp.push_back(it->second);
  }
  auto sub = Mesh::create(std::move(pos), std::move(t), std::move(cuv));
  if (!sub) return sub.error();
  sub->setFaceParts(std::move(names), std::move(fp));
  return sub;
}

json vec(const Vec3f& v) { return json::array({v.x(), v.y(), v.z()}); }

json fapVectorJson(const FapVector& f) {
  json a = json::array();
  for (float x : f.v) a.push_back(x);
  return a;
}

std::string_view meshName(RigMesh m) {
  return m == RigMesh::kFace ? "face" : m == RigMesh::kEyeL ? "eye_l" : "eye_r";
}

}  // namespace

json rigExtras(const FaceRig& rig, const std::vector<std::string>& face_target_names) {
  json j;
  j["version"] = 1;
  j["numbering"] = "MPEG-4 (ISO/IEC 14496-2): FAP 1 viseme, FAP 2 expression, 3..68 low level";
  j["weight_rule"] = "morph weight = FAP value / amplitude; node angle = value * 1e-5 rad";
  j["blend_formulas"] = {{"viseme", "(v1 * b + v2 * (100 - b)) / 100, b in 0..100"},
                         {"expression", "(e1 * s1 + e2 * s2) / 100, s1, s2 in 0..100"}};
  json table = json::array();
  for (const FapInfo& f : fapTable())
    table.push_back({{"fap", f.number},
                     {"name", f.name},
                     {"unit", fapUnitName(f.unit)},
                     {"bidirectional", f.bidirectional},
                     {"direction", fapDirectionName(f.direction)},
                     {"group", f.group},
                     {"fdp", f.fdp},
                     {"realisation", fapRealisationName(f.realisation)},
                     {"description", f.description}});
  j["fap_table"] = table;
  const Fapu& u = rig.fapu;
  j["fapu"] = {{"ES0", u.es0},
               {"IRISD0", u.irisd0},
               {"ENS0", u.ens0},
               {"MNS0", u.mns0},
               {"MW0", u.mw0},
               {"ES", u.es0 / 1024},
               {"IRISD", u.irisd0 / 1024},
               {"ENS", u.ens0 / 1024},
               {"MNS", u.mns0 / 1024},
               {"MW", u.mw0 / 1024},
               {"AU", kAngleUnit},
               {"length_unit", "m"}};
  json fdp = json::array();
  for (size_t i = 0; i < rig.fdp.size() && i < rig.fdp_surface.size(); ++i) {
    const SurfacePoint& sp = rig.fdp_surface[i].point;
    fdp.push_back({{"id", rig.fdp[i].id},
                   {"vertices", json::array({sp.vertices[0], sp.vertices[1], sp.vertices[2]})},
                   {"weights", vec(sp.weights)},
                   {"position", vec(rig.fdp[i].position)}});
  }
  j["fdp"] = fdp;
  json targets = json::array();
  for (const MorphTarget& t : rig.targets)
    targets.push_back({{"fap", t.fap},
                       {"name", t.name},
                       {"amplitude", t.amplitude},
                       {"unit", fapUnitName(fapInfo(t.fap).unit)},
                       {"mesh", meshName(t.mesh)},
                       {"vertices_moved", t.vertices.size()}});
  j["morph_targets"] = targets;
  j["face_target_names"] = face_target_names;
  json channels = json::array();
  for (const NodeChannel& c : rig.channels)
    channels.push_back({{"fap", c.fap},
                        {"node", c.node == RigMesh::kFace ? "head" : meshName(c.node)},
                        {"type", c.rotation ? "rotation" : "translation"},
                        {"axis", vec(c.axis)}});
  j["node_channels"] = channels;
  j["rotation_order"] = "q = yaw(Y) * pitch(X) * roll(Z)";
  j["pivots"] = {{"head", vec(rig.head_pivot)},
                 {"jaw", vec(rig.jaw_pivot)},
                 {"eye_l", vec(rig.eye_center_l)},
                 {"eye_r", vec(rig.eye_center_r)},
                 {"eye_radius", rig.eye_radius}};
  json skipped = json::array();
  for (const auto& [fap, why] : rig.skipped) skipped.push_back({{"fap", fap}, {"reason", why}});
  j["skipped"] = skipped;
  auto named = [](const auto& list) {
    json a = json::array();
    int i = 0;
    for (const NamedFapVector& n : list)
      a.push_back({{"index", i++},
                   {"name", n.name},
                   {"description", n.description},
                   {"f3_f68", fapVectorJson(n.faps)}});
    return a;
  };
  j["visemes"] = named(chineseVisemes());
  j["fap1_visemes"] = named(mpeg4Visemes());
  j["expressions"] = named(basicExpressions());
  json arkit = json::array();
  for (const ArkitShape& s : arkitShapes()) {
    json faps = json::array();
    for (auto [fap, v] : s.faps) faps.push_back({{"fap", fap}, {"value", v}});
    arkit.push_back({{"name", s.name}, {"faps", faps}});
  }
  j["arkit"] = arkit;
  return j;
}

Expected<GltfScene> rigToGltf(const Mesh& mesh, const FaceRig& rig, const Image* skin_texture,
                              const Image* eye_texture, const RigGltfOptions& options) {
  PH_RETURN_IF_ERROR(options.check());
  const int nv = mesh.numVertices();
  for (const MorphTarget& t : rig.targets)
    if (!t.vertices.empty() && t.vertices.back() >= nv)
      return makeError(ErrorCode::kInvalidMesh, "the rig does not belong to this mesh");
  GltfScene scene;
  scene.generator = "photohead rig";

  // Materials per part name.
  int skin_image = -1, eye_image = -1;
  if (skin_texture && !skin_texture->empty()) {
    auto img = makeGltfImage(*skin_texture, "jpg", "skin", options.jpeg_quality);
    if (!img) return img.error();
    skin_image = int(scene.images.size());
    scene.images.push_back(std::move(*img));
  }
  if (eye_texture && !eye_texture->empty()) {
    auto img = makeGltfImage(*eye_texture, "jpg", "eye", 90);
    if (!img) return img.error();
    eye_image = int(scene.images.size());
    scene.images.push_back(std::move(*img));
  }
  auto material = [&](const std::string& part) {
    GltfMaterial m;
    m.name = part;
    if (part == "skin") {
      m.base_color_image = skin_image;
      if (skin_image < 0) m.base_color_factor = Vec4f(0.8f, 0.62f, 0.52f, 1);
    } else if (part == "eye_l" || part == "eye_r") {
      m.base_color_image = eye_image;
      m.roughness = 0.3f;
    } else if (part.rfind("teeth", 0) == 0) {
      m.base_color_factor = Vec4f(0.9f, 0.88f, 0.8f, 1);
      m.roughness = 0.4f;
    } else if (part == "tongue") {
      m.base_color_factor = Vec4f(0.7f, 0.3f, 0.3f, 1);
    } else if (part == "mouth_cavity") {
      m.base_color_factor = Vec4f(0.25f, 0.06f, 0.06f, 1);
      m.double_sided = true;
    } else {
      m.base_color_factor = Vec4f(0.8f, 0.8f, 0.8f, 1);
    }
    scene.materials.push_back(m);
    return int(scene.materials.size()) - 1;
  };

  // Split: face (all parts but the eyes) and the two eyes.
  const auto& names = mesh.partNames();
  std::vector<int> face_parts;
  int eye_l_part = -1, eye_r_part = -1;
  for (int i = 0; i < int(names.size()); ++i) {
    if (names[size_t(i)] == "eye_l")
      eye_l_part = i;
    else if (names[size_t(i)] == "eye_r")
      eye_r_part = i;
    else
      face_parts.push_back(i);
  }

  // Nodes: 0 root, 1 head, 2 face, 3 eye_l, 4 eye_r.
  scene.nodes.resize(2);
  scene.nodes[0].name = "photohead";
  scene.nodes[0].children = {1};
  scene.nodes[1].name = "head";
  scene.nodes[1].translation = rig.head_pivot;
  scene.roots = {0};

  auto addMesh = [&](const std::vector<int>& parts, RigMesh which, const Vec3f& origin,
                     const std::string& name) -> Status {
    std::vector<int> old;
    auto sub = subMesh(mesh, parts, &old);
    if (!sub) return sub.error();
    std::vector<int> to_sub(size_t(nv), -1);
    for (size_t i = 0; i < old.size(); ++i) to_sub[size_t(old[i])] = int(i);
    // Vertices relative to the node origin, so node rotations turn about it.
    for (Vec3f& p : sub->positions()) p -= origin;
    std::vector<MeshMorphTarget> targets;
    for (const MorphTarget& t : rig.targets) {
      if (t.mesh != which) continue;
      MeshMorphTarget m{t.name, std::vector<Vec3f>(old.size(), Vec3f::Zero()), {}};
      for (size_t k = 0; k < t.vertices.size(); ++k)
        if (to_sub[size_t(t.vertices[k])] >= 0)
          m.position_deltas[size_t(to_sub[size_t(t.vertices[k])])] = t.deltas[k];
      targets.push_back(std::move(m));
    }
    if (options.arkit_targets) {
      for (const ArkitShape& s : arkitShapes()) {
        const FapVector f = toFapVector(s);
        MeshMorphTarget m{std::string(s.name), std::vector<Vec3f>(old.size(), Vec3f::Zero()), {}};
        bool any = false;
        for (const MorphTarget& t : rig.targets) {
          if (t.mesh != which || f[t.fap] == 0) continue;
          const float w = f[t.fap] / t.amplitude;
          for (size_t k = 0; k < t.vertices.size(); ++k) {
            const int sv = to_sub[size_t(t.vertices[k])];
            if (sv >= 0) m.position_deltas[size_t(sv)] += w * t.deltas[k], any = true;
          }
        }
        if (which != RigMesh::kFace) {  // gaze shapes: bake the eyeball rotation
          const Eigen::Quaternionf q = nodeRotation(rig, which, f);
          if (!q.isApprox(Eigen::Quaternionf::Identity())) {
            for (size_t i = 0; i < old.size(); ++i) {
              const Vec3f p = sub->positions()[i];
              m.position_deltas[i] += q * p - p;
            }
            any = true;
          }
        }
        if (any) targets.push_back(std::move(m));
      }
    }
    MeshToGltfOptions mo;
    mo.vertex_ids = options.vertex_ids;
    for (const std::string& pn : sub->partNames()) mo.part_materials.push_back(material(pn));
    auto gm = meshToGltf(*sub, name, mo, targets);
    if (!gm) return gm.error();
    // _VERTEX_ID should name the welded vertices of the whole head, not of the sub-mesh.
    if (options.vertex_ids)
      for (GltfPrimitive& prim : gm->primitives)
        for (int& id : prim.vertex_ids) id = old[size_t(id)];
    scene.meshes.push_back(std::move(*gm));
    GltfNode node;
    node.name = name;
    node.mesh = int(scene.meshes.size()) - 1;
    node.translation = origin - rig.head_pivot;
    scene.nodes[1].children.push_back(int(scene.nodes.size()));
    scene.nodes.push_back(std::move(node));
    return Status::success();
  };
  PH_RETURN_IF_ERROR(addMesh(face_parts, RigMesh::kFace, Vec3f::Zero(), "face"));
  if (eye_l_part >= 0)
    PH_RETURN_IF_ERROR(addMesh({eye_l_part}, RigMesh::kEyeL, rig.eye_center_l, "eye_l"));
  if (eye_r_part >= 0)
    PH_RETURN_IF_ERROR(addMesh({eye_r_part}, RigMesh::kEyeR, rig.eye_center_r, "eye_r"));
  scene.scene_extras = {{"photohead_rig", rigExtras(rig, scene.meshes[0].target_names)}};
  return scene;
}

Status addFapAnimation(GltfScene& scene, const FapStream& stream, std::string name) {
  if (!scene.scene_extras.is_object() || !scene.scene_extras.contains("photohead_rig"))
    return makeError(ErrorCode::kInvalidArgument,
                     "the scene carries no photohead rig (scenes[0].extras.photohead_rig)");
  if (stream.frames.empty() || !(stream.fps > 0))
    return makeError(ErrorCode::kInvalidArgument, "the FAP stream has no frames");
  const json& rj = scene.scene_extras["photohead_rig"];
  // FAP and amplitude of every morph target by name; ARKit shapes stay at 0.
  std::map<std::string, std::pair<int, float>> by_name;
  Fapu fapu;
  try {
    for (const auto& t : rj.at("morph_targets"))
      by_name[t.at("name").get<std::string>()] = {t.at("fap").get<int>(),
                                                  t.at("amplitude").get<float>()};
    const auto& u = rj.at("fapu");
    fapu.es0 = u.at("ES0").get<float>();
    fapu.irisd0 = u.at("IRISD0").get<float>();
    fapu.ens0 = u.at("ENS0").get<float>();
    fapu.mns0 = u.at("MNS0").get<float>();
    fapu.mw0 = u.at("MW0").get<float>();
  } catch (const std::exception& e) {
    return makeError(ErrorCode::kInvalidArgument,
                     std::string("malformed photohead_rig extras: ") + e.what());
  }
  auto findNode = [&](const std::string& n) {
    for (size_t i = 0; i < scene.nodes.size(); ++i)
      if (scene.nodes[i].name == n) return int(i);
    return -1;
  };
  std::vector<FapVector> frames;
  for (const FapFrame& f : stream.frames) frames.push_back(f.lowLevel());
  GltfAnimation anim;
  anim.name = std::move(name);
  std::vector<float> times;
  for (size_t k = 0; k < frames.size(); ++k) times.push_back(float(k) / stream.fps);
  const bool single = times.size() == 1;
  if (single) times.push_back(1.0f / stream.fps), frames.push_back(frames[0]);  // hold one frame
  // Morph weights of every node with a mesh.
  for (const char* node_name : {"face", "eye_l", "eye_r"}) {
    const int ni = findNode(node_name);
    if (ni < 0 || scene.nodes[size_t(ni)].mesh < 0) continue;
    const GltfMesh& m = scene.meshes[size_t(scene.nodes[size_t(ni)].mesh)];
    if (m.target_names.empty()) continue;
    GltfChannel ch;
    ch.node = ni;
    ch.path = GltfPath::kWeights;
    ch.times = times;
    for (const FapVector& f : frames)
      for (const std::string& tn : m.target_names) {
        auto it = by_name.find(tn);
        ch.values.push_back(it == by_name.end() ? 0.0f : f[it->second.first] / it->second.second);
      }
    anim.channels.push_back(std::move(ch));
  }
  // Rotations: yaw (Y), pitch (X), roll (Z) as in nodeRotation().
  struct Rot {
    const char* node;
    int yaw, pitch, roll, thrust;
  };
  for (const Rot& r :
       {Rot{"head", 49, 48, 50, 0}, Rot{"eye_l", 23, 25, 0, 27}, Rot{"eye_r", 24, 26, 0, 28}}) {
    const int ni = findNode(r.node);
    if (ni < 0) continue;
    GltfChannel rot;
    rot.node = ni;
    rot.path = GltfPath::kRotation;
    rot.times = times;
    const Eigen::Quaternionf base = scene.nodes[size_t(ni)].rotation;
    for (const FapVector& f : frames) {
      Eigen::Quaternionf q = base;
      q = q * Eigen::AngleAxisf(f[r.yaw] * kAngleUnit, Vec3f::UnitY());
      q = q * Eigen::AngleAxisf(f[r.pitch] * kAngleUnit, Vec3f::UnitX());
      if (r.roll) q = q * Eigen::AngleAxisf(f[r.roll] * kAngleUnit, Vec3f::UnitZ());
      q.normalize();
      rot.values.insert(rot.values.end(), {q.x(), q.y(), q.z(), q.w()});
    }
    anim.channels.push_back(std::move(rot));
    if (r.thrust) {
      GltfChannel tr;
      tr.node = ni;
      tr.path = GltfPath::kTranslation;
      tr.times = times;
      const Vec3f base_t = scene.nodes[size_t(ni)].translation;
      for (const FapVector& f : frames) {
        const Vec3f t = base_t + Vec3f::UnitZ() * fapu.amount(r.thrust, f[r.thrust]);
        tr.values.insert(tr.values.end(), {t.x(), t.y(), t.z()});
      }
      anim.channels.push_back(std::move(tr));
    }
  }
  anim.extras = {{"source", stream.name}, {"fps", stream.fps}, {"frames", stream.frames.size()}};
  std::erase_if(scene.animations, [&](const GltfAnimation& a) { return a.name == anim.name; });
  scene.animations.push_back(std::move(anim));
  return Status::success();
}

}  // namespace ph::rig
