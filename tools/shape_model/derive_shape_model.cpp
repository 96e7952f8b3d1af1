// Derives head/assets/shape_model.bin (head/shape_model.h) from the ICT-FaceKit light model.
// Run by hand; it reads ../shared, which the product never does:
//   build/tools/shape_model/photohead_derive_shape_model \
//     --ict ../shared/datasets/ict-facekit --out head/assets/shape_model.bin [--modes K]
//
// Transfer onto the template's topology (so the rig, UV atlas and annotations stay valid):
//  1. similarity from ICT's 68 iBUG vertices (17..67: the jaw points of the two carry
//     different definitions) onto the template's, which brings ICT into the template's frame;
//  2. non-rigid ICP: the template's skin is deformed by ARAP (fitting/arap_deformer.h) onto
//     ICT's face, head and neck, with the iBUG points 17..67 as handles and, every round, the
//     closest ICT points of compatible normal as further handles;
//  3. every template vertex takes the barycentric point of ICT's surface nearest to its
//     registered position, and carries that point's identity and expression offsets; the
//     eyeballs follow ICT's eyeballs rigidly (their mean offset);
//  4. the report on stderr gives the transfer's loss and the truncation error for several K.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "core/landmarks.h"
#include "core/mesh.h"
#include "fitting/arap_deformer.h"
#include "head/shape_model.h"
#include "head/template_head.h"

namespace {

using namespace ph;
namespace fs = std::filesystem;

constexpr int kHeadAndNeckLast = 11247;  // ICT: face 0..9408, head and neck 9409..11247
constexpr int kNarrowFaceLast = 6705;
constexpr int kMouthSocketLast = 13293;
constexpr int kEyeLeft[2] = {21451, 23020};
constexpr int kEyeRight[2] = {23021, 24590};

struct Ict {
  std::vector<std::string> names;          // shapes.json order
  std::vector<std::vector<Vec3f>> shapes;  // metres; [0] is the neutral
  std::vector<Vec3i> triangles;            // the neutral OBJ's, triangulated
  std::vector<int> ibug;                   // 68 vertex ids
};

Expected<Ict> readIct(const fs::path& dir) {
  Ict ict;
  nlohmann::json meta;
  try {
    std::ifstream in(dir / "shapes.json");
    meta = nlohmann::json::parse(in);
    ict.names = meta.at("shapes").get<std::vector<std::string>>();
    std::ifstream vi(dir / "vertex_indices.json");
    ict.ibug = nlohmann::json::parse(vi).at("idx_to_landmark_verts").get<std::vector<int>>();
  } catch (const std::exception& e) {
    return makeError(ErrorCode::kParseError, std::string("ICT metadata: ") + e.what());
  }
  const int nv = meta.at("vertices").get<int>();
  std::ifstream in(dir / "shapes.f32", std::ios::binary);
  std::vector<float> buf(size_t(nv) * 3);
  for (size_t s = 0; s < ict.names.size(); ++s) {
    if (!in.read(reinterpret_cast<char*>(buf.data()), std::streamsize(buf.size() * 4)))
      return makeError(ErrorCode::kIoError, "shapes.f32 is truncated");
    std::vector<Vec3f> p(static_cast<size_t>(nv));
    for (int v = 0; v < nv; ++v)  // centimetres -> metres
      p[size_t(v)] =
          0.01f * Vec3f(buf[3 * size_t(v)], buf[3 * size_t(v) + 1], buf[3 * size_t(v) + 2]);
    ict.shapes.push_back(std::move(p));
  }
  auto mesh = readMesh(dir / "generic_neutral_mesh.obj");
  if (!mesh) return mesh.error();
  if (mesh->numVertices() != nv) return makeError(ErrorCode::kParseError, "vertex count mismatch");
  ict.triangles.assign(mesh->triangles().begin(), mesh->triangles().end());
  return ict;
}

// Closest points on a fixed triangle set (brute force with box culling: an offline tool).
struct Surface {
  struct Tri {
    Vec3f a, b, c, lo, hi, n;
    int id;
  };
  std::vector<Tri> tris;
  std::vector<char> touches_boundary;  // per tri

