#include "texturing/atlas.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <span>

#include "core/union_find.h"
#include "texturing/internal/atlas_pack.h"
#include "texturing/internal/mesh_edges.h"

namespace ph {
namespace {

using internal::cross2;
using internal::IslandShape;
using internal::Packing;

// Extra cuts behind the ears: the back of the head becomes two islands of its own, which
// makes the remaining head island narrow enough to pack well. Seams stay in the hair.
// #F zone (0 main, 1 and 2 the back's two sides); empty when back_cut_deg is 0.
std::vector<int> backCutZones(const Mesh& mesh, float back_cut_deg) {
  if (back_cut_deg <= 0.0f) return {};
  const auto tris = mesh.triangles();
  const auto pos = mesh.positions();
  const int nf = mesh.numFaces();
  Eigen::AlignedBox3f box;
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) box.extend(pos[tris[f][k]]);
  const Vec3f c = box.center();
  const float cut = back_cut_deg * float(M_PI) / 180.0f;
  std::vector<int> zone(nf, 0);
  for (int f = 0; f < nf; ++f) {
    const Vec3f p = (pos[tris[f][0]] + pos[tris[f][1]] + pos[tris[f][2]]) / 3.0f;
    const float azimuth = std::atan2(p.x() - c.x(), p.z() - c.z());
    zone[f] = azimuth > cut ? 1 : azimuth < -cut ? 2 : 0;
  }
  return zone;
}

// Degenerate source UVs: the island's corners projected onto its best-fit plane.
std::vector<Vec2f> planarProjection(const Mesh& mesh, const std::vector<int>& faces) {
  const auto tris = mesh.triangles();
  const auto pos = mesh.positions();
  Vec3f mean = Vec3f::Zero();
  for (int f : faces)
    for (int k = 0; k < 3; ++k) mean += pos[tris[f][k]];
  mean /= float(faces.size() * 3);
  Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
  for (int f : faces)
    for (int k = 0; k < 3; ++k) {
      const Vec3f d = pos[tris[f][k]] - mean;
      cov += d * d.transpose();
    }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig(cov);
  const Vec3f e1 = eig.eigenvectors().col(2), e2 = eig.eigenvectors().col(1);
  std::vector<Vec2f> pts(faces.size() * 3);
  for (size_t i = 0; i < faces.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const Vec3f d = pos[tris[faces[i]][k]] - mean;
      pts[3 * i + k] = Vec2f(d.dot(e1), d.dot(e2));
    }
  return pts;
}

// One island's corners in metres (its source UVs scaled to its 3D area, or a planar
// projection), scaled by its part's density and turned to a minimal box at the origin.
IslandShape shapeIsland(const Mesh& mesh, const AtlasOptions& options, AtlasIsland* island) {
  const auto tris = mesh.triangles();
  const auto pos = mesh.positions();
  const auto uvs = mesh.cornerUvs();
  const std::vector<int>& faces = island->faces;
  float uv_area = 0.0f;
  for (int f : faces) {
    const Vec3f& a = pos[tris[f][0]];
    island->area_3d += 0.5f * (pos[tris[f][1]] - a).cross(pos[tris[f][2]] - a).norm();
    uv_area += 0.5f * std::abs(cross2(uvs[3 * f + 1] - uvs[3 * f], uvs[3 * f + 2] - uvs[3 * f]));
  }
  IslandShape shape;
  std::vector<Vec2f>& pts = shape.pts;
  // Below this UV area (in [0,1]^2 units) the source UVs of an island are treated as absent.
  constexpr float kMinUvArea = 1e-10f;
  if (uv_area > kMinUvArea && island->area_3d > 0.0f) {
    pts.resize(faces.size() * 3);
    const float s = std::sqrt(island->area_3d / uv_area);  // UV units -> metres
    for (size_t i = 0; i < faces.size(); ++i)
      for (int k = 0; k < 3; ++k) pts[3 * i + k] = uvs[3 * faces[i] + k] * s;
  } else {
    pts = planarProjection(mesh, faces);
  }
  float density = 1.0f;
  for (const auto& [name, d] : options.part_density)
    if (name == mesh.partNames()[island->part]) density = d;
  for (Vec2f& p : pts) p *= density;
  if (options.allow_rotation) {
    const Eigen::Rotation2Df r(internal::minAreaAngle(internal::convexHull(pts)));
    for (Vec2f& p : pts) p = r * p;
  }
  Eigen::AlignedBox2f box;
  for (const Vec2f& p : pts) box.extend(p);
  for (Vec2f& p : pts) p -= box.min();
  shape.extent = box.sizes().cwiseMax(1e-6f);  // a flat island still gets a box
  return shape;
}

// Final corner UVs, island boxes and fill from the chosen packing.
void layOut(const std::vector<IslandShape>& shapes, const Packing& packing, Atlas* atlas) {
  const float n = float(atlas->size), scale = packing.scale;
  atlas->texels_per_metre = scale;
  double covered = 0.0;
  for (size_t i = 0; i < atlas->islands.size(); ++i) {
    AtlasIsland& island = atlas->islands[i];
    const Vec2f& origin = packing.origin[i];
    island.rotated = packing.quarter[i] & 1;
    const Vec2f e = shapes[i].extent * scale;
    island.box = Eigen::AlignedBox2f(origin, origin + (island.rotated ? Vec2f(e.y(), e.x()) : e));
    for (size_t j = 0; j < island.faces.size(); ++j) {
      const int f = island.faces[j];
      atlas->face_island[f] = int(i);
      for (int k = 0; k < 3; ++k)
        atlas->corner_uvs[3 * f + k] =
            (origin + internal::turn(shapes[i].pts[3 * j + k] * scale, e, packing.quarter[i])) / n;
      const Vec2f* c = &atlas->corner_uvs[3 * f];
      covered += 0.5 * std::abs(cross2(c[1] - c[0], c[2] - c[0]));
    }
  }
  atlas->fill = float(covered);
}

}  // namespace

