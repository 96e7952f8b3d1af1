// Packing of atlas islands: skyline packing of boxes, bitmap packing of occupancy masks.
#include "texturing/internal/atlas_pack.h"

#include <algorithm>
#include <bitset>
#include <cmath>
#include <cstdint>
#include <numeric>

namespace ph::internal {

float cross2(const Vec2f& a, const Vec2f& b) { return a.x() * b.y() - a.y() * b.x(); }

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

float minAreaAngle(const std::vector<Vec2f>& hull) {
  float best_area = INFINITY, best_angle = 0.0f;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Vec2f e = hull[(i + 1) % hull.size()] - hull[i];
    if (e.norm() < 1e-12f) continue;  // repeated hull point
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

namespace {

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
        if (sky[s].x + w > width + kFitSlack) break;
        // The rect rests on the highest segment it spans.
        float y = 0.0f, covered = 0.0f;
        for (size_t t = s; t < sky.size() && covered < w - kSameHeight; ++t) {
          y = std::max(y, sky[t].y);
          covered += sky[t].w;
        }
        if (y + h > height + kFitSlack) continue;
        if (y + h < best_top - kSameHeight ||
            (std::abs(y + h - best_top) < kSameHeight && sky[s].x < best_x)) {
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
      if (b <= best_x + kSameHeight || a >= best_x + w - kSameHeight) {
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
      if (!sky.empty() && std::abs(sky.back().y - seg.y) < kSameHeight)
        sky.back().w += seg.w;
      else
        sky.push_back(seg);
    }
  }
  return true;
}

using Row = std::bitset<kMaxMaskCells>;

// Occupancy of an island on a grid of `cell`-texel cells: every cell a triangle's box touches,
// grown by one cell (the gutter). Cell (0,0) is one cell left/below the island's origin.
std::vector<Row> islandMask(const std::vector<Vec2f>& pts, const Vec2f& extent, float scale,
                            int quarter, float cell, int* w, int* h) {
  const Vec2f e = extent * scale;
  const Vec2f te = (quarter & 1) ? Vec2f(e.y(), e.x()) : e;
  *w = int(std::floor(te.x() / cell)) + 3;
  *h = int(std::floor(te.y() / cell)) + 3;
  if (*w > kMaxMaskCells || *h > kMaxMaskCells) return {};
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
bool bitmapPack(const std::vector<IslandShape>& shapes, const std::vector<float>& areas,
                float scale, int grid, float cell, bool allow_rotation, std::vector<Vec2f>* pos,
                std::vector<int>* quarter) {
  std::vector<int> order(shapes.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return areas[a] > areas[b]; });
  std::vector<Row> board(grid);
  pos->assign(shapes.size(), Vec2f::Zero());
  quarter->assign(shapes.size(), 0);
  for (int i : order) {
    int best_top = INT32_MAX, best_x = 0, best_y = 0, best_q = -1, bw = 0, bh = 0;
    std::vector<Row> best_mask;
    for (int q = 0; q < (allow_rotation ? 4 : 1); ++q) {
      int w, h;
      std::vector<Row> mask = islandMask(shapes[i].pts, shapes[i].extent, scale, q, cell, &w, &h);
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

Packing packBoxes(const std::vector<IslandShape>& shapes, const AtlasOptions& options) {
  const float n = float(options.size), gutter = float(options.gutter());
  float total = 0.0f;
  for (const IslandShape& s : shapes) total += s.extent.x() * s.extent.y();
  float lo = 0.0f, hi = n / std::sqrt(total);  // the boxes' area bounds the scale from above
  std::vector<Vec2f> sizes(shapes.size()), best_pos, trial_pos;
  std::vector<uint8_t> best_rot, trial_rot;
  auto fits = [&](float scale) {
    for (size_t i = 0; i < shapes.size(); ++i)
      sizes[i] = shapes[i].extent * scale + Vec2f::Constant(gutter);
    // The bin gets one gutter more so islands at the far border also keep half a gutter free.
    return skylinePack(sizes, n - gutter, n - gutter, options.allow_rotation, &trial_pos,
                       &trial_rot);
  };
  for (int it = 0; it < options.box_search_steps; ++it) {
    const float mid = 0.5f * (lo + hi);
    if (fits(mid)) {
      lo = mid;
      best_pos = trial_pos;
      best_rot = trial_rot;
    } else {
      hi = mid;
    }
  }
  Packing p;
  if (best_pos.empty()) return p;
  // Origins in texels: the lower-left corner of the island's box, inside its gutter.
  p.scale = lo;
  p.origin.resize(shapes.size());
  p.quarter.resize(shapes.size());
  for (size_t i = 0; i < shapes.size(); ++i) {
    p.origin[i] = best_pos[i] + Vec2f::Constant(gutter);
    p.quarter[i] = best_rot[i] ? 1 : 0;
  }
  return p;
}

Packing packMasks(const std::vector<IslandShape>& shapes, float box_scale,
                  const AtlasOptions& options) {
  const float n = float(options.size), gutter = float(options.gutter());
  const int grid = std::min(kMaxMaskCells, int(n / gutter));
  const float cell = n / float(grid);
  std::vector<float> areas(shapes.size(), 0.0f);
  for (size_t i = 0; i < shapes.size(); ++i) {
    const std::vector<Vec2f>& p = shapes[i].pts;
    for (size_t t = 0; t + 2 < p.size(); t += 3)
      areas[i] += 0.5f * std::abs(cross2(p[t + 1] - p[t], p[t + 2] - p[t]));
  }
  float total_area = 0.0f;
  for (float a : areas) total_area += a;
  float mlo = options.mask_search_start * box_scale;
  float mhi = n / std::sqrt(std::max(total_area, 1e-12f));  // the islands' area bounds it
  std::vector<Vec2f> mpos;
  std::vector<int> mq;
  Packing best;
  for (int it = 0; it < options.mask_search_steps && mhi > mlo * options.mask_search_stop_ratio;
       ++it) {
    const float mid = 0.5f * (mlo + mhi);
    if (bitmapPack(shapes, areas, mid, grid, cell, options.allow_rotation, &mpos, &mq)) {
      mlo = mid, best.scale = mid, best.origin = mpos, best.quarter = mq;
    } else {
      mhi = mid;
    }
  }
  return best;
}

}  // namespace ph::internal