  Surface(std::span<const Vec3f> p, std::span<const Vec3i> t, const std::vector<int>& ids) {
    // Boundary edges (used by one triangle) of this triangle subset.
    std::map<std::pair<int, int>, int> edges;
    for (int f : ids)
      for (int k = 0; k < 3; ++k) {
        int a = t[size_t(f)][k], b = t[size_t(f)][(k + 1) % 3];
        ++edges[{std::min(a, b), std::max(a, b)}];
      }
    std::set<int> boundary;
    for (const auto& [e, n] : edges)
      if (n == 1) boundary.insert(e.first), boundary.insert(e.second);
    for (int f : ids) {
      const Vec3i tr = t[size_t(f)];
      Tri x{p[size_t(tr[0])], p[size_t(tr[1])], p[size_t(tr[2])], {}, {}, {}, f};
      x.lo = x.a.cwiseMin(x.b).cwiseMin(x.c);
      x.hi = x.a.cwiseMax(x.b).cwiseMax(x.c);
      x.n = (x.b - x.a).cross(x.c - x.a).normalized();
      tris.push_back(x);
      touches_boundary.push_back(boundary.count(tr[0]) || boundary.count(tr[1]) ||
                                 boundary.count(tr[2]));
    }
  }
  // Index into tris of the nearest triangle, and the nearest point.
  int closest(const Vec3f& p, Vec3f* at) const {
    float best = 1e30f;
    int arg = -1;
    for (size_t i = 0; i < tris.size(); ++i) {
      const Tri& t = tris[i];
      const Vec3f q = p.cwiseMax(t.lo).cwiseMin(t.hi);
      if ((q - p).squaredNorm() >= best) continue;
      const Vec3f c = closestPointOnTriangle(p, t.a, t.b, t.c);
      const float d = (c - p).squaredNorm();
      if (d < best) best = d, arg = int(i), *at = c;
    }
    return arg;
  }
};

Vec3f barycentric(const Vec3f& p, const Vec3f& a, const Vec3f& b, const Vec3f& c) {
  const Vec3f v0 = b - a, v1 = c - a, v2 = p - a;
  const float d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1);
  const float d20 = v2.dot(v0), d21 = v2.dot(v1), den = d00 * d11 - d01 * d01;
  if (std::abs(den) < 1e-20f) return Vec3f(1, 0, 0);
  const float v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  return Vec3f(1 - v - w, v, w);
}

// The bench's metric (bench/e2e): ICT narrow-face points within 100 mm of the nose tip, distance
// to the skin triangles of `mesh`, median in mm of the truth's frame (`to_mm` converts).
double medianDistanceMm(std::span<const Vec3f> truth, int nose_vertex,
                        std::span<const Vec3f> positions, std::span<const Vec3i> triangles,
                        const std::vector<int>& faces, double to_mm) {
  std::vector<int> ids = faces;
  Surface s(positions, triangles, ids);
  std::vector<double> d;
  const Vec3f nose = truth[size_t(nose_vertex)];
  for (int v = 0; v <= kNarrowFaceLast; ++v) {
    const Vec3f p = truth[size_t(v)];
    if ((p - nose).norm() * to_mm > 100.0) continue;
    Vec3f at;
    s.closest(p, &at);
    d.push_back((at - p).norm() * to_mm);
  }
  std::nth_element(d.begin(), d.begin() + long(d.size() / 2), d.end());
  return d[d.size() / 2];
}

// The expression shapes a photo's face most often shows: an open jaw, a smile, raised brows
// and closed eyes; the fit explains them and then drops them.
const std::vector<std::string> kExpressions = {"jawOpen",       "mouthSmile_L",  "mouthSmile_R",
                                               "browInnerUp_L", "browInnerUp_R", "browOuterUp_L",
                                               "browOuterUp_R", "eyeBlink_L",    "eyeBlink_R",
                                               "mouthFunnel",   "mouthPucker"};
constexpr int kIctModes = 100;  // identity modes of the ICT light model

struct Args {
  fs::path ict_dir = "../shared/datasets/ict-facekit", out_path = "head/assets/shape_model.bin";
  int num_modes = 50, rounds = 6;  // 50: the committed asset (bench/RESULTS.md)
};

