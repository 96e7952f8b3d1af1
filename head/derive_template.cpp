// photohead_derive_template: derives the template head from MakeHuman's human.zae (Debian
// assimp-testmodels, BSD-3-clause) and installs it with the committed annotations.
//
//   photohead_derive_template --source human.zae --out <asset dir>/template
//                             [--annotations head/annotations]
//
// Rules (all deterministic; vertex order follows the source's first appearance):
//  - body "human-baseMesh": welded by exact position, quads split along the shorter diagonal,
//    clipped at the plane y = kNeckCutY (source metres, 3.5 cm below the chin front) with
//    vertices within kSnap of the plane snapped onto it, so the neck ends in one planar loop.
//  - the mouth cavity is the body's own UV island behind the lips (the source has no teeth or
//    tongue: MakeHuman's helper geometry was not exported).
//  - eyes "human-highpolyeyesMesh": two shells per eye; the outer cornea shell is mapped to
//    the transparent corner of the eye texture and is dropped, the eyeball shell is kept.
//  - origin: x = 0 on the (exactly symmetric) midline, y = height of the eyeball centres,
//    z = middle of the head skin's depth range; metres, +Y up, face along +Z, left = +X.
#include <assimp/scene.h>

#include <algorithm>
#include <array>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/mesh.h"
#include "core/union_find.h"
#include "head/template_format.h"

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

constexpr float kNeckCutY = 1.405f;  // source metres; chin front is at ~1.44
constexpr float kSnap = 0.0015f;     // vertices this close to the cut move onto it

struct Soup {
  std::vector<ph::Vec3f> positions;  // #V welded
  std::vector<ph::Vec3i> tris;       // #F
  std::vector<ph::Vec2f> uvs;        // #F*3 corner UVs
};

[[noreturn]] void die(const std::string& msg) {
  std::fprintf(stderr, "photohead_derive_template: %s\n", msg.c_str());
  std::exit(1);
}

aiMatrix4x4 globalTransform(const aiNode* node) {
  aiMatrix4x4 m = node->mTransformation;
  for (const aiNode* p = node->mParent; p; p = p->mParent) m = p->mTransformation * m;
  return m;
}

const aiNode* findMeshNode(const aiNode* node, unsigned mesh_index) {
  for (unsigned i = 0; i < node->mNumMeshes; ++i)
    if (node->mMeshes[i] == mesh_index) return node;
  for (unsigned c = 0; c < node->mNumChildren; ++c)
    if (const aiNode* n = findMeshNode(node->mChildren[c], mesh_index)) return n;
  return nullptr;
}

// Welds by exact position (the Collada import duplicates vertices at UV seams) and splits
// polygons into triangles.
Soup weld(const aiScene* scene, unsigned mesh_index) {
  const aiMesh* m = scene->mMeshes[mesh_index];
  const aiNode* node = findMeshNode(scene->mRootNode, mesh_index);
  const aiMatrix4x4 xf = node ? globalTransform(node) : aiMatrix4x4();
  if (!m->HasTextureCoords(0)) die("mesh without UVs");
  Soup s;
  std::map<std::tuple<float, float, float>, int> index;
  std::vector<int> remap(m->mNumVertices);
  for (unsigned i = 0; i < m->mNumVertices; ++i) {
    const aiVector3D p = xf * m->mVertices[i];
    auto [it, inserted] = index.emplace(std::tuple{p.x, p.y, p.z}, int(s.positions.size()));
    if (inserted) s.positions.emplace_back(p.x, p.y, p.z);
    remap[i] = it->second;
  }
  auto uv = [&](unsigned idx) {
    return ph::Vec2f(m->mTextureCoords[0][idx].x, m->mTextureCoords[0][idx].y);
  };
  for (unsigned f = 0; f < m->mNumFaces; ++f) {
    const aiFace& face = m->mFaces[f];
    std::vector<unsigned> c(face.mIndices, face.mIndices + face.mNumIndices);
    if (c.size() < 3) continue;
    auto add = [&](unsigned a, unsigned b, unsigned d) {
      s.tris.emplace_back(remap[a], remap[b], remap[d]);
      s.uvs.push_back(uv(a));
      s.uvs.push_back(uv(b));
      s.uvs.push_back(uv(d));
    };
    if (c.size() == 4) {
      const auto P = [&](int k) { return s.positions[size_t(remap[c[size_t(k)]])]; };
      // The shorter diagonal gives better-shaped triangles on the curved face.
      if ((P(1) - P(3)).norm() < (P(0) - P(2)).norm()) {
        add(c[0], c[1], c[3]);
        add(c[1], c[2], c[3]);
      } else {
        add(c[0], c[1], c[2]);
        add(c[0], c[2], c[3]);
      }
    } else {
      for (size_t k = 1; k + 1 < c.size(); ++k) add(c[0], c[k], c[k + 1]);
    }
  }
  return s;
}

