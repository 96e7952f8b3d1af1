#include "fitting/fit.h"

#include <cmath>
#include <numbers>

#include "fitting/internal/fit_context.h"
#include "fitting/internal/global_fit.h"
#include "fitting/internal/nonrigid_fit.h"
#include "fitting/internal/rigid_groups.h"

namespace ph {
namespace {

using namespace fitting_internal;

double deg(double rad) { return rad * 180.0 / std::numbers::pi; }

// Keeps FitTemplate::inner behind the skin
// (FitOptions::keep_inner_parts_inside).
int keepInner(const FitContext& ctx, std::vector<Vec3f>* x) {
  const FitTemplate& tmpl = ctx.tmpl;
  if (!ctx.opt.keep_inner_parts_inside || tmpl.inner.empty()) return 0;
  const std::vector<float> rest_depth =
      tmpl.inner_rest_depth.size() == tmpl.inner.size()
          ? tmpl.inner_rest_depth
          : depthsBehindSurface(ctx.tris, tmpl.inner, tmpl.outer_faces, ctx.tmpl_pos);
  return keepInnerPartsInside(ctx.tris, tmpl.inner, rest_depth, tmpl.outer_faces,
                              ctx.opt.inner_parts, x);
}

// QA residuals of the fitted positions x: every landmark, and the last round's
// contours.
void measureResiduals(const FitContext& ctx, const std::array<Camera, 2>& cams,
                      std::span<const Vec3f> x, const std::vector<Obs>& last_contour,
                      FitResult* result) {
  double sum_l[2] = {0, 0};
  int n_l[2] = {0, 0};
  for (const FeatureMatch& m : ctx.matches) {
    const Vec3f p = evalPoint(ctx.tmpl.features[size_t(m.feature)].point, x);
    const float d = (cams[size_t(m.view)].project(p).head<2>() - m.pixel).norm();
    result->landmark_residuals.push_back({m.id, m.view, d, m.global_only});
    if (!m.global_only) sum_l[m.view] += double(d) * d, ++n_l[m.view];
  }
  double sum_c[2] = {0, 0};
  for (const Obs& o : last_contour) {
    const float d = (cams[size_t(o.view)].project(x[size_t(o.vertex)]).head<2>() - o.pixel).norm();
    sum_c[o.view] += double(d) * d, ++result->contour_matches[o.view];
  }
  for (int v = 0; v < 2; ++v) {
    result->landmark_rms_px[v] = n_l[v] ? float(std::sqrt(sum_l[v] / n_l[v])) : 0.0f;
    const int nc = result->contour_matches[v];
    result->contour_rms_px[v] = nc ? float(std::sqrt(sum_c[v] / nc)) : 0.0f;
  }
}

}  // namespace

FitTemplate makeFitTemplate(const TemplateHead& head) {
  FitTemplate t;
  t.mesh = head.mesh;
  t.features = head.ibug;
  t.features.insert(t.features.end(), head.fdp.begin(), head.fdp.end());
  t.symmetry = head.symmetry;
  for (const char* part : {"eye_l", "eye_r", "teeth_upper", "teeth_lower", "tongue"}) {
    const std::vector<int> v = head.mesh.partVertices(part);
    t.rigid.insert(t.rigid.end(), v.begin(), v.end());
  }
  for (const char* region : {"neck", "mouth_cavity"}) {
    auto it = head.regions.find(region);
    if (it != head.regions.end())
      t.no_contour.insert(t.no_contour.end(), it->second.begin(), it->second.end());
  }
  for (const char* region : {"ear_l", "ear_r"}) {
    auto it = head.regions.find(region);
    if (it != head.regions.end()) t.ears.insert(t.ears.end(), it->second.begin(), it->second.end());
  }
  for (int i = 0; i <= 16; ++i) t.outline_features.push_back(ibugId(i));
  t.outer_faces = head.mesh.partFaces("skin");
  std::vector<char> on_skin(size_t(head.mesh.numVertices()), 0);
  for (int f : t.outer_faces)
    for (int k = 0; k < 3; ++k) on_skin[size_t(head.mesh.triangles()[size_t(f)][k])] = 1;
  for (int v : head.mesh.partVertices("mouth_cavity"))
    if (!on_skin[size_t(v)]) t.inner.push_back(v);
  t.inner_rest_depth =
      depthsBehindSurface(head.mesh.triangles(), t.inner, t.outer_faces, head.mesh.positions());
  return t;
}

Status FitSolverOptions::check() const {
  PH_RETURN_IF_ERROR(global.check());
  PH_RETURN_IF_ERROR(profile_alignment.check());
  if (global_contour_iterations < 0)
    return makeError(ErrorCode::kInvalidArgument,
                     "FitOptions.solver.global_contour_iterations must be >= 0");
  if (!(jacobian_step > 0 && jacobian_step <= 0.1))
    return makeError(ErrorCode::kInvalidArgument,
                     "FitOptions.solver.jacobian_step must be in (0, 0.1]");
  return Status::success();
}

Status FitOptions::check() const {
  auto bad = [](const std::string& what) {
    return makeError(ErrorCode::kInvalidArgument, "FitOptions." + what);
  };
  if (!(max_log_scale >= 0 && max_log_scale <= 1)) return bad("max_log_scale must be in [0, 1]");
  if (!(global_taper_prior >= 0 && std::isfinite(global_taper_prior)))
    return bad("global_taper_prior must be >= 0");
  if (!(inner_parts.margin >= 0 && inner_parts.margin < 0.05f))
    return bad("inner_parts.margin must be in [0, 0.05)");
  if (inner_parts.falloff_rings < 0 || inner_parts.falloff_rings > 20)
    return bad("inner_parts.falloff_rings must be in [0, 20]");
  if (!(profile_alignment_min_confidence >= 0 && profile_alignment_min_confidence <= 1))
    return bad("profile_alignment_min_confidence must be in [0, 1]");
  if (global_contour_rounds < 0 || global_contour_rounds > 10)
    return bad("global_contour_rounds must be in 0..10");
  if (!(global_contour_weight >= 0 && std::isfinite(global_contour_weight)))
    return bad("global_contour_weight must be >= 0");
  PH_RETURN_IF_ERROR(solver.check());
  if (profile_pitch_min_points < 4) return bad("profile_pitch_min_points must be >= 4");
  if (!(profile_max_pitch_deg > 0)) return bad("profile_max_pitch_deg must be > 0");
  if (min_front_landmarks < 4) return bad("min_front_landmarks must be >= 4");
  if (min_profile_landmarks < 3) return bad("min_profile_landmarks must be >= 3");
  if (!(face_height_fallback > 0 && face_height_fallback <= 1))
    return bad("face_height_fallback must be in (0, 1]");
  if (icp_rounds < 0 || icp_rounds > 20) return bad("icp_rounds must be in 0..20");
  PH_RETURN_IF_ERROR(arap.check());
  if (soft_rounds < 0 || soft_rounds > 20) return bad("soft_rounds must be in 0..20");
  if (!(soft_weight > 0 && std::isfinite(soft_weight))) return bad("soft_weight must be > 0");
  if (!(soft_contour_weight > 0 && std::isfinite(soft_contour_weight)))
    return bad("soft_contour_weight must be > 0");
  if (!(soft_region_radius >= 0 && std::isfinite(soft_region_radius)))
    return bad("soft_region_radius must be >= 0");
  if (!(soft_patch_weight >= 0 && std::isfinite(soft_patch_weight)))
    return bad("soft_patch_weight must be >= 0");
  PH_RETURN_IF_ERROR(soft.check());
  if (!(contour_max_distance > 0 && contour_max_distance <= 10))
    return bad("contour_max_distance must be in (0, 10]");
  if (contour_stride < 1) return bad("contour_stride must be >= 1");
  if (!(contour_normal_max_cos > 0 && contour_normal_max_cos <= 1))
    return bad("contour_normal_max_cos must be in (0, 1]");
  if (!(contour_direction_min_px >= 0 && std::isfinite(contour_direction_min_px)))
    return bad("contour_direction_min_px must be >= 0");
  if (!(contour_direction_min_cos >= 0 && contour_direction_min_cos <= 1))
    return bad("contour_direction_min_cos must be in [0, 1]");
  if (!(contour_normal_probe > 0 && contour_normal_probe <= 1))
    return bad("contour_normal_probe must be in (0, 1]");
  if (!(contour_step > 0 && contour_step <= 1)) return bad("contour_step must be in (0, 1]");
  if (!(feature_patch_radius >= 0 && feature_patch_radius <= 1))
    return bad("feature_patch_radius must be in [0, 1]");
  if (!(feature_patch_min_weight >= 0 && feature_patch_min_weight <= 1))
    return bad("feature_patch_min_weight must be in [0, 1]");
  if (!(target_regularization >= 0 && target_regularization <= 0.1f))
    return bad("target_regularization must be in [0, 0.1]");
  if (rigid_anchor_count < 3) return bad("rigid_anchor_count must be >= 3");
  if (rigid_min_anchors < 3 || rigid_min_anchors > rigid_anchor_count)
    return bad("rigid_min_anchors must be in 3..rigid_anchor_count");
  if (!(pinned_landmark_weight >= 1 && std::isfinite(pinned_landmark_weight)))
    return bad("pinned_landmark_weight must be >= 1");
  if (!(landmark_slide_weight >= 0 && std::isfinite(landmark_slide_weight)))
    return bad("landmark_slide_weight must be >= 0");
  if (!(landmark_slide_min_cos >= 0 && landmark_slide_min_cos <= 1))
    return bad("landmark_slide_min_cos must be in [0, 1]");
  if (!(symmetry_weight >= 0 && symmetry_weight <= 1))
    return bad("symmetry_weight must be in [0, 1]");
  if (!(front_contour_min_height >= -1 && front_contour_min_height <= 1))
    return bad("front_contour_min_height must be in [-1, 1]");
  if (!(front_contour_max_height > front_contour_min_height))
    return bad("front_contour_max_height must exceed front_contour_min_height");
  if (!(profile_contour_below_chin >= 0 && profile_contour_below_chin <= 1))
    return bad("profile_contour_below_chin must be in [0, 1]");
  if (max_raster_size < 64 || max_raster_size > 4096)
    return bad("max_raster_size must be in 64..4096");
  return Status::success();
}

namespace {

// The non-rigid stage from a global fit, and the result's residuals.
Expected<FitResult> finishFit(FitContext& ctx, const FitTemplate& tmpl, const GlobalFit& global_fit,
                              const FitOptions& options) {
  const GlobalParams& P = global_fit.params;
  FitResult result;
  result.has_profile = ctx.has_profile;
  result.axis_scale = P.axisScale();
  result.front_roll_deg = float(deg(P[GlobalParam::kFrontRoll]));
  result.front_yaw_deg = float(deg(P[GlobalParam::kFrontYaw]));
  result.profile_pitch_deg = float(deg(P[GlobalParam::kProfilePitch]));
  result.front_camera = global_fit.cameras[kFront];
  result.profile_camera = global_fit.cameras[kProfile];
  std::vector<Vec3f> global = global_fit.positions;
  const std::vector<RigidGroup> groups =
      buildRigidGroups(ctx.rigid, ctx.tmpl_pos, ctx.tris, options.rigid_anchor_count);
  placeRigid(groups, ctx.tmpl_pos, global, options.rigid_min_anchors);
  result.global_mesh = tmpl.mesh;
  result.global_mesh.setPositions(global);

  // Stage 2: non-rigid ICP from the globally fitted shape.
  std::vector<Vec3f> x = global;
  std::vector<Obs> last_contour;
  if (options.icp_rounds + options.soft_rounds > 0) {
    auto nonrigid = runNonrigidFit(ctx, global_fit, global);
    if (!nonrigid) return nonrigid.error();
    x = std::move(nonrigid->positions);
    last_contour = std::move(nonrigid->last_contour);
    result.arap_factorizations = nonrigid->arap_factorizations;
  }
  result.inner_vertices_pushed = keepInner(ctx, &x);
  result.mesh = tmpl.mesh;
  result.mesh.setPositions(x);
  measureResiduals(ctx, global_fit.cameras, x, last_contour, &result);
  return result;
}

}  // namespace

Expected<FitResult> fitHead(const FitTemplate& tmpl, const FitInputs& inputs,
                            const FitOptions& options) {
  PH_RETURN_IF_ERROR(options.check());
  auto setup = setupFit(tmpl, inputs, options);
  if (!setup) return setup.error();
  // Stage 1: global fit on landmarks, then with silhouettes; rigid parts placed on the result.
  return finishFit(*setup, tmpl, runGlobalFit(*setup), options);
}

Expected<FitResult> refineHead(const FitTemplate& tmpl, const FitInputs& inputs,
                               const FitOptions& options, const Camera& front_camera,
                               const Camera& profile_camera) {
  PH_RETURN_IF_ERROR(options.check());
  auto setup = setupFit(tmpl, inputs, options);
  if (!setup) return setup.error();
  GlobalFit given;
  given.cameras = {front_camera, profile_camera};
  given.positions.assign(setup->tmpl_pos.begin(), setup->tmpl_pos.end());
  return finishFit(*setup, tmpl, given, options);
}

}  // namespace ph
