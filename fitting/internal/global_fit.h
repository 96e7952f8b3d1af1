#pragma once
// Stage 1 of the fit: cameras, head pose and the template's anisotropic scale and taper, fitted
// to the landmarks, then with the silhouettes. Internal to photohead_fitting.

#include <array>
#include <vector>

#include "core/camera.h"
#include "core/levenberg_marquardt.h"
#include "fitting/internal/fit_context.h"
#include "fitting/internal/global_params.h"

namespace ph::fitting_internal {

struct GlobalFit {
  GlobalParams params;
  std::array<Camera, 2> cameras;  // front, profile (meaningful when the profile is present)
  std::vector<Vec3f> positions;   // #V: the template under the fitted global shape model
};

// The least-squares problem of the global fit: observations of template points, projected by
// the cameras of the parameters, in model units.
struct GlobalProblem {
  std::span<const Vec3f> tmpl_pos;
  const ViewSetup* views = nullptr;  // [2]
  std::vector<Obs> obs;
  bool anisotropic = true;
  float max_log_scale = 0.35f;
  bool taper = false;
  double taper_prior = 0;  // residual per unit taper parameter, in model units

  Eigen::VectorXd residuals(const GlobalParams& P) const;
  // The parameters the solver moves, in solver order.
  std::vector<GlobalParam> freeParams(const GlobalParams& P, bool profile_pose_fixed) const;
  LevenbergMarquardtReport solve(GlobalParams& P, const LevenbergMarquardtOptions& lm,
                                 double jacobian_step, bool profile_pose_fixed = false) const;
};

// The initial pose: per view, a 2D similarity of the template's features to their pixels; the
// taper's reference height and face height.
GlobalParams initialParams(const FitContext& ctx);

// Brings the profile photo to the front photo's scale and vertical frame: pitch, scale and offset
// of the profile camera such that the landmarks both photos show (front_points, placed by the
// front photo) project onto their profile pixels, with each landmark's depth free. Independent
// of the template's shape, unlike a fit of the template's landmarks to the profile.
void alignProfileToFront(const std::vector<Vec3f>& front_points,
                         const std::vector<Vec2f>& profile_pixels, const ViewSetup& profile_view,
                         const FitOptions& options, GlobalParams* P);

GlobalFit runGlobalFit(const FitContext& ctx);

}  // namespace ph::fitting_internal