// Keeps the part of the surface with y >= cut_y; triangles crossing the plane are clipped,
// with one new vertex per cut edge.
Soup clipBelow(const Soup& in, float cut_y) {
  Soup out;
  out.positions = in.positions;
  for (ph::Vec3f& p : out.positions)
    if (std::abs(p.y() - cut_y) < kSnap) p.y() = cut_y;
  std::map<std::pair<int, int>, int> edge_vertex;
  auto above = [&](int v) { return out.positions[size_t(v)].y() >= cut_y; };
  auto cutVertex = [&](int a, int b) {
    const std::pair<int, int> key{std::min(a, b), std::max(a, b)};
    auto it = edge_vertex.find(key);
    if (it != edge_vertex.end()) return it->second;
    const ph::Vec3f& pa = out.positions[size_t(key.first)];
    const ph::Vec3f& pb = out.positions[size_t(key.second)];
    const float t = (cut_y - pa.y()) / (pb.y() - pa.y());
    // An edge leaving a vertex that lies on the plane is cut at that vertex itself.
    if (pa.y() == cut_y) return key.first;
    if (pb.y() == cut_y) return key.second;
    ph::Vec3f p = pa + t * (pb - pa);
    p.y() = cut_y;
    out.positions.push_back(p);
    const int id = int(out.positions.size()) - 1;
    edge_vertex.emplace(key, id);
    return id;
  };
  for (size_t f = 0; f < in.tris.size(); ++f) {
    const ph::Vec3i& t = in.tris[f];
    const int n_above = int(above(t[0])) + int(above(t[1])) + int(above(t[2]));
    if (n_above == 0) continue;
    if (n_above == 3) {
      out.tris.push_back(t);
      for (int k = 0; k < 3; ++k) out.uvs.push_back(in.uvs[3 * f + size_t(k)]);
      continue;
    }
    // Sutherland-Hodgman on one triangle.
    std::vector<std::pair<int, ph::Vec2f>> poly;
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      const ph::Vec2f ua = in.uvs[3 * f + size_t(k)], ub = in.uvs[3 * f + size_t((k + 1) % 3)];
      if (above(a)) poly.emplace_back(a, ua);
      if (above(a) != above(b)) {
        const ph::Vec3f& pa = out.positions[size_t(a)];
        const ph::Vec3f& pb = out.positions[size_t(b)];
        const float s = (cut_y - pa.y()) / (pb.y() - pa.y());
        poly.emplace_back(cutVertex(a, b), ua + s * (ub - ua));
      }
    }
    for (size_t k = 1; k + 1 < poly.size(); ++k) {
      const ph::Vec3i tri(poly[0].first, poly[k].first, poly[k + 1].first);
      if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) continue;
      out.tris.push_back(tri);
      out.uvs.push_back(poly[0].second);
      out.uvs.push_back(poly[k].second);
      out.uvs.push_back(poly[k + 1].second);
    }
  }
  return out;
}

