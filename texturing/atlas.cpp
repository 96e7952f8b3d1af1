#include "texturing/atlas.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <bitset>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <span>

#include "core/union_find.h"

namespace ph {
namespace {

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

// Turns island-local points (box [0,w] x [0,h]) by `quarter` quarter turns, keeping them in
// the turned box's positive quadrant.
Vec2f turn(const Vec2f& p, const Vec2f& e, int quarter) {
  switch (quarter & 3) {
    case 1:
      return Vec2f(e.y() - p.y(), p.x());
    case 2:
      return Vec2f(e.x() - p.x(), e.y() - p.y());
    case 3:
      return Vec2f(p.y(), e.x() - p.x());
    default:
      return p;
  }
}

using Row = std::bitset<256>;

// Occupancy of an island on a grid of `cell`-texel cells: every cell a triangle's box touches,
// grown by one cell (the gutter). Cell (0,0) is one cell left/below the island's origin.
std::vector<Row> islandMask(const std::vector<Vec2f>& pts, const Vec2f& extent, float scale,
                            int quarter, float cell, int* w, int* h) {
  const Vec2f e = extent * scale;
  const Vec2f te = (quarter & 1) ? Vec2f(e.y(), e.x()) : e;
  *w = int(std::floor(te.x() / cell)) + 3;
  *h = int(std::floor(te.y() / cell)) + 3;
  if (*w > 256 || *h > 256) return {};
  std::vector<Row> core(*h), out(*h);
  for (size_t t = 0; t + 2 < pts.size(); t += 3) {
    Eigen::AlignedBox2f b;
    for (int k = 0; k < 3; ++k) b.extend(turn(pts[t + k] * scale, e, quarter));
    const int x0 = int(std::floor(b.min().x() / cell)) + 1,
              x1 = int(std::floor(b.max().x() / cell)) + 1;
    const int y0 = int(std::floor(b.min().y() / cell)) + 1,
              y1 = int(std::floor(b.max().y() / cell)) + 1;
    for (int y = std::max(0, y0); y <= std::min(*h - 1, y1); ++y)
      for (int x = std::max(0, x0); x <= std::min(*w - 1, x1); ++x) core[y].set(x);
  }
  for (int y = 0; y < *h; ++y) {
    Row r = core[y] | (core[y] << 1) | (core[y] >> 1);
    if (y > 0) r |= core[y - 1] | (core[y - 1] << 1) | (core[y - 1] >> 1);
    if (y + 1 < *h) r |= core[y + 1] | (core[y + 1] << 1) | (core[y + 1] >> 1);
    out[y] = r;
  }
  return out;
}

// Bottom-left placement of the islands' occupancy masks on a grid x grid board; islands nest
// into each other's concavities, which boxes cannot. pos receives each island's origin in
// texels, quarter its turn.
bool bitmapPack(const std::vector<std::vector<Vec2f>>& local, const std::vector<Vec2f>& extents,
                const std::vector<float>& areas, float scale, int grid, float cell,
                bool allow_rotation, std::vector<Vec2f>* pos, std::vector<int>* quarter) {
  std::vector<int> order(local.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return areas[a] > areas[b]; });
  std::vector<Row> board(grid);
  pos->assign(local.size(), Vec2f::Zero());
  quarter->assign(local.size(), 0);
  for (int i : order) {
    int best_top = INT32_MAX, best_x = 0, best_y = 0, best_q = -1, bw = 0, bh = 0;
    std::vector<Row> best_mask;
    for (int q = 0; q < (allow_rotation ? 4 : 1); ++q) {
      int w, h;
      std::vector<Row> mask = islandMask(local[i], extents[i], scale, q, cell, &w, &h);
      if (mask.empty() || w > grid || h > grid) continue;
      bool found = false;
      for (int y = 0; y + h <= grid && !found && y + h < best_top; ++y)
        for (int x = 0; x + w <= grid; ++x) {
          bool clash = false;
          for (int r = 0; r < h && !clash; ++r) clash = ((mask[r] << x) & board[y + r]).any();
          if (clash) continue;
          if (y + h < best_top || (y + h == best_top && x < best_x)) {
            best_top = y + h, best_x = x, best_y = y, best_q = q, bw = w, bh = h;
            best_mask = mask;
          }
          found = true;
          break;
        }
    }
    if (best_q < 0) return false;
    for (int r = 0; r < bh; ++r) board[best_y + r] |= best_mask[r] << best_x;
    (void)bw;
    (*pos)[i] = Vec2f((best_x + 1) * cell, (best_y + 1) * cell);
    (*quarter)[i] = best_q;
  }
  return true;
}

}  // namespace