Args parseArgs(int argc, char** argv) {
  Args args;
  for (int i = 1; i + 1 < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--ict") args.ict_dir = argv[i + 1];
    if (a == "--out") args.out_path = argv[i + 1];
    if (a == "--modes") args.num_modes = std::atoi(argv[i + 1]);
    if (a == "--rounds") args.rounds = std::atoi(argv[i + 1]);
  }
  return args;
}

// Offset of ICT vertex v in shape `shape` from the neutral.
Vec3f deltaOf(const Ict& ict, size_t shape, int v) {
  return Vec3f(ict.shapes[shape][size_t(v)] - ict.shapes[0][size_t(v)]);
}

// The template's barycentric point of iBUG point i at positions x.
Vec3f ibugPointAt(const TemplateHead& tmpl, const std::vector<int>& tmpl_ibug, int i,
                  std::span<const Vec3f> x) {
  const SurfacePoint& sp = tmpl.ibug[size_t(tmpl_ibug[size_t(i)])].point;
  Vec3f at = Vec3f::Zero();
  for (int j = 0; j < 3; ++j)
    if (sp.vertices[j] >= 0) at += sp.weights[j] * x[size_t(sp.vertices[j])];
  return at;
}

// 1. The similarity ICT -> template on the iBUG points 17..67 (applied to all of ICT's shapes).
struct Alignment {
  std::vector<int> tmpl_ibug;  // iBUG index -> index into TemplateHead::ibug
  float scale = 1;             // ICT -> template
  double to_mm = 1;            // template-frame metres -> ICT millimetres
};

Alignment alignIct(Ict& ict, const TemplateHead& tmpl) {
  const Mesh& mesh = tmpl.mesh;
  Alignment al;
  al.tmpl_ibug.assign(68, -1);
  for (size_t f = 0; f < tmpl.ibug.size(); ++f)
    if (auto n = ibugIndex(tmpl.ibug[f].id)) al.tmpl_ibug[size_t(*n)] = int(f);
  Eigen::Matrix3Xf src(3, 51), dst(3, 51);
  for (int i = 17; i < 68; ++i) {
    src.col(i - 17) = ict.shapes[0][size_t(ict.ibug[size_t(i)])];
    dst.col(i - 17) = tmpl.ibug[size_t(al.tmpl_ibug[size_t(i)])].point.position(mesh);
  }
  const Eigen::Matrix4f T = Eigen::umeyama(src, dst, true);
  const Mat3f sR = T.block<3, 3>(0, 0);
  al.scale = std::cbrt(sR.determinant());
  std::fprintf(stderr, "similarity ICT -> template: scale %.4f\n", al.scale);
  for (size_t s = 0; s < ict.shapes.size(); ++s)
    for (Vec3f& p : ict.shapes[s]) p = sR * p + T.block<3, 1>(0, 3);
  al.to_mm = 1000.0 / al.scale;
  return al;
}

// ICT's triangle subsets: face, head and neck (skin), and those plus the mouth socket (inner).
struct IctParts {
  std::vector<int> skin, inner;
};

IctParts ictParts(const Ict& ict) {
  IctParts parts;
  for (size_t f = 0; f < ict.triangles.size(); ++f) {
    const int m = ict.triangles[f].maxCoeff();
    if (m <= kHeadAndNeckLast) parts.skin.push_back(int(f));
    if (m <= kMouthSocketLast) parts.inner.push_back(int(f));
  }
  return parts;
}

// One ICP round's handles: the iBUG anchors, then the skin's closest ICT points.
struct Handles {
  std::vector<int> controls;
  std::vector<Vec3f> targets;
};

