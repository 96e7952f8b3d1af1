#include "fitting/silhouette.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <span>

#include "render/rasterize.h"

namespace ph::fitting_internal {

const Vec2f* ContourTarget::nearestTo(const Vec2f& pixel) const {
  if (points.empty()) return nullptr;
  const int x = int(std::floor(pixel.x())), y = int(std::floor(pixel.y()));
  if (x < 0 || y < 0 || x >= width || y >= height) return nullptr;
  const int32_t i = nearest[size_t(y) * size_t(width) + size_t(x)];
  return i < 0 ? nullptr : &points[size_t(i)];
}

namespace {

// Per boundary point of a target built from a mask: whether a skin pixel lies within `reach`
// px. Empty when `skin` is unusable (empty, another size, or without any skin).
std::vector<char> ownOutline(std::span<const Vec2f> points, const Raster<uint8_t>& mask,
                             const Raster<uint8_t>& skin, int reach) {
  if (skin.empty() || skin.width != mask.width || skin.height != mask.height ||
      std::none_of(skin.data.begin(), skin.data.end(), [](uint8_t v) { return v >= 128; }))
    return {};
  std::vector<char> own(points.size(), 0);
  for (size_t i = 0; i < points.size(); ++i) {
    const int cx = int(std::floor(points[i].x())), cy = int(std::floor(points[i].y()));
    for (int dy = -reach; dy <= reach && !own[i]; ++dy)
      for (int dx = -reach; dx <= reach; ++dx)
        if (dx * dx + dy * dy <= reach * reach && skin.contains(cx + dx, cy + dy) &&
            skin.at(cx + dx, cy + dy) >= 128) {
          own[i] = 1;
          break;
        }
  }
  return own;
}

}  // namespace

ContourTarget buildContourTarget(const Raster<uint8_t>& mask, const Raster<uint8_t>& skin,
                                 int skin_reach_px) {
  ContourTarget out;
  if (mask.empty()) return out;
  const int w = mask.width, h = mask.height;
  out.width = w;
  out.height = h;
  auto inside = [&](int x, int y) { return mask.contains(x, y) && mask.at(x, y) >= 128; };
  // Zero pixels of `src` are the boundary pixels the distance transform labels.
  cv::Mat src(h, w, CV_8U, cv::Scalar(1));
  std::vector<Vec2f> pixel_points;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!inside(x, y)) continue;
      // Outward direction: towards the outside 4-neighbours; the edge lies half a pixel that way.
      Vec2f out_dir(0, 0);
      if (!inside(x - 1, y)) out_dir.x() -= 1;
      if (!inside(x + 1, y)) out_dir.x() += 1;
      if (!inside(x, y - 1)) out_dir.y() -= 1;
      if (!inside(x, y + 1)) out_dir.y() += 1;
      const bool boundary =
          !inside(x - 1, y) || !inside(x + 1, y) || !inside(x, y - 1) || !inside(x, y + 1);
      if (!boundary) continue;
      src.at<uint8_t>(y, x) = 0;
      Vec2f p(x + 0.5f, y + 0.5f);
      if (out_dir.squaredNorm() > 0) p += 0.5f * out_dir.normalized();
      pixel_points.push_back(p);
    }
  }
  if (pixel_points.empty()) return out;
  cv::Mat dist, labels;
  cv::distanceTransform(src, dist, labels, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  // Labels of the zero pixels, in scan order, map to our points (same scan order).
  int max_label = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) max_label = std::max(max_label, labels.at<int>(y, x));
  std::vector<int32_t> label_to_point(size_t(max_label) + 1, -1);
  int k = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (src.at<uint8_t>(y, x) == 0) label_to_point[size_t(labels.at<int>(y, x))] = k++;
  const std::vector<char> own = ownOutline(pixel_points, mask, skin, skin_reach_px);
  out.points = std::move(pixel_points);
  out.nearest.resize(size_t(w) * size_t(h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      int32_t i = label_to_point[size_t(labels.at<int>(y, x))];
      if (i >= 0 && !own.empty() && !own[size_t(i)] && inside(x, y)) i = -1;
      out.nearest[size_t(y) * size_t(w) + size_t(x)] = i;
    }
  return out;
}

std::shared_ptr<const ContourTarget> contourTargetOf(const FitView& view) {
  if (view.contour) return view.contour;
  return std::make_shared<const ContourTarget>(buildContourTarget(view.mask, view.skin));
}

