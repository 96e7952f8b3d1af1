// Stage 0 of the fit: input checks, landmark-to-feature matching and the views' set-up.
#include <algorithm>
#include <cmath>
#include <set>

#include "fitting/internal/fit_context.h"

namespace ph::fitting_internal {
namespace {

// The orthographic camera distance of a view, in bounding-box sizes beyond the head (any
// distance in front of the head gives the same orthographic image).
constexpr float kOrthographicDepthBoxes = 10.0f;
// The profile camera looks from the person's left (+90 degrees) or right side.
constexpr float kProfileYawDeg = 90.0f;
// Landmarks at the nose tip, which tell the profile's side.
constexpr std::string_view kNoseTipIds[] = {"ibug.30", "fdp.9.3"};

Status validateInputs(const FitTemplate& tmpl, const FitInputs& inputs) {
  const int nv = tmpl.mesh.numVertices();
  if (nv == 0 || tmpl.mesh.numFaces() == 0)
    return makeError(ErrorCode::kInvalidMesh, "fitHead: empty template");
  if (!tmpl.symmetry.empty() && int(tmpl.symmetry.size()) != nv)
    return makeError(ErrorCode::kInvalidArgument, "fitHead: symmetry map size differs from #V");
  for (const FeaturePoint& f : tmpl.features)
    for (int k = 0; k < 3; ++k)
      if (f.point.vertices[k] >= nv)
        return makeError(ErrorCode::kInvalidArgument, "fitHead: feature " + f.id + " out of range");
  for (const FitView* fv : {&inputs.front, &inputs.profile}) {
    const Raster<uint8_t>& m = fv->mask;
    if (!m.empty() && (m.width != fv->camera.width || m.height != fv->camera.height))
      return makeError(ErrorCode::kInvalidArgument,
                       "fitHead: mask size differs from the camera's image size");
    if (!(fv->silhouette_sigma_scale > 0) || !std::isfinite(fv->silhouette_sigma_scale))
      return makeError(ErrorCode::kInvalidArgument,
                       "fitHead: silhouette_sigma_scale must be finite and > 0");
  }
  return Status::success();
}

std::vector<FeatureMatch> matchLandmarks(const FitTemplate& tmpl, const FitInputs& inputs,
                                         const FitOptions& options) {
  std::vector<FeatureMatch> matches;
  const std::set<std::string> outline(tmpl.outline_features.begin(), tmpl.outline_features.end());
  const FitView* fv[2] = {&inputs.front, &inputs.profile};
  for (int view = 0; view < 2; ++view) {
    for (const Landmark2D& l : fv[view]->landmarks) {
      const int fi = findFeatureIndex(tmpl, l.id);
      if (fi < 0 || !(l.confidence > 0) || !l.position.allFinite()) continue;
      if (outline.count(l.id) && (view == kProfile || !options.use_outline_features)) continue;
      const float weight = contains(fv[view]->pinned, l.id) ? options.pinned_landmark_weight : 1.0f;
      matches.push_back({l.id, fi, view, l.position, weight * std::min(1.0f, l.confidence),
                         contains(fv[view]->global_only, l.id)});
    }
  }
  return matches;
}

// The profile camera's nominal rotation: the nose points to the image left when the camera looks
// at the person's left side (+X).
Mat3f profileBase(const std::vector<FeatureMatch>& matches) {
  float nose_u = 0, mean_u = 0;
  int n = 0;
  bool have_nose = false;
  for (const FeatureMatch& m : matches) {
    if (m.view != kProfile) continue;
    mean_u += m.pixel.x(), ++n;
    if (std::find(std::begin(kNoseTipIds), std::end(kNoseTipIds), m.id) != std::end(kNoseTipIds))
      nose_u = m.pixel.x(), have_nose = true;
  }
  mean_u /= float(std::max(1, n));
  const float yaw = (!have_nose || nose_u < mean_u) ? kProfileYawDeg : -kProfileYawDeg;
  return Camera::orbitOrthographic(yaw, 0, Vec3f::Zero(), 1, 2, 2).rotation;
}

}  // namespace

Vec3f evalPoint(const SurfacePoint& sp, std::span<const Vec3f> pos) {
  Vec3f p = Vec3f::Zero();
  for (int k = 0; k < 3; ++k)
    if (sp.vertices[k] >= 0) p += sp.weights[k] * pos[size_t(sp.vertices[k])];
  return p;
}

int dominantVertex(const SurfacePoint& sp) {
  int best = 0;
  for (int k = 1; k < 3; ++k)
    if (sp.vertices[k] >= 0 && sp.weights[k] > sp.weights[best]) best = k;
  return sp.vertices[best];
}

bool contains(const std::vector<std::string>& ids, std::string_view id) {
  return std::find(ids.begin(), ids.end(), id) != ids.end();
}

int findFeatureIndex(const FitTemplate& t, std::string_view id) {
  for (size_t i = 0; i < t.features.size(); ++i)
    if (t.features[i].id == id) return int(i);
  return -1;
}

Eigen::Matrix<float, 2, 3> projectionJacobian(const Camera& cam, const Vec3f& world) {
  Eigen::Matrix<float, 2, 3> j;
  if (cam.projection == Projection::kOrthographic) {
    j.row(0) = cam.fx * cam.rotation.row(0);
    j.row(1) = cam.fy * cam.rotation.row(1);
  } else {
    const Vec3f c = cam.toCamera(world);
    const float iz = 1.0f / c.z();
    j.row(0) = cam.fx * iz * (cam.rotation.row(0) - c.x() * iz * cam.rotation.row(2));
    j.row(1) = cam.fy * iz * (cam.rotation.row(1) - c.y() * iz * cam.rotation.row(2));
  }
  return j;
}

float pixelsPerUnit(const Camera& cam) {
  if (cam.projection == Projection::kOrthographic) return cam.fx;
  return cam.fx / std::max(kTinyLength, cam.translation.z());
}

float FaceFrame::chinY(std::span<const FeaturePoint> f, std::span<const Vec3f> pos) const {
  return evalPoint(f[size_t(chin)].point, pos).y();
}

float FaceFrame::eyeY(std::span<const FeaturePoint> f, std::span<const Vec3f> pos) const {
  return 0.5f * (evalPoint(f[size_t(eyes[0])].point, pos).y() +
                 evalPoint(f[size_t(eyes[1])].point, pos).y());
}

FaceFrame makeFaceFrame(const FitTemplate& t) {
  FaceFrame f;
  f.chin = findFeatureIndex(t, "ibug.8");
  if (f.chin < 0) f.chin = findFeatureIndex(t, "fdp.2.1");
  f.eyes[0] = findFeatureIndex(t, "ibug.36");
  f.eyes[1] = findFeatureIndex(t, "ibug.45");
  if (f.eyes[0] < 0 || f.eyes[1] < 0) {
    f.eyes[0] = findFeatureIndex(t, "fdp.3.7");
    f.eyes[1] = findFeatureIndex(t, "fdp.3.12");
  }
  f.valid = f.chin >= 0 && f.eyes[0] >= 0 && f.eyes[1] >= 0;
  return f;
}

float faceHeight(const FitContext& ctx, std::span<const Vec3f> pos) {
  if (ctx.frame.valid)
    return ctx.frame.eyeY(ctx.tmpl.features, pos) - ctx.frame.chinY(ctx.tmpl.features, pos);
  Eigen::AlignedBox3f box;
  for (const Vec3f& p : pos) box.extend(p);
  return ctx.opt.face_height_fallback * box.sizes().y();
}

Expected<FitContext> setupFit(const FitTemplate& tmpl, const FitInputs& inputs,
                              const FitOptions& options) {
  PH_RETURN_IF_ERROR(validateInputs(tmpl, inputs));
  const int nv = tmpl.mesh.numVertices();
  FitContext ctx{
      tmpl, options, tmpl.mesh.positions(), tmpl.mesh.triangles(), {}, {}, {}, {}, {}, {},
      {},   false};
  ctx.adjacency = buildVertexFaces(nv, ctx.tris);
  ctx.frame = makeFaceFrame(tmpl);
  ctx.rigid.assign(size_t(nv), 0);
  for (int v : tmpl.rigid)
    if (v >= 0 && v < nv) ctx.rigid[size_t(v)] = 1;
  ctx.contour_ok.assign(size_t(nv), 1);
  for (int v = 0; v < nv; ++v) ctx.contour_ok[size_t(v)] = !ctx.rigid[size_t(v)];
  for (int v : tmpl.no_contour)
    if (v >= 0 && v < nv) ctx.contour_ok[size_t(v)] = 0;
  for (const int b : tmpl.mesh.boundaryVertices()) ctx.contour_ok[size_t(b)] = 0;

  ctx.matches = matchLandmarks(tmpl, inputs, options);
  int count[2] = {0, 0};
  for (const FeatureMatch& m : ctx.matches) ++count[m.view];
  if (count[kFront] < options.min_front_landmarks)
    return makeError(ErrorCode::kInvalidArgument, "fitHead: fewer than " +
                                                      std::to_string(options.min_front_landmarks) +
                                                      " front landmarks match template features");
  ctx.has_profile = count[kProfile] >= options.min_profile_landmarks;
  if (!ctx.has_profile)
    std::erase_if(ctx.matches, [](const FeatureMatch& m) { return m.view == kProfile; });
  ctx.contour[kFront] = contourTargetOf(inputs.front);
  if (ctx.has_profile) ctx.contour[kProfile] = contourTargetOf(inputs.profile);

  const Eigen::AlignedBox3f box = tmpl.mesh.bounds();
  const float depth =
      kOrthographicDepthBoxes * std::max(kTinyLength, box.sizes().maxCoeff()) + 1.0f;
  ctx.views[kFront] = {inputs.front.camera, Mat3f::Identity(), depth, true};
  ctx.views[kFront].base = Camera::orbitOrthographic(0, 0, Vec3f::Zero(), 1, 2, 2).rotation;
  ctx.views[kProfile] = {inputs.profile.camera, Mat3f::Identity(), depth, ctx.has_profile};
  if (ctx.has_profile) ctx.views[kProfile].base = profileBase(ctx.matches);
  return ctx;
}

}  // namespace ph::fitting_internal