Handles icpHandles(const TemplateHead& tmpl, const Ict& ict, const Alignment& al,
                   const std::vector<int>& anchor_vertex, const Surface& skin_surface,
                   const std::vector<int>& skin_vertices, const std::vector<Vec3f>& x, int r) {
  const Mesh& mesh = tmpl.mesh;
  const std::vector<Vec3f>& neutral = ict.shapes[0];
  Mesh cur = mesh;
  cur.setPositions(x);
  const std::vector<Vec3f> normals = cur.vertexNormals();
  // Accept closer matches as the fit converges.
  const float max_dist = (0.03f - 0.004f * float(r)) * al.scale;
  Handles h;
  std::vector<char> is_anchor(size_t(mesh.numVertices()), 0);
  for (int i = 17; i < 68; ++i) {
    if (is_anchor[size_t(anchor_vertex[size_t(i)])]) continue;  // two points, one vertex
    h.controls.push_back(anchor_vertex[size_t(i)]);
    // The handle is the point's dominant vertex; its target is offset so that the template's
    // barycentric point itself (as the benches evaluate it) lands on ICT's vertex.
    const Vec3f at = ibugPointAt(tmpl, al.tmpl_ibug, i, x);
    h.targets.push_back(neutral[size_t(ict.ibug[size_t(i)])] + x[size_t(anchor_vertex[size_t(i)])] -
                        at);
    is_anchor[size_t(anchor_vertex[size_t(i)])] = 1;
  }
  for (int v : skin_vertices) {
    if (is_anchor[size_t(v)]) continue;
    Vec3f at;
    const int t = skin_surface.closest(x[size_t(v)], &at);
    if (t < 0 || skin_surface.touches_boundary[size_t(t)]) continue;
    if ((at - x[size_t(v)]).norm() > max_dist) continue;
    if (skin_surface.tris[size_t(t)].n.dot(normals[size_t(v)]) < 0.5f) continue;
    h.controls.push_back(v);
    h.targets.push_back(at);
  }
  return h;
}

// 2. Non-rigid ICP of the template's skin and mouth cavity onto ICT's face, head and neck;
// returns the registered template positions.
Expected<std::vector<Vec3f>> registerNonRigid(const TemplateHead& tmpl, const Ict& ict,
                                              const Alignment& al, const Surface& skin_surface,
                                              const std::vector<int>& skin_vertices, int rounds) {
  const Mesh& mesh = tmpl.mesh;
  const auto tp = mesh.positions();
  std::vector<int> roi = skin_vertices;
  for (int v : mesh.partVertices("mouth_cavity")) roi.push_back(v);
  std::sort(roi.begin(), roi.end());
  roi.erase(std::unique(roi.begin(), roi.end()), roi.end());
  ArapOptions ao;
  ao.iterations = 4;
  auto arap = ArapDeformer::create(mesh, roi, ao);
  if (!arap) return arap.error();
  std::vector<Vec3f> x(tp.begin(), tp.end());
  std::vector<int> anchor_vertex(68, -1);
  for (int i = 17; i < 68; ++i) {
    const SurfacePoint& sp = tmpl.ibug[size_t(al.tmpl_ibug[size_t(i)])].point;
    int k = 0;
    for (int j = 1; j < 3; ++j)
      if (sp.vertices[j] >= 0 && sp.weights[j] > sp.weights[k]) k = j;
    anchor_vertex[size_t(i)] = sp.vertices[k];
  }
  for (int r = 0; r < rounds; ++r) {
    const Handles h = icpHandles(tmpl, ict, al, anchor_vertex, skin_surface, skin_vertices, x, r);
    arap->resetToRest();
    PH_RETURN_IF_ERROR(arap->setControls(h.controls));
    auto solved = arap->solve(h.targets);
    if (!solved) return solved.error();
    x = *solved;
    std::fprintf(stderr, "ICP round %d: %zu handles\n", r, h.controls.size());
  }
  double sum = 0;
  for (int i = 17; i < 68; ++i)
    sum += (ibugPointAt(tmpl, al.tmpl_ibug, i, x) - ict.shapes[0][size_t(ict.ibug[size_t(i)])])
               .squaredNorm();
  std::fprintf(stderr, "iBUG 17..67 after registration: RMS %.3f mm from ICT's\n",
               std::sqrt(sum / 51) * al.to_mm);
  return x;
}

// The transferred model before truncation: neutral and one column per ICT shape used.
struct Transfer {
  std::vector<Vec3f> neutral;
  Eigen::MatrixXf full;  // 3#V x (kIctModes identities, then kExpressions)
};

