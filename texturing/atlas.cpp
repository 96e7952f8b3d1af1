#include "texturing/atlas.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace ph {
namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void join(int a, int b) { parent[find(a)] = find(b); }
};

float cross2(const Vec2f& a, const Vec2f& b) { return a.x() * b.y() - a.y() * b.x(); }

// Andrew's monotone chain; returns the hull counter-clockwise.
std::vector<Vec2f> convexHull(std::vector<Vec2f> p) {
  std::sort(p.begin(), p.end(), [](const Vec2f& a, const Vec2f& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  std::vector<Vec2f> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross2(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross2(h[k - 1] - h[k - 2], p[i - 1] - h[k - 2]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// Rotation angle that minimises the bounding-box area: one hull edge lies on the box.
float minAreaAngle(const std::vector<Vec2f>& hull) {
  float best_area = INFINITY, best_angle = 0.0f;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Vec2f e = hull[(i + 1) % hull.size()] - hull[i];
    if (e.norm() < 1e-12f) continue;
    const float angle = -std::atan2(e.y(), e.x());
    const Eigen::Rotation2Df r(angle);
    Eigen::AlignedBox2f box;
    for (const Vec2f& p : hull) box.extend(r * p);
    if (box.volume() < best_area) {
      best_area = box.volume();
      best_angle = angle;
    }
  }
  return best_angle;
}

// Skyline bottom-left packing of w x h rectangles into a width x height bin. Returns false when
// something does not fit. pos receives the lower-left corners; rot whether a rect was turned.
bool skylinePack(const std::vector<Vec2f>& sizes, float width, float height, bool allow_rotation,
                 std::vector<Vec2f>* pos, std::vector<uint8_t>* rot) {
  struct Segment {
    float x, y, w;
  };
  std::vector<Segment> sky = {{0.0f, 0.0f, width}};
  std::vector<int> order(sizes.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return std::max(sizes[a].x(), sizes[a].y()) > std::max(sizes[b].x(), sizes[b].y());
  });
  pos->assign(sizes.size(), Vec2f::Zero());
  rot->assign(sizes.size(), 0);
  for (int r : order) {
    float best_top = INFINITY, best_x = 0, best_y = 0;
    int best_seg = -1;
    bool best_rot = false;
    for (int turn = 0; turn < (allow_rotation ? 2 : 1); ++turn) {
      const float w = turn ? sizes[r].y() : sizes[r].x();
      const float h = turn ? sizes[r].x() : sizes[r].y();
      for (size_t s = 0; s < sky.size(); ++s) {
        if (sky[s].x + w > width + 1e-4f) break;
        // The rect rests on the highest segment it spans.
        float y = 0.0f, covered = 0.0f;
        for (size_t t = s; t < sky.size() && covered < w - 1e-6f; ++t) {
          y = std::max(y, sky[t].y);
          covered += sky[t].w;
        }
        if (y + h > height + 1e-4f) continue;
        if (y + h < best_top - 1e-6f || (std::abs(y + h - best_top) < 1e-6f && sky[s].x < best_x)) {
          best_top = y + h;
          best_x = sky[s].x;
          best_y = y;
          best_seg = int(s);
          best_rot = turn;
        }
      }
    }
    if (best_seg < 0) return false;
    const float w = best_rot ? sizes[r].y() : sizes[r].x();
    (*pos)[r] = Vec2f(best_x, best_y);
    (*rot)[r] = best_rot;
    // Replace the spanned part of the skyline by the rect's top.
    std::vector<Segment> next;
    for (const Segment& seg : sky) {
      const float a = seg.x, b = seg.x + seg.w;
      if (b <= best_x + 1e-6f || a >= best_x + w - 1e-6f) {
        next.push_back(seg);
        continue;
      }
      if (a < best_x) next.push_back({a, seg.y, best_x - a});
      if (b > best_x + w) next.push_back({best_x + w, seg.y, b - best_x - w});
    }
    next.push_back({best_x, best_top, w});
    std::sort(next.begin(), next.end(),
              [](const Segment& p, const Segment& q) { return p.x < q.x; });
    // Merge equal-height neighbours to keep the skyline short.
    sky.clear();
    for (const Segment& seg : next) {
      if (!sky.empty() && std::abs(sky.back().y - seg.y) < 1e-6f)
        sky.back().w += seg.w;
      else
        sky.push_back(seg);
    }
  }
  return true;
}

}  // namespace

Status AtlasOptions::check() const {
  if (size != 1024 && size != 2048 && size != 4096)
    return makeError(ErrorCode::kInvalidArgument, "atlas size must be 1024, 2048 or 4096");
  if (gutter_px < 0 || gutter_px > size / 16)
    return makeError(ErrorCode::kInvalidArgument, "atlas gutter_px must be in 0..size/16");
  for (const auto& [name, d] : part_density)
    if (!(d > 0.0f && d <= 4.0f))
      return makeError(ErrorCode::kInvalidArgument,
                       "atlas part density must be in (0, 4]: " + name);
  return {};
}

std::vector<std::vector<int>> uvIslands(const Mesh& mesh) {
  const auto tris = mesh.triangles();
  const auto uvs = mesh.cornerUvs();
  const auto parts = mesh.faceParts();
  const int nf = mesh.numFaces();
  UnionFind uf(nf);
  // Undirected edge -> (face, corner of the edge's first vertex) seen so far.
  std::map<std::pair<int, int>, std::vector<std::pair<int, int>>> edges;
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = tris[f][k], b = tris[f][(k + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}].push_back({f, k});
    }
  auto cornerUv = [&](int f, int v) {
    for (int k = 0; k < 3; ++k)
      if (tris[f][k] == v) return uvs[3 * f + k];
    return Vec2f(NAN, NAN);
  };
  for (const auto& [edge, users] : edges)
    for (size_t i = 0; i < users.size(); ++i)
      for (size_t j = i + 1; j < users.size(); ++j) {
        const int f = users[i].first, g = users[j].first;
        if (parts[f] != parts[g]) continue;
        if ((cornerUv(f, edge.first) - cornerUv(g, edge.first)).norm() < 1e-6f &&
            (cornerUv(f, edge.second) - cornerUv(g, edge.second)).norm() < 1e-6f)
          uf.join(f, g);
      }
  std::map<int, std::vector<int>> groups;
  for (int f = 0; f < nf; ++f) groups[uf.find(f)].push_back(f);
  std::vector<std::vector<int>> out;
  for (auto& [root, faces] : groups) out.push_back(std::move(faces));
  return out;
}

Expected<Atlas> buildAtlas(const Mesh& mesh, const AtlasOptions& options) {
  PH_RETURN_IF_ERROR(options.check());
  if (!mesh.hasUvs() || mesh.numFaces() == 0)
    return makeError(ErrorCode::kInvalidMesh, "buildAtlas: the mesh has no corner UVs");
  const auto tris = mesh.triangles();
  const auto pos = mesh.positions();
  const auto uvs = mesh.cornerUvs();
  const auto parts = mesh.faceParts();
  const int nf = mesh.numFaces();

  Atlas atlas;
  atlas.size = options.size;
  atlas.corner_uvs.assign(size_t(nf) * 3, Vec2f::Zero());
  atlas.face_island.assign(nf, -1);

  // Per island: local 2D coordinates (#faces*3, scaled to metres), oriented to a minimal box.
  std::vector<std::vector<Vec2f>> local;
  std::vector<Vec2f> extents;
  for (auto& faces : uvIslands(mesh)) {
    AtlasIsland island;
    island.part = parts[faces[0]];
    float uv_area = 0.0f;
    for (int f : faces) {
      const Vec3f& a = pos[tris[f][0]];
      island.area_3d += 0.5f * (pos[tris[f][1]] - a).cross(pos[tris[f][2]] - a).norm();
      uv_area += 0.5f * std::abs(cross2(uvs[3 * f + 1] - uvs[3 * f], uvs[3 * f + 2] - uvs[3 * f]));
    }
    std::vector<Vec2f> pts(faces.size() * 3);
    if (uv_area > 1e-10f && island.area_3d > 0.0f) {
      const float s = std::sqrt(island.area_3d / uv_area);  // UV units -> metres
      for (size_t i = 0; i < faces.size(); ++i)
        for (int k = 0; k < 3; ++k) pts[3 * i + k] = uvs[3 * faces[i] + k] * s;
    } else {
      // Degenerate source UVs: project onto the island's best-fit plane.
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
      for (size_t i = 0; i < faces.size(); ++i)
        for (int k = 0; k < 3; ++k) {
          const Vec3f d = pos[tris[faces[i]][k]] - mean;
          pts[3 * i + k] = Vec2f(d.dot(e1), d.dot(e2));
        }
    }
    float density = 1.0f;
    for (const auto& [name, d] : options.part_density)
      if (name == mesh.partNames()[island.part]) density = d;
    for (Vec2f& p : pts) p *= density;
    if (options.allow_rotation) {
      const Eigen::Rotation2Df r(minAreaAngle(convexHull(pts)));
      for (Vec2f& p : pts) p = r * p;
    }
    Eigen::AlignedBox2f box;
    for (const Vec2f& p : pts) box.extend(p);
    for (Vec2f& p : pts) p -= box.min();
    island.faces = std::move(faces);
    extents.push_back(box.sizes().cwiseMax(1e-6f));
    local.push_back(std::move(pts));
    atlas.islands.push_back(std::move(island));
  }

  // Largest texels-per-metre at which everything fits: bisection on the scale.
  const float n = float(options.size), gutter = float(options.gutter());
  float total = 0.0f;
  for (const Vec2f& e : extents) total += e.x() * e.y();
  float lo = 0.0f, hi = n / std::sqrt(total);  // the boxes' area bounds the scale from above
  std::vector<Vec2f> sizes(extents.size()), best_pos, trial_pos;
  std::vector<uint8_t> best_rot, trial_rot;
  auto fits = [&](float scale) {
    for (size_t i = 0; i < extents.size(); ++i)
      sizes[i] = extents[i] * scale + Vec2f::Constant(gutter);
    // The bin gets one gutter more so islands at the far border also keep half a gutter free.
    return skylinePack(sizes, n - gutter, n - gutter, options.allow_rotation, &trial_pos,
                       &trial_rot);
  };
  for (int it = 0; it < 40; ++it) {
    const float mid = 0.5f * (lo + hi);
    if (fits(mid)) {
      lo = mid;
      best_pos = trial_pos;
      best_rot = trial_rot;
    } else {
      hi = mid;
    }
  }
  if (best_pos.empty())
    return makeError(ErrorCode::kInvalidMesh, "buildAtlas: the islands cannot be packed");
  atlas.texels_per_metre = lo;

  double covered = 0.0;
  for (size_t i = 0; i < atlas.islands.size(); ++i) {
    AtlasIsland& island = atlas.islands[i];
    island.rotated = best_rot[i];
    const Vec2f origin = best_pos[i] + Vec2f::Constant(gutter);  // lower-left, texels from v=0
    const Vec2f e = extents[i] * lo;
    island.box = Eigen::AlignedBox2f(origin, origin + (island.rotated ? Vec2f(e.y(), e.x()) : e));
    for (size_t j = 0; j < island.faces.size(); ++j) {
      const int f = island.faces[j];
      atlas.face_island[f] = int(i);
      for (int k = 0; k < 3; ++k) {
        Vec2f p = local[i][3 * j + k] * lo;
        if (island.rotated) p = Vec2f(e.y() - p.y(), p.x());  // 90 degrees, still inside the box
        atlas.corner_uvs[3 * f + k] = (origin + p) / n;
      }
      const Vec2f* c = &atlas.corner_uvs[3 * f];
      covered += 0.5 * std::abs(cross2(c[1] - c[0], c[2] - c[0]));
    }
  }
  atlas.fill = float(covered);
  return atlas;
}

}  // namespace ph
