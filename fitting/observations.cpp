// The 2D observations the fit's solvers match: landmarks and silhouette correspondences.
#include <algorithm>
#include <limits>

#include "fitting/internal/fit_context.h"

namespace ph::fitting_internal {
namespace {

// Whether the photo's outline at `q` lies along the image direction of the normal `n` of the
// contour vertex at `x` (projected at `p`); a true occluding contour's does.
bool outlineAlongNormal(const FitContext& ctx, const Camera& cam, const Vec3f& x, const Vec3f& n,
                        const Vec2f& p, const Vec2f& q, float face_h) {
  const Vec2f n2 = cam.project(x + ctx.opt.contour_normal_probe * face_h * n).head<2>() - p;
  const Vec2f r = q - p;
  return !(r.norm() > ctx.opt.contour_direction_min_px && n2.norm() > 0 &&
           std::abs(r.normalized().dot(n2.normalized())) < ctx.opt.contour_direction_min_cos);
}

}  // namespace

std::vector<Obs> contourObservations(const FitContext& ctx, std::span<const Vec3f> pos,
                                     const Camera& cam, int view) {
  std::vector<Obs> out;
  if (ctx.contour[view]->empty()) return out;
  const FitOptions& opt = ctx.opt;
  std::vector<char> eligible = ctx.contour_ok;
  float face_h = 0;
  if (ctx.frame.valid) {
    const float cy = ctx.frame.chinY(ctx.tmpl.features, pos),
                ey = ctx.frame.eyeY(ctx.tmpl.features, pos);
    face_h = ey - cy;
    const float min_y = view == kFront ? cy + opt.front_contour_min_height * face_h
                                       : cy - opt.profile_contour_below_chin * face_h;
    const float max_y = view == kFront ? cy + opt.front_contour_max_height * face_h
                                       : std::numeric_limits<float>::max();
    for (size_t v = 0; v < pos.size(); ++v)
      if (pos[v].y() < min_y || pos[v].y() > max_y) eligible[v] = 0;
  } else {
    face_h = faceHeight(ctx, pos);
  }
  const std::vector<int> verts =
      outerContourVertices(pos, ctx.tris, ctx.adjacency, cam, eligible, opt.max_raster_size);
  const float max_px = opt.contour_max_distance * face_h * pixelsPerUnit(cam);
  const float max_cos = opt.contour_normal_max_cos;
  const std::vector<Vec3f> vn =
      max_cos < 1 ? vertexNormals(pos, ctx.tris, Vec3f::Zero()) : std::vector<Vec3f>{};
  const Vec3f view_dir = cam.viewDirection();
  for (size_t i = 0; i < verts.size(); i += size_t(opt.contour_stride)) {
    const int v = verts[i];
    const Vec2f p = cam.project(pos[size_t(v)]).head<2>();
    const Vec2f* q = ctx.contour[view]->nearestTo(p);
    if (q == nullptr || (*q - p).norm() > max_px) continue;
    if (!vn.empty()) {
      // A true occluding-contour vertex has its normal across the view ray.
      const Vec3f& n = vn[size_t(v)];
      const Vec3f d = cam.projection == Projection::kOrthographic
                          ? view_dir
                          : Vec3f((pos[size_t(v)] - cam.position()).normalized());
      if (std::abs(n.dot(d)) > max_cos) continue;
      if (!outlineAlongNormal(ctx, cam, pos[size_t(v)], n, p, *q, face_h)) continue;
    }
    Obs o;
    o.vertex = v;
    o.view = view;
    o.pixel = *q;
    out.push_back(o);
  }
  return out;
}

std::vector<Obs> landmarkObservations(const FitContext& ctx, std::span<const Vec3f> pos,
                                      const Camera* cams) {
  std::vector<Obs> out;
  for (size_t i = 0; i < ctx.matches.size(); ++i) {
    const FeatureMatch& m = ctx.matches[i];
    const SurfacePoint& sp = ctx.tmpl.features[size_t(m.feature)].point;
    Obs o;
    o.vertex = dominantVertex(sp);
    o.offset = evalPoint(sp, pos) - pos[size_t(o.vertex)];
    o.view = m.view;
    o.pixel = m.pixel;
    o.weight = m.confidence / pixelsPerUnit(cams[m.view]);
    o.landmark = int(i);
    out.push_back(o);
  }
  return out;
}

void dropGlobalExcluded(const FitContext& ctx, std::vector<Obs>* obs) {
  const auto& skip = ctx.opt.nonrigid_only_features;
  if (skip.empty()) return;
  std::erase_if(*obs, [&](const Obs& o) {
    return o.landmark >= 0 &&
           std::find(skip.begin(), skip.end(), ctx.matches[size_t(o.landmark)].id) != skip.end();
  });
}

}  // namespace ph::fitting_internal