// ICT shape indices of the columns: identities, then the expressions.
Expected<std::vector<int>> ictColumns(const Ict& ict) {
  std::vector<int> columns;
  for (int k = 0; k < kIctModes; ++k) columns.push_back(1 + k);
  for (const std::string& e : kExpressions) {
    const auto it = std::find(ict.names.begin(), ict.names.end(), e);
    if (it == ict.names.end())
      return makeError(ErrorCode::kInvalidArgument, "expression " + e + " not in shapes.json");
    columns.push_back(int(it - ict.names.begin()));
  }
  return columns;
}

// Eyeballs: rigid, with ICT's eyeball of the same side (its centroid and mean offset).
void transferEyeballs(const Mesh& mesh, const Ict& ict, const std::vector<int>& columns,
                      double to_mm, Transfer& tr) {
  const auto tp = mesh.positions();
  const std::vector<Vec3f>& neutral = ict.shapes[0];
  for (const char* part : {"eye_l", "eye_r"}) {
    const std::vector<int> ev = mesh.partVertices(part);
    Vec3f tc = Vec3f::Zero();
    for (int v : ev) tc += tp[size_t(v)];
    tc /= float(ev.size());
    int best_side = 0;
    Vec3f centres[2];
    for (int side = 0; side < 2; ++side) {
      const int* range = side == 0 ? kEyeLeft : kEyeRight;
      centres[side] = Vec3f::Zero();
      for (int v = range[0]; v <= range[1]; ++v) centres[side] += neutral[size_t(v)];
      centres[side] /= float(range[1] - range[0] + 1);
    }
    best_side = (centres[0] - tc).norm() < (centres[1] - tc).norm() ? 0 : 1;
    const int* range = best_side == 0 ? kEyeLeft : kEyeRight;
    for (int v : ev) tr.neutral[size_t(v)] = tp[size_t(v)] + centres[best_side] - tc;
    for (size_t c = 0; c < columns.size(); ++c) {
      Vec3f d = Vec3f::Zero();
      for (int v = range[0]; v <= range[1]; ++v) d += deltaOf(ict, size_t(columns[c]), v);
      d /= float(range[1] - range[0] + 1);
      for (int v : ev) tr.full.block<3, 1>(3 * long(v), long(c)) = d;
    }
    std::fprintf(stderr, "%s: moved %.2f mm to ICT's eyeball centre\n", part,
                 (centres[best_side] - tc).norm() * to_mm);
  }
}

// 3. Transfer: every vertex's nearest ICT point carries the ICT offsets.
Expected<Transfer> transferShapes(const Mesh& mesh, const Ict& ict, const IctParts& parts,
                                  const Surface& skin_surface,
                                  const std::vector<int>& skin_vertices,
                                  const std::vector<Vec3f>& x, double to_mm) {
  auto columns = ictColumns(ict);
  if (!columns) return columns.error();
  const int nv = mesh.numVertices();
  const std::vector<Vec3f>& neutral = ict.shapes[0];
  Transfer tr;
  tr.full.resize(3 * long(nv), long(columns->size()));
  tr.full.setZero();
  tr.neutral = x;
  const Surface inner_surface(neutral, ict.triangles, parts.inner);
  const std::vector<int> mouth = mesh.partVertices("mouth_cavity");
  std::vector<char> transferred(size_t(nv), 0);
  for (int pass = 0; pass < 2; ++pass)
    for (int v : pass == 0 ? skin_vertices : mouth) {
      if (transferred[size_t(v)]) continue;
      transferred[size_t(v)] = 1;
      const Surface& s = pass == 0 ? skin_surface : inner_surface;
      Vec3f at;
      const int t = s.closest(x[size_t(v)], &at);
      const Vec3i tri = ict.triangles[size_t(s.tris[size_t(t)].id)];
      const Vec3f b = barycentric(at, neutral[size_t(tri[0])], neutral[size_t(tri[1])],
                                  neutral[size_t(tri[2])]);
      for (size_t c = 0; c < columns->size(); ++c) {
        Vec3f d = Vec3f::Zero();
        for (int k = 0; k < 3; ++k) d += b[k] * deltaOf(ict, size_t((*columns)[c]), tri[k]);
        tr.full.block<3, 1>(3 * long(v), long(c)) = d;
      }
    }
  transferEyeballs(mesh, ict, *columns, to_mm, tr);
  return tr;
}