Status AtlasOptions::check() const {
  if (size != 1024 && size != 2048 && size != 4096)
    return makeError(ErrorCode::kInvalidArgument, "atlas size must be 1024, 2048 or 4096");
  if (!(back_cut_deg == 0.0f || (back_cut_deg >= 60.0f && back_cut_deg < 180.0f)))
    return makeError(ErrorCode::kInvalidArgument, "atlas back_cut_deg must be 0 or in [60, 180)");
  if (gutter_px < 0 || gutter_px > size / 16)
    return makeError(ErrorCode::kInvalidArgument, "atlas gutter_px must be in 0..size/16");
  for (const auto& [name, d] : part_density)
    if (!(d > 0.0f && d <= 4.0f))
      return makeError(ErrorCode::kInvalidArgument,
                       "atlas part density must be in (0, 4]: " + name);
  return {};
}

std::vector<std::vector<int>> uvIslands(const Mesh& mesh, std::span<const int> face_zone) {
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
        if (!face_zone.empty() && face_zone[f] != face_zone[g]) continue;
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
  // Extra cuts behind the ears: the back of the head becomes two islands of its own, which
  // makes the remaining head island narrow enough to pack well. Seams stay in the hair.
  std::vector<int> zone;
  if (options.back_cut_deg > 0.0f) {
    Eigen::AlignedBox3f box;
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) box.extend(pos[tris[f][k]]);
    const Vec3f c = box.center();
    const float cut = options.back_cut_deg * float(M_PI) / 180.0f;
    zone.assign(nf, 0);
    for (int f = 0; f < nf; ++f) {
      const Vec3f p = (pos[tris[f][0]] + pos[tris[f][1]] + pos[tris[f][2]]) / 3.0f;
      const float azimuth = std::atan2(p.x() - c.x(), p.z() - c.z());
      zone[f] = azimuth > cut ? 1 : azimuth < -cut ? 2 : 0;
    }
  }
  for (auto& faces : uvIslands(mesh, zone)) {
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
  // Box packing as the baseline; origins in texels (lower-left corner of the island's box).
  std::vector<Vec2f> origin(extents.size());
  std::vector<int> quarter(extents.size());
  for (size_t i = 0; i < extents.size(); ++i) {
    origin[i] = best_pos[i] + Vec2f::Constant(gutter);
    quarter[i] = best_rot[i] ? 1 : 0;
  }
  float scale = lo;
  // Occupancy-mask packing on a grid of gutter-sized cells usually does better for the
  // irregular head islands; keep it when it allows a larger scale.
  if (options.use_mask_packing) {
    const int grid = std::min(256, int(n / gutter));
    const float cell = n / float(grid);
    std::vector<float> areas(local.size(), 0.0f);
    for (size_t i = 0; i < local.size(); ++i)
      for (size_t t = 0; t + 2 < local[i].size(); t += 3)
        areas[i] +=
            0.5f * std::abs(cross2(local[i][t + 1] - local[i][t], local[i][t + 2] - local[i][t]));
    float total_area = 0.0f;
    for (float a : areas) total_area += a;
    float mlo = 0.9f * lo, mhi = n / std::sqrt(std::max(total_area, 1e-12f));
    std::vector<Vec2f> mpos, best_mpos;
    std::vector<int> mq, best_mq;
    float best_scale = 0.0f;
    for (int it = 0; it < 14 && mhi > mlo * 1.002f; ++it) {
      const float mid = 0.5f * (mlo + mhi);
      if (bitmapPack(local, extents, areas, mid, grid, cell, options.allow_rotation, &mpos, &mq)) {
        mlo = mid, best_scale = mid, best_mpos = mpos, best_mq = mq;
      } else {
        mhi = mid;
      }
    }
    if (best_scale > scale) scale = best_scale, origin = best_mpos, quarter = best_mq;
  }
  atlas.texels_per_metre = scale;

  double covered = 0.0;
  for (size_t i = 0; i < atlas.islands.size(); ++i) {
    AtlasIsland& island = atlas.islands[i];
    island.rotated = quarter[i] & 1;
    const Vec2f e = extents[i] * scale;
    island.box =
        Eigen::AlignedBox2f(origin[i], origin[i] + (island.rotated ? Vec2f(e.y(), e.x()) : e));
    for (size_t j = 0; j < island.faces.size(); ++j) {
      const int f = island.faces[j];
      atlas.face_island[f] = int(i);
      for (int k = 0; k < 3; ++k)
        atlas.corner_uvs[3 * f + k] =
            (origin[i] + turn(local[i][3 * j + k] * scale, e, quarter[i])) / n;
      const Vec2f* c = &atlas.corner_uvs[3 * f];
      covered += 0.5 * std::abs(cross2(c[1] - c[0], c[2] - c[0]));
    }
  }
  atlas.fill = float(covered);
  return atlas;
}

}  // namespace ph
