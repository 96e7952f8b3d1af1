#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <tuple>

#include "gltf/gltf_mesh.h"
#include "gltf/gltf_scene.h"
#include "tests/gltf/validator.h"
#include "tests/render/test_meshes.h"

namespace ph {
namespace {

using nlohmann::json;

// A UV sphere (seam at u = 0/1, poles) split into parts "cap" (top) and "body".
Mesh partedSphere() {
  Mesh m = testing::makeSphere(0.1f, 12, 24);
  const auto tris = m.triangles();
  const auto pos = m.positions();
  std::vector<int> parts(tris.size());
  for (size_t f = 0; f < tris.size(); ++f) {
    const float y = (pos[tris[f][0]].y() + pos[tris[f][1]].y() + pos[tris[f][2]].y()) / 3;
    parts[f] = y > 0.05f ? 0 : 1;
  }
  m.setFaceParts({"cap", "body"}, parts);
  return m;
}

Image checker(int n) {
  Image im(n, n, 3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      uint8_t* p = im.pixel(x, y);
      p[0] = uint8_t(x * 255 / (n - 1));
      p[1] = uint8_t(y * 255 / (n - 1));
      p[2] = (x + y) % 2 ? 255 : 0;
    }
  return im;
}

// Two targets: "bulge" moves the cap's vertices only (sparse wins), "grow" moves all (dense).
std::vector<MeshMorphTarget> sphereTargets(const Mesh& m) {
  const auto pos = m.positions();
  MeshMorphTarget bulge{"bulge", std::vector<Vec3f>(pos.size(), Vec3f::Zero()), {}};
  MeshMorphTarget grow{"grow", {}, {}};
  for (size_t v = 0; v < pos.size(); ++v) {
    if (pos[v].y() > 0.08f) bulge.position_deltas[v] = Vec3f(0, 0.01f, 0.002f * float(v % 3));
    grow.position_deltas.push_back(0.1f * pos[v]);
  }
  return {bulge, grow};
}

GltfScene sphereScene(const Mesh& m, std::vector<std::vector<int>>* maps = nullptr) {
  GltfScene s;
  s.images.push_back(std::move(makeGltfImage(checker(16), "png", "skin")).value());
  GltfMaterial skin;
  skin.name = "skin";
  skin.base_color_image = 0;
  skin.roughness = 0.65f;
  GltfMaterial body;
  body.name = "body";
  body.base_color_factor = Vec4f(0.8f, 0.5f, 0.4f, 1.0f);
  body.double_sided = true;
  s.materials = {skin, body};
  MeshToGltfOptions opt;
  opt.part_materials = {0, 1};
  const auto targets = sphereTargets(m);
  GltfMesh mesh = std::move(meshToGltf(m, "head", opt, targets, maps)).value();
  mesh.weights = {0.25f, 0.0f};
  mesh.extras = {{"photohead", {{"kind", "test"}}}};
  s.meshes.push_back(std::move(mesh));
  GltfNode root;
  root.name = "root";
  root.children = {1};
  root.extras = {{"fapu", {{"ES", 0.065}}}};
  GltfNode head;
  head.name = "head";
  head.mesh = 0;
  head.translation = Vec3f(0, 1.6f, 0);
  head.rotation = Eigen::Quaternionf(Eigen::AngleAxisf(0.3f, Vec3f::UnitY()));
  s.nodes = {root, head};
  s.roots = {0};
  GltfAnimation anim;
  anim.name = "talk";
  anim.channels.push_back(
      {1, GltfPath::kWeights, GltfInterpolation::kLinear, {0, 0.5f, 1.0f}, {0, 0, 1, 0.5f, 0, 1}});
  const Eigen::Quaternionf q(Eigen::AngleAxisf(0.2f, Vec3f::UnitX()));
  anim.channels.push_back({1,
                           GltfPath::kRotation,
                           GltfInterpolation::kStep,
                           {0, 1.0f},
                           {0, 0, 0, 1, q.x(), q.y(), q.z(), q.w()}});
  s.animations.push_back(anim);
  s.asset_extras = {{"photohead_version", "test"}};
  s.scene_extras = {{"units", "metres"}};
  return s;
}

GltfNode meshNode() {
  GltfNode n;
  n.name = "n";
  n.mesh = 0;
  return n;
}

// Triangles with their corner UVs, as a set independent of face order.
std::multiset<std::vector<float>> faceSet(const Mesh& m) {
  std::multiset<std::vector<float>> out;
  const auto tris = m.triangles();
  const auto uvs = m.cornerUvs();
  const auto parts = m.faceParts();
  for (size_t f = 0; f < tris.size(); ++f) {
    // Rotate so the smallest vertex index comes first (winding preserved).
    int r = 0;
    for (int k = 1; k < 3; ++k)
      if (tris[f][k] < tris[f][r]) r = k;
    std::vector<float> key;
    for (int k = 0; k < 3; ++k) {
      const int c = (r + k) % 3;
      key.push_back(float(tris[f][c]));
      key.push_back(uvs[3 * f + c].x());
      key.push_back(uvs[3 * f + c].y());
    }
    key.push_back(float(parts[f]));
    out.insert(key);
  }
  return out;
}

TEST(Gltf, SplitsVerticesAtUvSeamsPerPart) {
  const Mesh m = partedSphere();
  std::vector<std::vector<int>> maps;
  auto g = meshToGltf(m, "s", {}, {}, &maps);
  ASSERT_TRUE(g.ok()) << g.error().toString();
  ASSERT_EQ(g->primitives.size(), 2u);
  // Expected glTF vertex count per part: unique (vertex, uv) pairs, computed independently.
  for (int part = 0; part < 2; ++part) {
    std::set<std::tuple<int, float, float>> unique;
    for (int f = 0; f < m.numFaces(); ++f)
      if (m.faceParts()[f] == part)
        for (int k = 0; k < 3; ++k)
          unique.emplace(m.triangles()[f][k], m.cornerUvs()[3 * f + k].x(),
                         m.cornerUvs()[3 * f + k].y());
    const GltfPrimitive& p = g->primitives[part];
    EXPECT_EQ(p.positions.size(), unique.size()) << "part " << part;
    EXPECT_EQ(p.extras["part"], m.partNames()[part]);
    ASSERT_EQ(maps[part].size(), p.positions.size());
    for (size_t v = 0; v < p.positions.size(); ++v)
      EXPECT_EQ(p.positions[v], m.positions()[maps[part][v]]);
  }
  // The seam really duplicates: more glTF vertices than mesh vertices.
  EXPECT_GT(g->primitives[0].positions.size() + g->primitives[1].positions.size(),
            size_t(m.numVertices()));
  // Corner UVs are reproduced with v flipped.
  const GltfPrimitive& p = g->primitives[1];
  int corner = 0;
  for (int f = 0; f < m.numFaces(); ++f) {
    if (m.faceParts()[f] != 1) continue;
    for (int k = 0; k < 3; ++k, ++corner) {
      const Vec2f uv = p.uvs[p.indices[corner]];
      EXPECT_EQ(uv.x(), m.cornerUvs()[3 * f + k].x());
      EXPECT_FLOAT_EQ(uv.y(), 1.0f - m.cornerUvs()[3 * f + k].y());
    }
  }
}

TEST(Gltf, RoundTripsMeshTextureTargetsAnimationAndExtras) {
  const Mesh m = partedSphere();
  const GltfScene s = sphereScene(m);
  auto glb = writeGlb(s);
  ASSERT_TRUE(glb.ok()) << glb.error().toString();
  auto back = readGlb(*glb);
  ASSERT_TRUE(back.ok()) << back.error().toString();

  EXPECT_EQ(back->asset_extras, s.asset_extras);
  EXPECT_EQ(back->scene_extras, s.scene_extras);
  EXPECT_EQ(back->generator, "photohead");
  ASSERT_EQ(back->images.size(), 1u);
  EXPECT_EQ(back->images[0].bytes, s.images[0].bytes);
  EXPECT_EQ(back->images[0].mime_type, "image/png");
  auto decoded = decodeImage(back->images[0].bytes, ImageReadOptions{.min_dimension = 1});
  ASSERT_TRUE(decoded.ok()) << decoded.error().toString();
  EXPECT_EQ(decoded->pixels, checker(16).pixels);

  ASSERT_EQ(back->materials.size(), 2u);
  EXPECT_EQ(back->materials[0].base_color_image, 0);
  EXPECT_FLOAT_EQ(back->materials[0].roughness, 0.65f);
  EXPECT_EQ(back->materials[0].metallic, 0.0f);
  EXPECT_TRUE(back->materials[1].double_sided);
  EXPECT_TRUE(back->materials[1].base_color_factor.isApprox(Vec4f(0.8f, 0.5f, 0.4f, 1.0f)));

  ASSERT_EQ(back->nodes.size(), 2u);
  EXPECT_EQ(back->roots, std::vector<int>{0});
  EXPECT_EQ(back->nodes[0].children, std::vector<int>{1});
  EXPECT_EQ(back->nodes[0].extras, s.nodes[0].extras);
  EXPECT_EQ(back->nodes[1].mesh, 0);
  EXPECT_TRUE(back->nodes[1].translation.isApprox(s.nodes[1].translation));
  EXPECT_TRUE(back->nodes[1].rotation.isApprox(s.nodes[1].rotation));

  ASSERT_EQ(back->meshes.size(), 1u);
  const GltfMesh& gm = back->meshes[0];
  EXPECT_EQ(gm.target_names, (std::vector<std::string>{"bulge", "grow"}));
  EXPECT_EQ(gm.weights, (std::vector<float>{0.25f, 0.0f}));
  EXPECT_EQ(gm.extras, s.meshes[0].extras);  // targetNames is taken out into target_names

  ASSERT_EQ(back->animations.size(), 1u);
  const GltfAnimation& a = back->animations[0];
  ASSERT_EQ(a.channels.size(), 2u);
  for (size_t c = 0; c < 2; ++c) {
    EXPECT_EQ(a.channels[c].node, 1);
    EXPECT_EQ(a.channels[c].path, s.animations[0].channels[c].path);
    EXPECT_EQ(a.channels[c].interpolation, s.animations[0].channels[c].interpolation);
    EXPECT_EQ(a.channels[c].times, s.animations[0].channels[c].times);
    EXPECT_EQ(a.channels[c].values, s.animations[0].channels[c].values);
  }

  // Back to a welded mesh: same vertices (in order), faces, corner UVs, parts and targets.
  auto mesh = meshFromGltf(gm, back->materials);
  ASSERT_TRUE(mesh.ok()) << mesh.error().toString();
  ASSERT_EQ(mesh->mesh.numVertices(), m.numVertices());
  for (int v = 0; v < m.numVertices(); ++v) ASSERT_EQ(mesh->mesh.positions()[v], m.positions()[v]);
  EXPECT_EQ(mesh->mesh.partNames(), m.partNames());
  EXPECT_EQ(faceSet(mesh->mesh), faceSet(m));
  EXPECT_EQ(mesh->part_materials, (std::vector<int>{0, 1}));
  const auto targets = sphereTargets(m);
  ASSERT_EQ(mesh->targets.size(), targets.size());
  for (size_t t = 0; t < targets.size(); ++t) {
    EXPECT_EQ(mesh->targets[t].name, targets[t].name);
    EXPECT_EQ(mesh->targets[t].position_deltas, targets[t].position_deltas);
  }
}

// The reader's node and animation stages on a hand-written glTF: a node given by a matrix
// (translation (1, 2, 3), 90 degrees about +Z, uniform scale 2) comes back as TRS, and a STEP
// translation channel keeps its keys.
TEST(Gltf, ReadsNodeMatricesAndStepChannels) {
  const std::string text = R"({
    "asset": {"version": "2.0", "generator": "hand"},
    "nodes": [{"name": "n", "matrix": [0,2,0,0, -2,0,0,0, 0,0,2,0, 1,2,3,1]}],
    "scenes": [{"nodes": [0]}], "scene": 0,
    "buffers": [{"byteLength": 32,
                 "uri": "data:application/octet-stream;base64,AAAAAAAAgD8AAAAAAAAAAAAAAAAAAIA/AACAPwAAgD8="}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 8},
                    {"buffer": 0, "byteOffset": 8, "byteLength": 24}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 2, "type": "SCALAR",
                   "min": [0], "max": [1]},
                  {"bufferView": 1, "componentType": 5126, "count": 2, "type": "VEC3"}],
    "animations": [{"name": "move",
                    "samplers": [{"input": 0, "output": 1, "interpolation": "STEP"}],
                    "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]}]
  })";
  auto s =
      readGlb(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
  ASSERT_TRUE(s.ok()) << s.error().toString();
  ASSERT_EQ(s->nodes.size(), 1u);
  const GltfNode& n = s->nodes[0];
  EXPECT_TRUE(n.translation.isApprox(Vec3f(1, 2, 3)));
  EXPECT_TRUE(n.scale.isApprox(Vec3f(2, 2, 2)));
  const Eigen::Quaternionf expected(Eigen::AngleAxisf(float(M_PI / 2), Vec3f::UnitZ()));
  EXPECT_NEAR(std::abs(n.rotation.dot(expected)), 1.0f, 1e-6f);
  EXPECT_EQ(s->roots, std::vector<int>{0});
  ASSERT_EQ(s->animations.size(), 1u);
  ASSERT_EQ(s->animations[0].channels.size(), 1u);
  const GltfChannel& c = s->animations[0].channels[0];
  EXPECT_EQ(c.path, GltfPath::kTranslation);
  EXPECT_EQ(c.interpolation, GltfInterpolation::kStep);
  EXPECT_EQ(c.times, (std::vector<float>{0, 1}));
  EXPECT_EQ(c.values, (std::vector<float>{0, 0, 0, 1, 1, 1}));
}

TEST(Gltf, WeldsByPositionWithoutVertexIds) {
  const Mesh m = partedSphere();
  MeshToGltfOptions opt;
  opt.vertex_ids = false;
  const auto targets = sphereTargets(m);
  GltfScene s;
  s.meshes.push_back(std::move(meshToGltf(m, "s", opt, targets)).value());
  s.nodes.push_back(meshNode());
  s.roots = {0};
  auto back = readGlb(*writeGlb(s));
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE(back->meshes[0].primitives[0].vertex_ids.empty());
  auto mesh = meshFromGltf(back->meshes[0]);
  ASSERT_TRUE(mesh.ok());
  // The sphere has no coincident distinct vertices, so welding restores its vertex count,
  // and every welded vertex carries the deltas of the mesh vertex at its position.
  ASSERT_EQ(mesh->mesh.numVertices(), m.numVertices());
  EXPECT_EQ(mesh->mesh.numFaces(), m.numFaces());
  std::map<std::tuple<float, float, float>, int> original;
  for (int v = 0; v < m.numVertices(); ++v)
    original[{m.positions()[v].x(), m.positions()[v].y(), m.positions()[v].z()}] = v;
  for (int v = 0; v < mesh->mesh.numVertices(); ++v) {
    const Vec3f p = mesh->mesh.positions()[v];
    const int o = original.at({p.x(), p.y(), p.z()});
    for (size_t t = 0; t < targets.size(); ++t)
      ASSERT_EQ(mesh->targets[t].position_deltas[v], targets[t].position_deltas[o]);
  }
}

TEST(Gltf, ChoosesSparseTargetsWhenSmaller) {
  const Mesh m = partedSphere();
  const auto targets = sphereTargets(m);
  MeshMorphTarget zero{"zero", std::vector<Vec3f>(m.numVertices(), Vec3f::Zero()), {}};
  std::vector<MeshMorphTarget> all = {targets[0], targets[1], zero};
  GltfScene s;
  s.meshes.push_back(std::move(meshToGltf(m, "s", {}, all)).value());
  s.nodes.push_back(meshNode());
  s.roots = {0};
  GlbWriteStats sparse_stats, dense_stats;
  auto sparse = writeGlb(s, {}, &sparse_stats);
  GlbWriteOptions no_sparse;
  no_sparse.allow_sparse = false;
  auto dense = writeGlb(s, no_sparse, &dense_stats);
  ASSERT_TRUE(sparse.ok() && dense.ok());
  // Per primitive: "bulge" is sparse on the cap only where few vertices move... count the
  // expected choices from the data itself.
  int expect_sparse = 0, expect_dense = 0;
  for (const GltfPrimitive& p : s.meshes[0].primitives)
    for (const GltfMorphTarget& t : p.targets) {
      size_t nz = 0;
      for (const Vec3f& d : t.position_deltas) nz += d != Vec3f::Zero();
      const size_t isize = p.positions.size() <= 256 ? 1 : 2;
      const bool sp = nz == 0 || (nz * isize + 3) / 4 * 4 + nz * 12 < p.positions.size() * 12;
      (sp ? expect_sparse : expect_dense)++;
    }
  EXPECT_GT(expect_sparse, 0);
  EXPECT_GT(expect_dense, 0);
  EXPECT_EQ(sparse_stats.sparse_accessors, expect_sparse);
  EXPECT_EQ(sparse_stats.dense_target_accessors, expect_dense);
  EXPECT_EQ(dense_stats.sparse_accessors, 0);
  EXPECT_LT(sparse->size(), dense->size());
  // Both decode to the same deltas.
  auto a = readGlb(*sparse);
  auto b = readGlb(*dense);
  ASSERT_TRUE(a.ok() && b.ok());
  for (size_t p = 0; p < s.meshes[0].primitives.size(); ++p)
    for (size_t t = 0; t < all.size(); ++t) {
      EXPECT_EQ(a->meshes[0].primitives[p].targets[t].position_deltas,
                s.meshes[0].primitives[p].targets[t].position_deltas);
      EXPECT_EQ(b->meshes[0].primitives[p].targets[t].position_deltas,
                s.meshes[0].primitives[p].targets[t].position_deltas);
    }
}

TEST(Gltf, UsesShortIndicesForSmallPrimitives) {
  const Mesh m = partedSphere();
  GltfScene s;
  s.meshes.push_back(std::move(meshToGltf(m, "s")).value());
  auto glb = writeGlb(s);
  ASSERT_TRUE(glb.ok());
  const uint32_t json_len =
      (*glb)[12] | ((*glb)[13] << 8) | ((*glb)[14] << 16) | ((*glb)[15] << 24);
  const json doc = json::parse(glb->begin() + 20, glb->begin() + 20 + json_len);
  const int idx = doc["meshes"][0]["primitives"][0]["indices"];
  EXPECT_EQ(doc["accessors"][idx]["componentType"], 5123);
  // GLB framing: total length field equals the byte count; chunks 4-byte aligned.
  const uint32_t total = (*glb)[8] | ((*glb)[9] << 8) | ((*glb)[10] << 16) | ((*glb)[11] << 24);
  EXPECT_EQ(total, glb->size());
  EXPECT_EQ(json_len % 4, 0u);
}

TEST(Gltf, RejectsInconsistentScenes) {
  const Mesh m = partedSphere();
  GltfScene s;
  s.meshes.push_back(std::move(meshToGltf(m, "s")).value());
  s.nodes.push_back(meshNode());
  s.roots = {0};
  GltfScene bad = s;
  bad.meshes[0].primitives[0].indices[0] = 100000;
  EXPECT_EQ(writeGlb(bad).code(), ErrorCode::kInvalidMesh);
  bad = s;
  bad.nodes[0].rotation = Eigen::Quaternionf(2, 0, 0, 0);
  EXPECT_EQ(writeGlb(bad).code(), ErrorCode::kInvalidArgument);
  bad = s;
  bad.animations.push_back(
      {"a",
       {{0, GltfPath::kRotation, GltfInterpolation::kLinear, {1, 0}, {0, 0, 0, 1, 0, 0, 0, 1}}},
       {}});
  EXPECT_EQ(writeGlb(bad).code(), ErrorCode::kInvalidArgument);  // times decrease
  bad = s;
  bad.roots = {0, 0};
  EXPECT_EQ(writeGlb(bad).code(), ErrorCode::kInvalidArgument);
  std::vector<MeshMorphTarget> wrong = {{"w", std::vector<Vec3f>(3), {}}};
  EXPECT_EQ(meshToGltf(m, "s", {}, wrong).code(), ErrorCode::kInvalidMesh);
  const std::vector<uint8_t> garbage = {'g', 'l', 'T', 'F', 2, 0, 0, 0, 40, 0, 0, 0, 1, 2, 3};
  EXPECT_EQ(readGlb(garbage).code(), ErrorCode::kParseError);
}

TEST(Gltf, KhronosValidatorReportsNoErrorsOrWarnings) {
  if (const std::string why = testing::validatorUnavailable(); !why.empty()) GTEST_SKIP() << why;
  const Mesh m = partedSphere();
  GltfScene s = sphereScene(m);
  s.images.push_back(std::move(makeGltfImage(checker(8), "jpg", "jpeg")).value());
  s.materials[1].base_color_image = 1;
  auto glb = writeGlb(s);
  ASSERT_TRUE(glb.ok());
  const json report = testing::validateGlb(*glb, "sphere");
  ASSERT_TRUE(report.is_object()) << "validator produced no report";
  EXPECT_EQ(report["errors"], 0) << report.dump(2);
  EXPECT_EQ(report["warnings"], 0) << report.dump(2);
  std::printf("validator: %s\n", report.dump().c_str());
  // A broken file must be caught, or the check above would prove nothing.
  std::vector<uint8_t> broken = *glb;
  broken[20 + 2] = 'X';  // corrupt the JSON chunk
  const json bad = testing::validateGlb(broken, "broken");
  ASSERT_TRUE(bad.is_object());
  EXPECT_GT(bad["errors"].get<int>(), 0);
}

}  // namespace
}  // namespace ph