// 4a. Report: the transfer's loss on the neutral and on random people (100 modes).
void reportTransferLoss(const TemplateHead& tmpl, const Ict& ict, const IctParts& parts,
                        const Alignment& al, const Transfer& tr, std::mt19937_64& rng,
                        std::normal_distribution<float>& normal) {
  const Mesh& mesh = tmpl.mesh;
  const auto tp = mesh.positions();
  const int nv = mesh.numVertices();
  const std::vector<Vec3f>& neutral = ict.shapes[0];
  const std::vector<int> skin_faces = mesh.partFaces("skin");
  const double to_mm = al.to_mm;
  std::fprintf(
      stderr, "transferred neutral vs ICT neutral: median %.3f mm within 100 mm\n",
      medianDistanceMm(neutral, ict.ibug[30], tr.neutral, mesh.triangles(), skin_faces, to_mm));
  for (int p = 0; p < 3; ++p) {
    std::vector<float> w(static_cast<size_t>(kIctModes));
    for (float& z : w) z = normal(rng);
    std::vector<Vec3f> truth = neutral, ours = tr.neutral;
    for (int k = 0; k < kIctModes; ++k) {
      for (size_t v = 0; v < truth.size(); ++v)
        truth[v] += w[size_t(k)] * deltaOf(ict, size_t(1 + k), int(v));
      for (int v = 0; v < nv; ++v)
        ours[size_t(v)] += w[size_t(k)] * tr.full.block<3, 1>(3 * long(v), k);
    }
    // Unfitted neutrals as the e2e bench scores them: similarity on iBUG 17..67 onto the person.
    const auto aligned = [&](std::vector<Vec3f> q, const std::vector<Vec3f>& lm) {
      Eigen::Matrix3Xf a(3, 51), b(3, 51);
      for (int i = 17; i < 68; ++i) {
        a.col(i - 17) = lm[size_t(i)];
        b.col(i - 17) = truth[size_t(ict.ibug[size_t(i)])];
      }
      const Eigen::Matrix4f A = Eigen::umeyama(a, b, true);
      for (Vec3f& y : q) y = A.block<3, 3>(0, 0) * y + A.block<3, 1>(0, 3);
      return q;
    };
    std::vector<Vec3f> lm_ict(68), lm_ours(68);
    Mesh mn = mesh;
    mn.setPositions(tr.neutral);
    for (int i = 17; i < 68; ++i) {
      lm_ict[size_t(i)] = neutral[size_t(ict.ibug[size_t(i)])];
      lm_ours[size_t(i)] = tmpl.ibug[size_t(al.tmpl_ibug[size_t(i)])].point.position(mn);
    }
    std::fprintf(stderr, "  unfitted, aligned: ICT neutral %.3f mm, transferred neutral %.3f mm\n",
                 medianDistanceMm(truth, ict.ibug[30], aligned(neutral, lm_ict), ict.triangles,
                                  parts.skin, to_mm),
                 medianDistanceMm(truth, ict.ibug[30], aligned(tr.neutral, lm_ours),
                                  mesh.triangles(), skin_faces, to_mm));
    std::fprintf(stderr, "random person %d (100 modes): transferred %.3f mm, template %.3f mm\n", p,
                 medianDistanceMm(truth, ict.ibug[30], ours, mesh.triangles(), skin_faces, to_mm),
                 medianDistanceMm(truth, ict.ibug[30], tp, mesh.triangles(), skin_faces, to_mm));
  }
}