Status AtlasOptions::check() const {
  auto invalid = [](const std::string& m) { return makeError(ErrorCode::kInvalidArgument, m); };
  if (size != 1024 && size != 2048 && size != 4096)
    return invalid("atlas size must be 1024, 2048 or 4096");
  if (!(back_cut_deg == 0.0f || (back_cut_deg >= 60.0f && back_cut_deg < 180.0f)))
    return invalid("atlas back_cut_deg must be 0 or in [60, 180)");
  if (gutter_divisor < 16 || gutter_divisor > 1024)
    return invalid("atlas gutter_divisor must be in 16..1024");
  if (gutter_px < 0 || gutter_px > size / 16 || gutter() < 1)
    return invalid("atlas gutter_px must be in 0..size/16 (and the gutter at least 1)");
  for (const auto& [name, d] : part_density)
    if (!(d > 0.0f && d <= 4.0f)) return invalid("atlas part density must be in (0, 4]: " + name);
  if (box_search_steps < 1 || box_search_steps > 64)
    return invalid("atlas box_search_steps must be in 1..64");
  if (!(mask_search_start > 0.0f && mask_search_start <= 1.0f))
    return invalid("atlas mask_search_start must be in (0, 1]");
  if (mask_search_steps < 0 || mask_search_steps > 64)
    return invalid("atlas mask_search_steps must be in 0..64");
  if (!(mask_search_stop_ratio > 1.0f)) return invalid("atlas mask_search_stop_ratio must be > 1");
  return {};
}

std::vector<std::vector<int>> uvIslands(const Mesh& mesh, std::span<const int> face_zone) {
  const auto tris = mesh.triangles();
  const auto uvs = mesh.cornerUvs();
  const auto parts = mesh.faceParts();
  const int nf = mesh.numFaces();
  UnionFind uf(nf);
  auto cornerUv = [&](int f, int v) {
    return internal::cornerUv(tris, uvs, f, v, Vec2f(NAN, NAN));
  };
  for (const auto& [edge, users] : internal::edgeFaces(tris))
    for (size_t i = 0; i < users.size(); ++i)
      for (size_t j = i + 1; j < users.size(); ++j) {
        const int f = users[i], g = users[j];
        if (parts[f] != parts[g]) continue;
        if (!face_zone.empty() && face_zone[f] != face_zone[g]) continue;
        if ((cornerUv(f, edge.first) - cornerUv(g, edge.first)).norm() < internal::kSameUv &&
            (cornerUv(f, edge.second) - cornerUv(g, edge.second)).norm() < internal::kSameUv)
          uf.join(f, g);
      }
  std::map<int, std::vector<int>> groups;
  for (int f = 0; f < nf; ++f) groups[uf.find(f)].push_back(f);
  std::vector<std::vector<int>> out;
  for (auto& [root, faces] : groups) out.push_back(std::move(faces));
  return out;
}

// Islands (source UV charts plus the back cuts) -> shapes in metres -> box packing ->
// mask packing when it allows a larger scale -> corner UVs.
Expected<Atlas> buildAtlas(const Mesh& mesh, const AtlasOptions& options) {
  PH_RETURN_IF_ERROR(options.check());
  if (!mesh.hasUvs() || mesh.numFaces() == 0)
    return makeError(ErrorCode::kInvalidMesh, "buildAtlas: the mesh has no corner UVs");
  const int nf = mesh.numFaces();
  Atlas atlas;
  atlas.size = options.size;
  atlas.corner_uvs.assign(size_t(nf) * 3, Vec2f::Zero());
  atlas.face_island.assign(nf, -1);
  std::vector<IslandShape> shapes;
  for (auto& faces : uvIslands(mesh, backCutZones(mesh, options.back_cut_deg))) {
    AtlasIsland island;
    island.part = mesh.faceParts()[faces[0]];
    island.faces = std::move(faces);
    shapes.push_back(shapeIsland(mesh, options, &island));
    atlas.islands.push_back(std::move(island));
  }
  Packing packing = internal::packBoxes(shapes, options);
  if (packing.origin.empty())
    return makeError(ErrorCode::kInvalidMesh, "buildAtlas: the islands cannot be packed");
  // Occupancy-mask packing on a grid of gutter-sized cells usually does better for the
  // irregular head islands; keep it when it allows a larger scale.
  if (options.use_mask_packing) {
    Packing masks = internal::packMasks(shapes, packing.scale, options);
    if (masks.scale > packing.scale) packing = std::move(masks);
  }
  layOut(shapes, packing, &atlas);
  return atlas;
}

}  // namespace ph