// Drops unreferenced vertices, keeping the order of the rest.
Soup compact(const Soup& in) {
  std::vector<int> remap(in.positions.size(), -1);
  for (const ph::Vec3i& t : in.tris)
    for (int k = 0; k < 3; ++k) remap[size_t(t[k])] = 0;
  Soup out;
  for (size_t i = 0; i < remap.size(); ++i)
    if (remap[i] == 0) {
      remap[i] = int(out.positions.size());
      out.positions.push_back(in.positions[i]);
    }
  for (const ph::Vec3i& t : in.tris)
    out.tris.emplace_back(remap[size_t(t[0])], remap[size_t(t[1])], remap[size_t(t[2])]);
  out.uvs = in.uvs;
  return out;
}

// Faces connected through vertices (mesh components) or, with uv_islands, through edges whose
// two corner UVs agree on both sides (texture islands). Returns a component id per face.
std::vector<int> faceComponents(const Soup& s, bool uv_islands) {
  ph::UnionFind d(int(s.tris.size()));
  if (!uv_islands) {
    std::vector<int> first(s.positions.size(), -1);
    for (size_t f = 0; f < s.tris.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        int& v = first[size_t(s.tris[f][k])];
        if (v < 0)
          v = int(f);
        else
          d.join(v, int(f));
      }
  } else {
    std::map<std::tuple<int, int, float, float, float, float>, int> edges;
    for (size_t f = 0; f < s.tris.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        int a = s.tris[f][k], b = s.tris[f][(k + 1) % 3];
        ph::Vec2f ua = s.uvs[3 * f + size_t(k)], ub = s.uvs[3 * f + size_t((k + 1) % 3)];
        if (a > b) std::swap(a, b), std::swap(ua, ub);
        auto [it, inserted] =
            edges.emplace(std::tuple{a, b, ua.x(), ua.y(), ub.x(), ub.y()}, int(f));
        if (!inserted) d.join(it->second, int(f));
      }
  }
  std::vector<int> comp(s.tris.size());
  for (size_t f = 0; f < s.tris.size(); ++f) comp[f] = d.find(int(f));
  return comp;
}

// Algebraic least-squares sphere |p|^2 = 2 c.p + (r^2 - |c|^2).
void fitSphere(const std::vector<ph::Vec3f>& pts, ph::Vec3f& centre, float& radius) {
  Eigen::MatrixXd A(pts.size(), 4);
  Eigen::VectorXd b(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d p = pts[i].cast<double>();
    A.row(Eigen::Index(i)) << 2 * p.x(), 2 * p.y(), 2 * p.z(), 1;
    b(Eigen::Index(i)) = p.squaredNorm();
  }
  const Eigen::Vector4d x = A.colPivHouseholderQr().solve(b);
  centre = x.head<3>().cast<float>();
  radius = float(std::sqrt(x(3) + x.head<3>().squaredNorm()));
}