// 4b. Truncation: people drawn with all 100 modes, least-squares projection onto the first K
// transferred modes, RMS residual over the skin vertices within 100 mm of the nose tip.
void reportTruncation(const Ict& ict, const Transfer& tr, const std::vector<int>& skin_vertices,
                      double to_mm, std::mt19937_64& rng, std::normal_distribution<float>& normal) {
  const Vec3f nose = ict.shapes[0][size_t(ict.ibug[30])];
  std::vector<long> rows;
  for (int v : skin_vertices)
    if ((tr.neutral[size_t(v)] - nose).norm() * to_mm <= 100.0)
      for (int k = 0; k < 3; ++k) rows.push_back(3 * long(v) + k);
  Eigen::MatrixXf B(long(rows.size()), kIctModes);
  for (size_t i = 0; i < rows.size(); ++i) B.row(long(i)) = tr.full.row(rows[i]).head(kIctModes);
  for (int k : {10, 20, 30, 40, 50, 60, 70, 80, 100}) {
    double sum = 0;
    const int people = 20;
    const Eigen::MatrixXf Bk = B.leftCols(k);
    const auto qr = Bk.colPivHouseholderQr();
    for (int p = 0; p < people; ++p) {
      Eigen::VectorXf w(kIctModes);
      for (long i = 0; i < w.size(); ++i) w[i] = normal(rng);
      const Eigen::VectorXf y = B * w;
      const Eigen::VectorXf r = y - Bk * qr.solve(y);
      sum += r.squaredNorm() / double(rows.size() / 3);
    }
    std::fprintf(stderr, "K = %3d: truncation RMS %.3f mm per vertex (%d people)\n", k,
                 std::sqrt(sum / people) * to_mm, people);
  }
  for (int k : {0, 1, 9, 29, 49, 59, 79, 99})
    std::fprintf(stderr, "mode %d: RMS %.3f mm\n", k,
                 std::sqrt(B.col(k).squaredNorm() / double(rows.size() / 3)) * to_mm);
}

// 5. The first num_modes identity modes and the expressions, quantised and written.
Status writeModel(const Transfer& tr, int num_modes, const fs::path& out_path) {
  const long nv = long(tr.neutral.size());
  const long ne = long(kExpressions.size());
  ShapeModel model;
  model.neutral = tr.neutral;
  model.num_identity = num_modes;
  model.expression_names = kExpressions;
  model.basis.resize(3 * nv, num_modes + ne);
  model.basis.leftCols(num_modes) = tr.full.leftCols(num_modes);
  model.basis.rightCols(ne) = tr.full.rightCols(ne);
  PH_RETURN_IF_ERROR(writeShapeModel(model, out_path));
  std::fprintf(stderr, "wrote %s: %d vertices, %d modes, %zu expressions, %ju bytes\n",
               out_path.c_str(), int(nv), num_modes, kExpressions.size(),
               uintmax_t(fs::file_size(out_path)));
  return Status::success();
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parseArgs(argc, argv);
  auto ict_or = readIct(args.ict_dir);
  auto tmpl = loadTemplateHead();
  if (!ict_or || !tmpl) {
    std::cerr << (ict_or ? tmpl.error() : ict_or.error()).toString() << "\n";
    return 1;
  }
  Ict& ict = *ict_or;
  if (args.num_modes < 1 || args.num_modes > kIctModes) {
    std::cerr << "--modes must be 1..100\n";
    return 2;
  }
  const Mesh& mesh = tmpl->mesh;
  const Alignment al = alignIct(ict, *tmpl);
  const IctParts parts = ictParts(ict);
  const Surface skin_surface(ict.shapes[0], ict.triangles, parts.skin);
  const std::vector<int> skin_vertices = mesh.partVertices("skin");
  std::fprintf(stderr, "unfitted template vs ICT neutral: median %.3f mm within 100 mm\n",
               medianDistanceMm(ict.shapes[0], ict.ibug[30], mesh.positions(), mesh.triangles(),
                                mesh.partFaces("skin"), al.to_mm));
  auto x = registerNonRigid(*tmpl, ict, al, skin_surface, skin_vertices, args.rounds);
  if (!x) {
    std::cerr << x.error().toString() << "\n";
    return 1;
  }
  auto tr = transferShapes(mesh, ict, parts, skin_surface, skin_vertices, *x, al.to_mm);
  if (!tr) {
    std::cerr << tr.error().toString() << "\n";
    return 1;
  }
  std::mt19937_64 rng(7);
  std::normal_distribution<float> normal(0, 1);
  reportTransferLoss(*tmpl, ict, parts, al, *tr, rng, normal);
  reportTruncation(ict, *tr, skin_vertices, al.to_mm, rng, normal);
  if (Status s = writeModel(*tr, args.num_modes, args.out_path); !s.ok()) {
    std::cerr << s.error().toString() << "\n";
    return 1;
  }
  return 0;
}