VertexFaces buildVertexFaces(int num_vertices, std::span<const Vec3i> triangles) {
  VertexFaces vf;
  vf.offsets.assign(size_t(num_vertices) + 1, 0);
  for (const Vec3i& t : triangles)
    for (int k = 0; k < 3; ++k) ++vf.offsets[size_t(t[k]) + 1];
  for (int v = 0; v < num_vertices; ++v) vf.offsets[size_t(v) + 1] += vf.offsets[size_t(v)];
  vf.faces.resize(size_t(vf.offsets.back()));
  std::vector<int> fill(vf.offsets.begin(), vf.offsets.end() - 1);
  for (int f = 0; f < int(triangles.size()); ++f)
    for (int k = 0; k < 3; ++k) vf.faces[size_t(fill[size_t(triangles[size_t(f)][k])]++)] = f;
  return vf;
}

std::vector<int> outerContourVertices(std::span<const Vec3f> positions,
                                      std::span<const Vec3i> triangles,
                                      const VertexFaces& adjacency, const Camera& camera,
                                      const std::vector<char>& eligible, int max_raster) {
  const int nv = int(positions.size());
  std::vector<Vec2f> pix(static_cast<size_t>(nv));
  for (int v = 0; v < nv; ++v) pix[size_t(v)] = camera.project(positions[size_t(v)]).head<2>();
  // Facing of every face: +1 towards the camera.
  const bool ortho = camera.projection == Projection::kOrthographic;
  const Vec3f view_dir = camera.viewDirection();
  const Vec3f eye = camera.position();
  std::vector<int8_t> facing(triangles.size());
  for (size_t f = 0; f < triangles.size(); ++f) {
    const Vec3i& t = triangles[f];
    const Vec3f& a = positions[size_t(t[0])];
    const Vec3f n = (positions[size_t(t[1])] - a).cross(positions[size_t(t[2])] - a);
    const Vec3f d = ortho ? view_dir : Vec3f(a - eye);
    facing[f] = n.dot(d) < 0 ? 1 : -1;
  }
  // Rasterise the mesh's silhouette over its own projected extent, so that the cells are a
  // fixed fraction of the head whatever its size in the photo: over the whole image, a head a
  // third of the photo (a phone at arm's length) got cells so coarse that inner rims (nose, ear,
  // cheek) passed as outline and pulled the fit.
  Eigen::AlignedBox2f box;
  for (const Vec2f& p : pix)
    if (p.allFinite()) box.extend(p);
  if (box.isEmpty()) return {};
  const float extent = std::max(1.0f, box.sizes().maxCoeff());
  const float cell = std::max(1.0f, extent / float(max_raster));
  const float inv = 1.0f / cell;
  const Vec2f origin = box.min() - Vec2f::Constant(3 * cell);  // room for the 2-cell test
  const int rw = int(std::ceil(box.sizes().x() * inv)) + 7;
  const int rh = int(std::ceil(box.sizes().y() * inv)) + 7;
  std::vector<Vec2f> cells(pix.size());
  for (size_t v = 0; v < pix.size(); ++v) cells[v] = (pix[v] - origin) * inv;
  Raster<uint8_t> cover(rw, rh, 0);
  fillTriangles(cells, triangles, 1, &cover);
  auto covered = [&](int x, int y) { return cover.contains(x, y) && cover.at(x, y) != 0; };
  std::vector<int> out;
  for (int v = 0; v < nv; ++v) {
    if (!eligible[size_t(v)]) continue;
    bool front = false, back = false;
    for (int i = adjacency.offsets[size_t(v)]; i < adjacency.offsets[size_t(v) + 1]; ++i)
      (facing[size_t(adjacency.faces[size_t(i)])] > 0 ? front : back) = true;
    if (!(front && back)) continue;
    const int cx = int(std::floor(cells[size_t(v)].x())),
              cy = int(std::floor(cells[size_t(v)].y()));
    bool near_background = false;
    for (int dy = -2; dy <= 2 && !near_background; ++dy)
      for (int dx = -2; dx <= 2 && !near_background; ++dx)
        if (!covered(cx + dx, cy + dy)) near_background = true;
    if (near_background) out.push_back(v);
  }
  return out;
}

}  // namespace ph::fitting_internal

namespace ph {

FitInputs withContourTargets(FitInputs inputs) {
  for (FitView* v : {&inputs.front, &inputs.profile})
    v->contour = fitting_internal::contourTargetOf(*v);
  return inputs;
}

}  // namespace ph