std::string readFileBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Paints the skin texture (#kSkinSize^2, sRGB): the base colour, then every skin face whose
// corners are all in a painted region, rasterised in UV space, then a small box blur that
// softens the region borders.
constexpr int kSkinSize = 1024;
ph::Image paintSkin(const ph::Mesh& mesh, const json& regions, const aiColor4D& base) {
  ph::Image img(kSkinSize, kSkinSize, 3);
  const std::array<float, 3> base_rgb{base.r, base.g, base.b};
  std::vector<std::array<float, 3>> px(size_t(kSkinSize) * kSkinSize, base_rgb);
  struct Paint {
    const char* region;
    std::array<float, 3> rgb;
  };
  // sRGB 0..1: lips a muted red, brows dark brown, the mouth interior dark red.
  const Paint paints[] = {{"lips_upper", {0.62f, 0.33f, 0.31f}},
                          {"lips_lower", {0.64f, 0.35f, 0.33f}},
                          {"brow_l", {0.25f, 0.17f, 0.12f}},
                          {"brow_r", {0.25f, 0.17f, 0.12f}},
                          {"mouth_cavity", {0.35f, 0.12f, 0.12f}}};
  const auto tris = mesh.triangles();
  const auto uvs = mesh.cornerUvs();
  const auto parts = mesh.faceParts();
  const int skin_part = mesh.partIndex("skin"), mouth_part = mesh.partIndex("mouth_cavity");
  for (const Paint& p : paints) {
    if (!regions.contains(p.region)) continue;
    std::vector<char> in(size_t(mesh.numVertices()), 0);
    for (int v : regions[p.region]) in[size_t(v)] = 1;
    for (size_t f = 0; f < tris.size(); ++f) {
      if (parts[f] != skin_part && parts[f] != mouth_part) continue;
      if (!in[size_t(tris[f][0])] || !in[size_t(tris[f][1])] || !in[size_t(tris[f][2])]) continue;
      ph::Vec2f q[3];
      for (int k = 0; k < 3; ++k)
        q[k] = ph::Vec2f(uvs[3 * f + size_t(k)].x() * kSkinSize,
                         (1 - uvs[3 * f + size_t(k)].y()) * kSkinSize);
      const float area =
          (q[1] - q[0]).x() * (q[2] - q[0]).y() - (q[2] - q[0]).x() * (q[1] - q[0]).y();
      if (std::abs(area) < 1e-9f) continue;
      const int x0 = std::max(0, int(std::floor(std::min({q[0].x(), q[1].x(), q[2].x()}))) - 1);
      const int x1 =
          std::min(kSkinSize - 1, int(std::ceil(std::max({q[0].x(), q[1].x(), q[2].x()}))) + 1);
      const int y0 = std::max(0, int(std::floor(std::min({q[0].y(), q[1].y(), q[2].y()}))) - 1);
      const int y1 =
          std::min(kSkinSize - 1, int(std::ceil(std::max({q[0].y(), q[1].y(), q[2].y()}))) + 1);
      // Slightly dilated coverage (1.5 px) so neighbouring painted faces leave no cracks.
      const float tol = -1.5f * std::sqrt(std::abs(area)) / std::abs(area) * 1.0f;
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          const ph::Vec2f c(float(x) + 0.5f, float(y) + 0.5f);
          const float w0 =
              ((q[1] - c).x() * (q[2] - c).y() - (q[2] - c).x() * (q[1] - c).y()) / area;
          const float w1 =
              ((q[2] - c).x() * (q[0] - c).y() - (q[0] - c).x() * (q[2] - c).y()) / area;
          const float w2 = 1 - w0 - w1;
          if (w0 < tol || w1 < tol || w2 < tol) continue;
          px[size_t(y) * kSkinSize + size_t(x)] = p.rgb;
        }
    }
  }
  // Separable box blur, radius 3 px, twice.
  const int r = 3;
  for (int pass = 0; pass < 4; ++pass) {
    const bool horizontal = pass % 2 == 0;
    std::vector<std::array<float, 3>> out(px.size());
    for (int y = 0; y < kSkinSize; ++y)
      for (int x = 0; x < kSkinSize; ++x) {
        std::array<float, 3> acc{0, 0, 0};
        int n = 0;
        for (int d = -r; d <= r; ++d) {
          const int xx = horizontal ? x + d : x, yy = horizontal ? y : y + d;
          if (xx < 0 || yy < 0 || xx >= kSkinSize || yy >= kSkinSize) continue;
          const auto& c = px[size_t(yy) * kSkinSize + size_t(xx)];
          for (int k = 0; k < 3; ++k) acc[size_t(k)] += c[size_t(k)];
          ++n;
        }
        for (int k = 0; k < 3; ++k)
          out[size_t(y) * kSkinSize + size_t(x)][size_t(k)] = acc[size_t(k)] / float(n);
      }
    px.swap(out);
  }
  for (int y = 0; y < kSkinSize; ++y)
    for (int x = 0; x < kSkinSize; ++x)
      for (int k = 0; k < 3; ++k)
        img.pixel(x, y)[k] = uint8_t(std::clamp(
            std::lround(255 * px[size_t(y) * kSkinSize + size_t(x)][size_t(k)]), 0l, 255l));
  return img;
}

}  // namespace

