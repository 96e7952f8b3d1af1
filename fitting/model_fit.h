#pragma once
// Stage 1 of the shape-prior fit: a MAP estimate of a statistical head model's identity
// coefficients (Gaussian prior with the modes' own variance), of its expression coefficients
// (fitted so that a smile or an open jaw in a photo does not bend the identity, then dropped)
// and of both cameras, to the landmarks and the silhouettes of the front and profile photos.
// A robust (Huber) loss keeps one bad landmark from bending the head. The cameras start from
// fitHead's global fit of the model's neutral; then camera and coefficient Gauss-Newton steps
// alternate, with the silhouette correspondences re-found every round.
// Stage 2 (fitHeadWithPrior) hands the stage-1 neutral to fitHead as the template's rest shape,
// so its ARAP and soft stages refine from, and are regularised toward, the model's shape.

#include <string>
#include <vector>

#include "core/camera.h"
#include "core/error.h"
#include "fitting/fit.h"
#include "head/shape_model.h"

namespace ph {

struct ModelFitOptions {
  int identity_modes = 0;       // identity modes fitted (the first ones); 0: all the model has
  bool fit_expressions = true;  // explain expression shapes in the photos (then dropped)
  int rounds = 6;               // camera + coefficient rounds, 1..50
  // Landmark noise, model units (metres) at the face: residuals are divided by it, so against
  // the unit-variance prior it sets how far the data may pull the coefficients. > 0
  float landmark_sigma = 0.006f;
  float contour_sigma = 0.004f;  // silhouette noise, metres, > 0
  float contour_weight = 1.0f;   // silhouette terms' weight relative to landmarks, >= 0 (0: none)
  int max_contour_points = 150;  // per view and round (evenly thinned), >= 0
  // Huber threshold in units of sigma: a residual beyond it counts linearly, not squared. > 0
  float huber = 2.0f;
  // Prior on the expression coefficients (each 0..1): weight of w_e^2 against the data. >= 0
  float expression_prior = 1.0f;
  float contour_max_distance = 0.08f;  // correspondences farther (x face height) are dropped, > 0
  // The jaw's outline landmarks (FitTemplate::outline_features) as fixed points in the front
  // view; false leaves the jaw's outline to the silhouette term.
  bool use_outline_features = true;
  // Landmarks left out (the back of the skull is the profile's rearmost point, not a vertex).
  std::vector<std::string> excluded_features = {"fdp.11.6"};
  int max_raster_size = 256;  // longer side of the mesh silhouette raster, 64..4096
  // Below the chin (x face height) the profile's silhouette may still match: the profile's
  // jaw line runs down to the neck past the chin's height. >= 0
  float profile_contour_below_chin = 0.05f;
  // A vertex whose normal faces the camera more than this (|normal . ray|) is not taken as a
  // silhouette point: its outline direction is ill-defined. (0, 1]
  float contour_max_facing = 0.4f;
  // Offset along the normal (x face height) that gives a silhouette point's outward image
  // direction; small, so that it stays the local direction. > 0
  float contour_normal_offset = 0.01f;
  // Camera Gauss-Newton steps per view and round (0: cameras stay at fitHead's), 0..20.
  int camera_steps = 2;
  // A view's camera is stepped only with at least this many observations (its 7 degrees of
  // freedom need 2D points spread enough). >= 1
  int camera_min_observations = 3;
  // Numeric-Jacobian step of the camera's rotation (radians) and log scale. > 0
  float camera_jacobian_step = 1e-3f;
  // The translation's step is camera_jacobian_step times this (metres; the head is ~0.2 m). > 0
  float camera_translation_step_scale = 0.1f;
  // Levenberg damping of the camera steps: H_ii += d (H_ii + d), so that a flat direction
  // cannot send a step far. > 0
  float camera_damping = 1e-3f;

  Status check() const;
};

struct ModelFitResult {
  std::vector<float> identity;          // K coefficients (unit variance)
  std::vector<float> expression;        // E coefficients, 0..1, ShapeModel::expression_names order
  std::vector<Vec3f> neutral;           // #V: the identity without expression, the model's frame
  std::vector<Vec3f> expressive;        // #V: with the fitted expression (what the photos show)
  Camera front_camera, profile_camera;  // project `expressive` into the photos
  bool has_profile = false;
  float landmark_rms_px[2] = {0, 0};  // per view, after the fit
  int contour_matches[2] = {0, 0};    // last round
};

// tmpl: the template (features, contour eligibility); model: on tmpl's topology.
// Errors: INVALID_ARGUMENT (bad options, a model of another vertex count, fewer than 4 front
// landmarks), FIT_FAILED.
Expected<ModelFitResult> fitShapeModel(const FitTemplate& tmpl, const ShapeModel& model,
                                       const FitInputs& inputs, const ModelFitOptions& options = {},
                                       const FitOptions& camera_init = {});

// tmpl with `rest` as its mesh's positions (inner-part rest depths recomputed).
FitTemplate withRestShape(const FitTemplate& tmpl, std::span<const Vec3f> rest);

// Stage 1, then (refine) fitHead from the stage-1 neutral; without refine, the stage-1 neutral
// with its cameras as a FitResult. stage1 (optional) receives the model fit.
Expected<FitResult> fitHeadWithPrior(const FitTemplate& tmpl, const ShapeModel& model,
                                     const FitInputs& inputs, const FitOptions& fit_options,
                                     const ModelFitOptions& model_options, bool refine,
                                     ModelFitResult* stage1 = nullptr);

}  // namespace ph
