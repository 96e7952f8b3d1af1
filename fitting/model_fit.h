#pragma once
// Stage 1 of the shape-prior fit: a MAP estimate of a statistical head model's identity
// coefficients (Gaussian prior with the modes' own variance), of its expression coefficients
// (fitted so that a smile or an open jaw in a photo does not bend the identity, then dropped)
// and of both cameras, to the landmarks and the silhouettes of the front and profile photos.
// A robust (Huber) loss keeps one bad landmark from bending the head. The cameras start from
// fitHead's global fit of the model's neutral; then camera and coefficient Gauss-Newton steps
// alternate, with the silhouette correspondences re-found every round.
// Stage 2 (fitHeadWithPrior with refine) hands the stage-1 shape the photos show to fitHead's
// non-rigid stage as the template's rest shape, at stage 1's cameras, so its ARAP rounds refine
// from, and are regularised toward, the model's shape (PriorRefineOptions); the fitted expression
// is then taken back out.

#include <string>
#include <vector>

#include "core/camera.h"
#include "core/error.h"
#include "fitting/fit.h"
#include "head/shape_model.h"

namespace ph {

// Plausibility bounds on the two cameras' poses about the head (the model frame), degrees: yaw
// about the head's vertical axis (0: in front, 90: a true profile), elevation (> 0: from above)
// and the image's roll. For the profile camera, roll is the head's nod and elevation its tilt
// towards a shoulder. Beyond a bound the pose pays one sigma of landmark misfit per
// `softness_deg`, so a bound gives way only to strong evidence. Sources: the capture guide asks
// for a frontal and a side photo; issue #19's realistic range is a profile turned 60-100 degrees
// with pitch and roll up to 12 degrees; the front landmarker accepts a yaw up to 30 degrees
// (FrontLandmarksOptions::max_yaw_deg). A real pair whose profile camera came out pitched
// -70 degrees (issue #19) is what the bounds prevent.
struct CameraPriorOptions {
  bool enabled = true;
  float front_max_yaw_deg = 25.0f;          // |yaw| of the front camera, >= 0
  float front_max_elevation_deg = 25.0f;    // >= 0
  float front_max_roll_deg = 25.0f;         // >= 0
  float profile_min_yaw_deg = 60.0f;        // |yaw| of the profile camera, 0 .. max
  float profile_max_yaw_deg = 100.0f;       // <= 180
  float profile_max_elevation_deg = 20.0f;  // the head's tilt seen from the side, >= 0
  float profile_max_roll_deg = 20.0f;       // the head's nod seen from the side, >= 0
  float softness_deg = 2.0f;                // > 0
  // The profile's yaw estimate (FitView::yaw_deg, e.g. from the visible eye) as a soft prior
  // with this sigma at confidence 1 (sigma / sqrt(confidence) below), degrees; it also turns
  // the profile camera to that yaw before the fit. > 0
  float yaw_estimate_sigma_deg = 8.0f;
  // Off by default: on the e2e bench's profiles turned 60-100 degrees the estimate costs
  // accuracy (bench/RESULTS.md).
  bool use_yaw_estimate = false;
  // A camera step may not take a view's scale at the head (pixels per metre) further than this
  // factor from the global fit's, which measured it over all the view's landmarks: a step
  // beyond is stage 1 diverging (a profile collapsing to a point), not refining; the view
  // keeps its last camera. >= 1
  float max_scale_change = 1.25f;
  Status check() const;
};

// The focal length of a photo without one (orthographic intrinsics: no EXIF focal length),
// estimated with the cameras (see `shared`). The prior over
// 35 mm-equivalent focal lengths is a mixture: a log-normal around phone main cameras
// (24-28 mm equivalent on current phones; issue #19's realistic range is 22-52 mm) and a
// far/telephoto component, uniform in log focal length from `far_min_35mm` to `max_35mm`, at
// whose end the camera is orthographic (a head 0.2 m deep at tens of metres).
struct FocalEstimateOptions {
  // On: with the restart and the selection below it gains on perspective photos without EXIF
  // and no longer loses on orthographic ones (bench/RESULTS.md, e2e and realistic).
  bool enabled = true;
  float prior_35mm = 28.0f;      // the log-normal's median, > 0
  float prior_log_sigma = 0.3f;  // its sigma in log focal length, > 0
  float far_weight = 0.3f;       // the far component's share of the prior, 0 .. 1
  float far_min_35mm = 50.0f;    // where it starts, > 0
  float min_35mm = 14.0f;        // search range, 0 < min < max
  float max_35mm = 1000.0f;      // the orthographic limit
  // Focal lengths tried (with the landmarks alone, a few camera and coefficient steps each)
  // before the joint fit starts from the best; empty: start from prior_35mm.
  std::vector<float> candidates_35mm = {20.0f, 26.0f, 35.0f, 50.0f, 80.0f, 1000.0f};
  int candidate_rounds = 3;  // camera + coefficient steps per candidate, 1..20
  // Weight of the prior's -2 log p against the data's squared sigma-residuals, >= 0.
  float prior_weight = 1.0f;
  // One focal length for both photos: one phone usually takes both, and the profile's
  // landmarks, near one plane, say little of its perspective (estimated alone, an orthographic
  // profile came out at 300-400 mm and pulled the front's with it); false: one per photo.
  bool shared = true;
  // When the candidates find a perspective camera, stage 1 starts again from fitHead's global
  // fit with that focal length, as if EXIF had given it (the orthographic global fit's pose,
  // dolly-zoomed, is a worse start); the focal length stays free.
  bool restart = true;
  // Model selection against orthographic: at the start of round `selection_round` both
  // hypotheses (the estimated focal lengths, and every estimated photo orthographic) are refit
  // to that round's observations (`selection_steps` camera and coefficient steps each); the
  // perspective one is kept only if its likelihood ratio, with the noise variance estimated
  // from its own residuals (n log(RSS_ortho / RSS_persp) for n residual rows), beats
  // `selection_penalty` x log n. At 1 that is BIC's penalty for the one extra parameter; the
  // rows are not independent (neighbouring outline points, a detector's correlated landmark
  // errors) and detector bias on orthographic renders reads as a mild perspective, so the
  // factor is measured: e2e heads 0-9 gave 20-80 on orthographic renders and 123-393 on
  // pinhole ones (log n ~6), and 16 is the gap's geometric middle (bench/RESULTS.md). When
  // orthographic wins, stage 1 begins again from the start it has without the estimate, so the
  // head is the one the fit without it gives (the perspective attempt's state, refit
  // orthographic, landed elsewhere and lost on the realistic bench).
  bool select = true;
  int selection_round = 2;          // 0 .. ModelFitOptions::rounds - 1
  int selection_steps = 3;          // 1..20
  float selection_penalty = 16.0f;  // >= 0
  // Perspective is kept only for estimates up to this focal length (35 mm equivalent): longer
  // lenses see a head nearly orthographically, and every misread of an orthographic render
  // seen read 53-67 mm (e2e in-model heads 1 and 8, out-of-model head 16). > 0
  float max_selected_35mm = 50.0f;
  Status check() const;
};

// iBUG 48..67: the lips' points, outer and inner.
std::vector<std::string> lipLandmarkIds();

// The refinement after stage 1 (fitHeadWithPrior with refine: a reviewer's refit, or
// PipelineOptions::ShapePrior::kModelThenRefine) runs FitOptions' non-rigid stage with these in
// place of FitOptions' own, from stage 1's expressive shape at its cameras. Chosen on e2e and
// the realistic bench with true front points as a reviewer's, all or some (bench/RESULTS.md).
struct PriorRefineOptions {
  int icp_rounds = 1;   // FitOptions::icp_rounds, 0..20
  int soft_rounds = 0;  // FitOptions::soft_rounds, 0..20
  // The template-only fit needs mirrored observations and tangent sliding to stand in for what
  // its photos do not show; stage 1's shape already carries the person's asymmetry and the depth
  // of the points one view sees, and those terms pull it back to the template's assumptions.
  float symmetry_weight = 0.0f;        // FitOptions::symmetry_weight, 0..1
  float landmark_slide_weight = 0.0f;  // FitOptions::landmark_slide_weight, >= 0
  // FitOptions::nonrigid_front_contour and nonrigid_profile_contour: on realistic photos (hair,
  // clutter, beards) the outlines mislead the refinement more than stage 1, whose silhouette
  // noise follows the background (FitView::silhouette_sigma_scale).
  bool silhouettes = false;
  // When a person placed any point (FitView::pinned), the refinement follows those, all of
  // them, and nothing else: detected points count in stage 1 alone, where the prior tempers
  // their noise.
  bool placed_only = true;
  // Detected points the refinement leaves to stage 1 when it follows detections (no point
  // placed, or placed_only false). The jaw's outline points (FitTemplate::outline_features)
  // mark the face's edge, whose place on the head changes with the view: stage 1 slides them
  // along the occluding contour, where the refinement would pin them to fixed anchors (false
  // leaves them to stage 1).
  bool outline_features = false;
  // The lips move most with expression, and what the expression shapes do not explain of a
  // smile would stay in the neutral head.
  std::vector<std::string> model_only_features = lipLandmarkIds();
  Status check() const;
};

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
  // At 1 the detector's conventions read as expressions: on neutral photos the fit raised the
  // brows by 0.4 of browInnerUp, as much as on expressive ones. 10 is measured on e2e and the
  // realistic bench (bench/RESULTS.md).
  float expression_prior = 10.0f;
  float contour_max_distance = 0.08f;  // correspondences farther (x face height) are dropped, > 0
  // The jaw's outline landmarks (FitTemplate::outline_features) as fixed points in the front
  // view; false leaves the jaw's outline to the silhouette term.
  bool use_outline_features = true;
  // Those outline landmarks slide: each round they pull the mesh's occluding contour where it
  // passes nearest them, within outline_search_radius (metres, > 0) of their anchors, instead of
  // the anchors themselves (the net marks the face's edge, which a perspective photo or another
  // face puts elsewhere on the head than the template's anchors). false: fixed at the anchors.
  bool slide_outline_features = true;
  float outline_search_radius = 0.035f;
  // A sliding landmark still holds to its anchor, with this factor on its sigma (>= 1): the
  // net's place along the outline is loose, not free. Both chosen on e2e and the realistic
  // bench (bench/RESULTS.md).
  float outline_anchor_sigma_scale = 3.0f;
  // Front landmarks between the ends of a feature's contour (the lids, brows and lips: iBUG 18-20,
  // 23-25, 37, 38, 40, 41, 43, 44, 46, 47, 49, 50, 52, 53, 55, 56, 58, 59, 61, 63, 65, 67) count
  // only across that contour, whose direction the net's neighbouring points give. Where along a
  // lid or lip line such a point sits is the annotation's convention, not the face's shape
  // (geometric morphometrics' sliding semilandmarks, Bookstein 1997); the corners, the ends and
  // the midline points keep both components. Off: it gains on e2e's clean renders but loses on
  // the realistic bench, where the jaw's outline points then weigh more (bench/RESULTS.md).
  bool slide_contour_features = false;
  // Landmarks left out (the back of the skull is the profile's rearmost point, not a vertex).
  std::vector<std::string> excluded_features = {"fdp.11.6"};
  // Front-photo landmarks whose detector convention differs from the model's anchor: the
  // anchor moves by this much (model X and Y, metres) for the front view. The nose-bridge
  // points iBUG 27..30 lie 5-7 mm lower in the landmark net's output than on ICT-FaceKit's
  // landmark vertices, which the template's anchors follow (0.66 mm RMS), on every render kind
  // measured: e2e orthographic and pinhole, and realistic seed 2 (the calibration set; sd ~2 mm
  // per photo); the nose is drawn by its geometry's shading, not by a texture of the renderer's.
  // On real faces the net reads the bridge lower than dlib's 300-W predictor too, by less
  // (bench/run convention); that smaller drop and the brows' offsets lost on the realistic
  // bench (bench/RESULTS.md).
  std::vector<std::pair<std::string, Vec2f>> front_anchor_offset_m = {
      {"ibug.27", Vec2f(0, -0.0048f)},
      {"ibug.28", Vec2f(0, -0.0060f)},
      {"ibug.29", Vec2f(0, -0.0071f)},
      {"ibug.30", Vec2f(0, -0.0058f)}};
  // The profile photo's landmark and silhouette noise against the front's: a factor on both
  // sigmas for the profile view, [0.1, 100].
  float profile_sigma_scale = 1.0f;
  // A further factor for a profile read without the eye found on the face side
  // (FitView::yaw_confidence 0), [1, 100]: such reads can be the outline misread.
  float unconfirmed_profile_sigma_scale = 1.0f;
  int max_raster_size = 256;  // cells along the mesh silhouette raster over the head, 64..4096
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
  CameraPriorOptions camera_prior;
  FocalEstimateOptions focal;
  PriorRefineOptions refine;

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
  // Per view, the focal length estimated for a photo without one (35 mm equivalent; 0: known
  // or not estimated; FocalEstimateOptions::max_35mm: the orthographic limit).
  float estimated_focal_35mm[2] = {0, 0};
  // FocalEstimateOptions::select's statistic (the likelihood ratio of perspective over
  // orthographic) and the penalty it had to beat; 0 / 0 when no selection ran.
  float perspective_evidence = 0, perspective_penalty = 0;
  // The profile read had no eye found and unconfirmed_profile_sigma_scale discounted it.
  bool profile_unconfirmed = false;
};

// tmpl: the template (features, contour eligibility); model: on tmpl's topology.
// Errors: INVALID_ARGUMENT (bad options, a model of another vertex count, fewer than 4 front
// landmarks), FIT_FAILED.
Expected<ModelFitResult> fitShapeModel(const FitTemplate& tmpl, const ShapeModel& model,
                                       const FitInputs& inputs, const ModelFitOptions& options = {},
                                       const FitOptions& camera_init = {});

// tmpl with `rest` as its mesh's positions (inner-part rest depths recomputed).
FitTemplate withRestShape(const FitTemplate& tmpl, std::span<const Vec3f> rest);

// Stage 1, then (refine) the non-rigid stage from the stage-1 expressive shape at its cameras
// (ModelFitOptions::refine), less the fitted expression; without refine, the stage-1 neutral
// with its cameras as a FitResult. Either way every landmark's residual is measured, followed
// by the refinement or not. stage1 (optional) receives the model fit.
Expected<FitResult> fitHeadWithPrior(const FitTemplate& tmpl, const ShapeModel& model,
                                     const FitInputs& inputs, const FitOptions& fit_options,
                                     const ModelFitOptions& model_options, bool refine,
                                     ModelFitResult* stage1 = nullptr);

}  // namespace ph