int main(int argc, char** argv) {
  fs::path source, out_dir, annotations_dir;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--source")
      source = argv[i + 1];
    else if (a == "--out")
      out_dir = argv[i + 1];
    else if (a == "--annotations")
      annotations_dir = argv[i + 1];
    else
      die("unknown argument " + a);
  }
  if (source.empty() || out_dir.empty())
    die("usage: photohead_derive_template --source human.zae --out DIR [--annotations DIR]");

  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(source.string(), 0);
  if (!scene || !scene->mRootNode)
    die("assimp cannot read " + source.string() + ": " + importer.GetErrorString());
  int body_index = -1, eyes_index = -1;
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
    const std::string name = scene->mMeshes[i]->mName.C_Str();
    if (name.find("baseMesh") != std::string::npos || name == "human-base") body_index = int(i);
    if (name.find("highpolyeyes") != std::string::npos) eyes_index = int(i);
  }
  if (body_index < 0 || eyes_index < 0) die("human-baseMesh / human-highpolyeyesMesh not found");

  // Eye texture: the first embedded texture the eye material uses.
  const aiMaterial* eye_material = scene->mMaterials[scene->mMeshes[eyes_index]->mMaterialIndex];
  aiString eye_tex_path;
  if (eye_material->GetTexture(aiTextureType_DIFFUSE, 0, &eye_tex_path) != AI_SUCCESS)
    die("eye material has no diffuse texture");
  const aiTexture* eye_tex = scene->GetEmbeddedTexture(eye_tex_path.C_Str());
  if (!eye_tex || eye_tex->mHeight != 0) die("eye texture is not an embedded compressed image");
  const std::string eye_png(reinterpret_cast<const char*>(eye_tex->pcData), eye_tex->mWidth);
  ph::ImageReadOptions rgba;
  rgba.channels = 4;
  auto eye_image = ph::decodeImage(
      std::span(reinterpret_cast<const uint8_t*>(eye_png.data()), eye_png.size()), rgba);
  if (!eye_image) die("eye texture: " + eye_image.error().toString());
  aiColor4D skin_colour(0.59f, 0.44f, 0.34f, 1.0f);
  scene->mMaterials[scene->mMeshes[body_index]->mMaterialIndex]->Get(AI_MATKEY_COLOR_DIFFUSE,
                                                                     skin_colour);

  // --- skin and mouth cavity ---
  const Soup body = compact(clipBelow(weld(scene, unsigned(body_index)), kNeckCutY));
  {
    const auto comp = faceComponents(body, false);
    if (std::any_of(comp.begin(), comp.end(), [](int c) { return c != 0; }))
      die("the clipped head is not one connected surface");
  }
  const auto island = faceComponents(body, true);
  std::map<int, std::vector<int>> islands;
  for (size_t f = 0; f < island.size(); ++f) islands[island[f]].push_back(int(f));
  size_t largest = 0;
  for (auto& [id, faces] : islands) largest = std::max(largest, faces.size());
  // The mouth cavity: the most forward non-main island on the midline.
  int mouth_island = -1;
  float best_z = -1e9f;
  for (auto& [id, faces] : islands) {
    if (faces.size() == largest) continue;
    ph::Vec3f c = ph::Vec3f::Zero();
    for (int f : faces)
      for (int k = 0; k < 3; ++k) c += body.positions[size_t(body.tris[size_t(f)][k])];
    c /= float(faces.size() * 3);
    if (std::abs(c.x()) < 0.005f && c.z() > best_z) best_z = c.z(), mouth_island = id;
  }
  if (mouth_island < 0) die("no mouth cavity island");

  // --- eyes ---
  const Soup eyes_all = weld(scene, unsigned(eyes_index));
  const auto eye_comp = faceComponents(eyes_all, false);
  std::map<int, std::vector<int>> shells;
  for (size_t f = 0; f < eye_comp.size(); ++f) shells[eye_comp[f]].push_back(int(f));
  Soup eyes;
  std::vector<int> eye_face_side;  // 0 left (+X), 1 right
  eyes.positions = eyes_all.positions;
  for (auto& [id, faces] : shells) {
    double alpha = 0, x = 0;
    for (int f : faces)
      for (int k = 0; k < 3; ++k) {
        const ph::Vec2f uv = eyes_all.uvs[3 * size_t(f) + size_t(k)];
        const int px = std::clamp(int(uv.x() * float(eye_image->width)), 0, eye_image->width - 1);
        const int py =
            std::clamp(int((1 - uv.y()) * float(eye_image->height)), 0, eye_image->height - 1);
        alpha += eye_image->pixel(px, py)[3] / 255.0;
        x += eyes_all.positions[size_t(eyes_all.tris[size_t(f)][k])].x();
      }
    alpha /= double(faces.size() * 3);
    if (alpha < 0.5) continue;  // the transparent cornea shell
    for (int f : faces) {
      eyes.tris.push_back(eyes_all.tris[size_t(f)]);
      for (int k = 0; k < 3; ++k) eyes.uvs.push_back(eyes_all.uvs[3 * size_t(f) + size_t(k)]);
      eye_face_side.push_back(x > 0 ? 0 : 1);
    }
  }
  // Order eye faces: left eye first, then right (stable within a side).
  std::vector<size_t> order(eyes.tris.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return eye_face_side[a] < eye_face_side[b]; });
  Soup eyes_sorted;
  eyes_sorted.positions = eyes.positions;
  std::vector<int> eye_side_sorted;
  for (size_t o : order) {
    eyes_sorted.tris.push_back(eyes.tris[o]);
    for (int k = 0; k < 3; ++k) eyes_sorted.uvs.push_back(eyes.uvs[3 * o + size_t(k)]);
    eye_side_sorted.push_back(eye_face_side[o]);
  }
  const Soup eyes_c = compact(eyes_sorted);
  if (std::count(eye_side_sorted.begin(), eye_side_sorted.end(), 0) == 0 ||
      std::count(eye_side_sorted.begin(), eye_side_sorted.end(), 1) == 0)
    die("expected an eyeball on each side");

  // --- assemble: skin faces, mouth faces, eye_l, eye_r ---
  std::vector<ph::Vec3f> positions = body.positions;
  const int eye_offset = int(positions.size());
  positions.insert(positions.end(), eyes_c.positions.begin(), eyes_c.positions.end());
  std::vector<ph::Vec3i> tris;
  std::vector<ph::Vec2f> uvs;
  std::vector<int> parts;
  const std::vector<std::string> part_names{"skin", "mouth_cavity", "eye_l", "eye_r"};
  for (int pass = 0; pass < 2; ++pass)
    for (size_t f = 0; f < body.tris.size(); ++f) {
      if ((island[f] == mouth_island) != (pass == 1)) continue;
      tris.push_back(body.tris[f]);
      for (int k = 0; k < 3; ++k) uvs.push_back(body.uvs[3 * f + size_t(k)]);
      parts.push_back(pass);
    }
  for (size_t f = 0; f < eyes_c.tris.size(); ++f) {
    tris.push_back(eyes_c.tris[f] + ph::Vec3i::Constant(eye_offset));
    for (int k = 0; k < 3; ++k) uvs.push_back(eyes_c.uvs[3 * f + size_t(k)]);
    parts.push_back(2 + eye_side_sorted[f]);
  }

  // Eyeball spheres and the origin.
  ph::Vec3f centre[2];
  float radius[2];
  for (int side = 0; side < 2; ++side) {
    std::set<int> vs;
    for (size_t f = 0; f < tris.size(); ++f)
      if (parts[f] == 2 + side)
        for (int k = 0; k < 3; ++k) vs.insert(tris[f][k]);
    std::vector<ph::Vec3f> pts;
    for (int v : vs) pts.push_back(positions[size_t(v)]);
    fitSphere(pts, centre[side], radius[side]);
  }
  float zmin = 1e9f, zmax = -1e9f;
  for (int i = 0; i < eye_offset; ++i)
    zmin = std::min(zmin, positions[size_t(i)].z()),
    zmax = std::max(zmax, positions[size_t(i)].z());
  auto round4 = [](float v) { return float(std::round(double(v) * 1e4) * 1e-4); };
  const ph::Vec3f shift(0, -round4(0.5f * (centre[0].y() + centre[1].y())),
                        -round4(0.5f * (zmin + zmax)));
  for (ph::Vec3f& p : positions) p += shift;
  for (auto& c : centre) c += shift;

  auto mesh = ph::Mesh::create(std::move(positions), std::move(tris), std::move(uvs));
  if (!mesh) die(mesh.error().toString());
  mesh->setFaceParts(part_names, parts);
  ph::head_internal::roundPositions(*mesh);
  const uint64_t hash = ph::head_internal::geometryHash(*mesh);
  const std::string hash_hex = ph::head_internal::hashToHex(hash);

  // --- write ---
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  auto check = [](const ph::Status& s) {
    if (!s.ok()) die(s.error().toString());
  };
  check(ph::head_internal::writeTemplateObj(*mesh, out_dir / "head.obj"));
  check(ph::head_internal::writeFileAtomic(out_dir / "eye.png", eye_png));
  json d;
  d["format"] = 1;
  d["source"] = "human.zae (Debian assimp-testmodels, MakeHuman, BSD-3-clause)";
  d["geometry_hash"] = hash_hex;
  d["num_vertices"] = mesh->numVertices();
  d["num_faces"] = mesh->numFaces();
  d["parts"] = json::object();
  for (const std::string& name : part_names) d["parts"][name] = mesh->partFaces(name).size();
  d["neck_cut_y_source"] = kNeckCutY;
  d["origin_shift"] = {shift.x(), shift.y(), shift.z()};
  d["eyeball_center_l"] = {centre[0].x(), centre[0].y(), centre[0].z()};
  d["eyeball_center_r"] = {centre[1].x(), centre[1].y(), centre[1].z()};
  d["eyeball_radius"] = {radius[0], radius[1]};
  check(ph::head_internal::writeFileAtomic(out_dir / "derivation.json", d.dump(2) + "\n"));

  // Annotations: merged, and only if they were made for exactly this geometry.
  json regions = json::object();
  if (!annotations_dir.empty()) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(annotations_dir))
      if (e.path().extension() == ".json") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    json merged;
    merged["geometry_hash"] = hash_hex;
    for (const fs::path& f : files) {
      json j;
      try {
        j = json::parse(readFileBytes(f));
      } catch (const std::exception& e) {
        die(f.string() + ": " + e.what());
      }
      if (j.value("geometry_hash", std::string()) != hash_hex)
        die(f.string() + " was made for geometry " + j.value("geometry_hash", std::string("?")) +
            ", the derived template is " + hash_hex + "; rerun photohead_annotate_template");
      for (auto it = j.begin(); it != j.end(); ++it)
        if (it.key() != "geometry_hash" && it.key() != "comment") merged[it.key()] = it.value();
    }
    check(ph::head_internal::writeFileAtomic(out_dir / "annotations.json", merged.dump() + "\n"));
    if (merged.contains("regions")) regions = merged["regions"];
  }
  // The source skin material has only a diffuse colour. The skin texture is that colour with
  // the lips, brows and mouth interior painted in (from the annotated regions) so synthetic
  // renders show the features a face detector looks for.
  const ph::Image skin = paintSkin(*mesh, regions, skin_colour);
  auto skin_png = ph::encodeImage(skin, "png");
  if (!skin_png) die(skin_png.error().toString());
  check(ph::head_internal::writeFileAtomic(out_dir / "skin.png",
                                           std::string(skin_png->begin(), skin_png->end())));
  std::printf("template: %d vertices, %d faces, hash %s\n", mesh->numVertices(), mesh->numFaces(),
              hash_hex.c_str());
  return 0;
}
