// TextureBuilder::build stage 1: each photo's view of the fitted mesh (visibility rasters,
// camera-space vertices, view cosines, eroded mask).
#include <opencv2/imgproc.hpp>

#include "texturing/internal/texture_stages.h"

namespace ph::internal {
namespace {

// The mask eroded by a (2 inset + 1)-pixel square; off the image counts as off.
Raster<uint8_t> erodeMask(const Raster<uint8_t>& mask, int inset) {
  Raster<uint8_t> out(mask.width, mask.height, 0);
  const cv::Mat in(mask.height, mask.width, CV_8UC1, const_cast<uint8_t*>(mask.data.data()));
  cv::Mat dst(out.height, out.width, CV_8UC1, out.data.data());
  cv::erode(in, dst, cv::getStructuringElement(cv::MORPH_RECT, {2 * inset + 1, 2 * inset + 1}),
            {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  return out;
}

Expected<View> prepareView(const Mesh& mesh, const std::vector<Vec3f>& normals,
                           const TexturePhoto& photo, const TextureBuilderOptions& options) {
  View v;
  v.photo = &photo;
  const Camera& cam = photo.camera;
  v.pinhole = cam.projection == Projection::kPinhole;
  // Depth is smooth except at occlusion edges: a coarser raster than the photo is enough and
  // keeps multi-megapixel photos cheap.
  v.vis_scale =
      std::min(1.0f, float(options.visibility_px) / float(std::max(cam.width, cam.height)));
  Camera vis = cam;
  vis.fx *= v.vis_scale, vis.fy *= v.vis_scale, vis.cx *= v.vis_scale, vis.cy *= v.vis_scale;
  vis.width = std::max(1, int(std::lround(cam.width * v.vis_scale)));
  vis.height = std::max(1, int(std::lround(cam.height * v.vis_scale)));
  v.inv_f = 1.0f / std::min(vis.fx, vis.fy);
  const auto pos = mesh.positions();
  v.cam.resize(pos.size());
  v.cosine.resize(pos.size());
  const Vec3f eye = cam.position(), forward = cam.viewDirection();
  for (size_t i = 0; i < pos.size(); ++i) {
    v.cam[i] = cam.toCamera(pos[i]);
    const Vec3f to_cam = v.pinhole ? Vec3f((eye - pos[i]).normalized()) : Vec3f(-forward);
    v.cosine[i] = normals[i].dot(to_cam);
  }
  RenderOptions ro;
  ro.shade = false;
  auto r = renderMesh(mesh, vis, ro);
  if (!r) return r.error();
  v.render = std::move(*r);
  return v;
}

}  // namespace

Status checkPhoto(const TexturePhoto& p, const char* name) {
  if (!p.image || p.image->empty() || p.image->channels < 3)
    return makeError(ErrorCode::kInvalidArgument,
                     std::string(name) + " photo must be an RGB image");
  if (p.camera.width != p.image->width || p.camera.height != p.image->height)
    return makeError(ErrorCode::kInvalidArgument,
                     std::string(name) + " camera size differs from its image size");
  if (p.mask && (p.mask->width != p.image->width || p.mask->height != p.image->height))
    return makeError(ErrorCode::kInvalidArgument,
                     std::string(name) + " mask size differs from its image");
  return {};
}

Expected<Views> prepareViews(const Mesh& fitted, const TexturePhoto& front,
                             const TexturePhoto& profile, const TextureBuilderOptions& options) {
  Views views;
  views.normals = fitted.vertexNormals();
  auto vf = prepareView(fitted, views.normals, front, options);
  if (!vf) return vf.error();
  auto vs = prepareView(fitted, views.normals, profile, options);
  if (!vs) return vs.error();
  views.front = std::move(*vf);
  views.profile = std::move(*vs);
  for (View* v : {&views.front, &views.profile})
    if (v->photo->mask) v->mask = erodeMask(*v->photo->mask, options.mask_inset_px);
  const Vec3f centre = fitted.bounds().center();
  const Camera& pc = profile.camera;
  views.profile_side = (pc.projection == Projection::kPinhole ? (pc.position() - centre).x()
                                                              : -pc.viewDirection().x()) >= 0
                           ? 1.0f
                           : -1.0f;
  return views;
}

}  // namespace ph::internal
