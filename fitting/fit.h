#pragma once
// Calibrates the generic template head to one person from a front and a profile
// photo (Lai, Sun, Wang 2004, section 2, done without hand work):
//  1. photo alignment and global fit: a camera per photo (orthographic, or
//  pinhole with a known
//     focal length) with the head pose (roll and yaw in the front, pitch in the
//     profile) and an anisotropic scale of the template that may taper with
//     height (plus a depth shear), fitted to the landmarks and the silhouettes
//     together;
//  2. non-rigid fit: ARAP deformation (CGAL) driven by the feature points and
//  by correspondences
//     between the mesh's occluding-contour vertices and the photo silhouettes,
//     re-found every round (2D non-rigid ICP). Feature handles drag a graded
//     patch of neighbours; a landmark seen in one photo only slides along the
//     surface; rigid parts (eyes, teeth ...) follow by a similarity of their
//     surroundings; left/right symmetry is a soft prior.
// Everything is deterministic: the same inputs give bit-identical outputs.

#include <memory>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/error.h"
#include "core/landmarks.h"
#include "core/levenberg_marquardt.h"
#include "core/mesh.h"
#include "core/types.h"
#include "fitting/arap_deformer.h"
#include "fitting/inner_parts.h"
#include "fitting/soft_deformer.h"
#include "head/template_head.h"

namespace ph {

namespace fitting_internal {
struct ContourTarget;
}

// One photo's measurements.
struct FitView {
  Landmarks2D landmarks;  // pixels; ids as in core/landmarks.h, matched to
                          // template feature ids
  Raster<uint8_t> mask;   // head silhouette (>= 128 inside), photo size; empty:
                          // no silhouette term
  // Optional, mask size: >= 128 where the mask shows the head's own skin (face, ears, neck).
  // Where the silhouette's inside is something else (hair, a collar), its boundary is not the
  // head's outline: a head point inside the mask is not drawn to it, only one outside is
  // pulled in. Empty, of another size or without any skin: every boundary is the head's.
  Raster<uint8_t> skin;
  // Factor (> 0) on the shape-prior fit's silhouette noise in this view
  // (ModelFitOptions::contour_sigma): above 1 where the mask was cut from a busy background and
  // its outline is to be trusted less (PipelineOptions::silhouette_trust).
  float silhouette_sigma_scale = 1.0f;
  // Intrinsics only: `projection`, and for kPinhole fx, fy, cx, cy (see
  // Camera::focalPixelsFrom35mm). Pose, and the scale of an orthographic
  // camera, are estimated.
  Camera camera;
  // Ids of landmarks a person placed (a reviewer's corrections): their weight
  // is multiplied by FitOptions::pinned_landmark_weight, so the refit follows
  // them against the silhouettes and the other view.
  std::vector<std::string> pinned;
  // Ids that constrain the global fit (pose, scale, proportions) but not the
  // non-rigid stage: points that repeat others under a slightly different
  // template anchor, which help the overall proportions but would pull against
  // those points locally.
  std::vector<std::string> global_only;
  // The view's yaw about the head as a detector estimated it (degrees, 90: a true profile;
  // its side is the fit's, from the nose direction) and its confidence, 0 .. 1 (0: none). Used
  // by the shape-prior fit's camera priors (CameraPriorOptions).
  float yaw_deg = 0.0f;
  float yaw_confidence = 0.0f;
  // The silhouette's boundary lookup, derived from `mask` (withContourTargets); null: each
  // fit builds its own. One build fits the same masks up to four times.
  std::shared_ptr<const fitting_internal::ContourTarget> contour;
};

struct FitInputs {
  FitView front;    // the person looks at the camera
  FitView profile;  // either side; the side is detected from the nose direction.
                    // May be empty.
};

// `inputs` with each view's FitView::contour built from its mask (fits given the result share
// them instead of building their own).
FitInputs withContourTargets(FitInputs inputs);

// What the fitter needs from a template (makeFitTemplate builds it from a
// TemplateHead; tests and benchmarks can build it for any mesh).
struct FitTemplate {
  Mesh mesh;                           // model units, +Y up, face along +Z, midline at x = 0
  std::vector<FeaturePoint> features;  // ids matched against landmark ids
  std::vector<int> symmetry;           // #V mirror vertex, or empty (no symmetry prior)
  std::vector<int> rigid;              // vertices moved only rigidly (eyeballs, teeth ...)
  std::vector<int> no_contour;         // vertices never matched to a silhouette (neck ...)
  std::vector<int> ears;  // the ears' vertices: their folds turn edge-on everywhere, so the
                          // sliding outline landmarks (ModelFitOptions) never take them
  // Inner surfaces (the mouth cavity's vertices that no skin face uses) kept
  // behind `outer_faces` (the skin) after the fit, with their #inner depths
  // behind it at rest (depthsBehindSurface); inner empty: no such step.
  std::vector<int> inner;
  std::vector<float> inner_rest_depth;
  std::vector<int> outer_faces;
  // Landmark ids (e.g. "ibug.0".."ibug.16") that lie on the silhouette of the
  // neutral head: constrained in the front view only, as photo detectors put
  // them on the visible outline (on another person, or in perspective, the
  // anchors lie off it: stage 1 lets them slide, ModelFitOptions).
  std::vector<std::string> outline_features;
};

// The template head's parts mapped to fitter roles: eyes and teeth rigid, neck
// without contour.
FitTemplate makeFitTemplate(const TemplateHead& head);

// The fitter's soft-stage solver settings (see FitOptions::soft); the soft
// deformer's own defaults suit its other users. Chosen on the ICT-FaceKit
// fitting benchmark (bench/run fitting).
inline SoftArapOptions softDefaults() {
  SoftArapOptions o;
  o.iterations = 1;           // the ARAP result's rotations are already good
  o.laplacian_detail = true;  // smoother than the ARAP edge energy between constraints
  o.area_weight_power = 0.5;  // between per-vertex rows (dense eyes and lips dominate) and area
  return o;
}

// Numerics of the global fit's Levenberg-Marquardt solves
// (core/levenberg_marquardt.h).
inline LevenbergMarquardtOptions profileAlignmentSolverDefaults() {
  LevenbergMarquardtOptions o;
  o.relative_tolerance = 1e-12;  // four parameters and cheap residuals: converge tightly
  return o;
}
struct FitSolverOptions {
  // The landmark fit and the refit after the profile alignment (each up to
  // max_iterations).
  LevenbergMarquardtOptions global;
  int global_contour_iterations = 30;  // per silhouette round of the global fit, >= 0
  LevenbergMarquardtOptions profile_alignment = profileAlignmentSolverDefaults();
  // Central-difference step of the numeric Jacobians, relative to max(1,
  // |parameter|), (0, 0.1].
  double jacobian_step = 1e-5;
  Status check() const;
};

// Defaults were chosen on the ICT-FaceKit benchmarks (bench/run fitting,
// bench/e2e); their figures live in bench/RESULTS.md.
struct FitOptions {
  // Global fit.
  bool anisotropic = true;      // per-axis scale of the template (else uniform)
  float max_log_scale = 0.35f;  // |log| of each axis scale is clamped to this (0.35: x1.42)
  // Taper: each axis scale changes linearly (in log) with height, and depth
  // shears with height, so a narrow jaw under a wide forehead or a sloping
  // forehead is fitted globally instead of by the ARAP stage (which spreads
  // such low-frequency changes poorly). Needs `anisotropic`.
  bool global_taper = true;
  // Prior against taper: model units of landmark residual per unit taper
  // parameter, >= 0.
  float global_taper_prior = 0.03f;
  // After the profile is brought to the front's scale and vertical frame
  // (landmarks both photos show), its pitch and scale stay fixed; false lets
  // the joint fit refine them against the template's shape (which biases the
  // pitch when the person's profile differs).
  bool fix_profile_pose = true;
  // Only profile landmarks this confident (and seen in the front too) align the
  // profile to the front: points placed from appearance (eye corner, brow end,
  // confidence about 0.6) are too loosely the front detector's same point to
  // set the profile's pitch, though they still constrain the fit. 0 .. 1
  float profile_alignment_min_confidence = 0.7f;
  // Shared landmarks the profile alignment needs to fit the profile's pitch
  // (three fix its scale and offsets); with fewer the head is taken as level
  // and, for orthographic cameras, the profile's vertical offset follows the
  // front's. >= 4
  int profile_pitch_min_points = 4;
  // |pitch| (the head's nod) the profile alignment may give the profile camera, degrees, > 0:
  // a real pair's misread profile gave -70 (issue #19), which no photo of a person shows;
  // realistic photos stay within +-12 (issue #19's range), and 25 leaves room.
  float profile_max_pitch_deg = 25.0f;
  // Landmarks the global fit leaves out (the non-rigid stage uses them). The
  // back of the skull is wherever the profile's outline is rearmost, a fixed
  // template vertex at another height, and in the global fit it bent the whole
  // face's depth.
  std::vector<std::string> nonrigid_only_features = {"fdp.11.6"};
  // ICP rounds with silhouettes in the global fit, 0..10 (more rounds cost time
  // for no gain).
  int global_contour_rounds = 1;
  float global_contour_weight = 0.5f;  // contour vs landmark weight in the global fit, >= 0
  FitSolverOptions solver;
  // Matched landmarks a fit needs: fewer front ones fail (INVALID_ARGUMENT), >=
  // 4; with fewer profile ones the profile is ignored, >= 3 (the profile
  // alignment's minimum).
  int min_front_landmarks = 4;
  int min_profile_landmarks = 3;
  // Face height (eye line to chin) as a fraction of the template's height when
  // the template lacks the chin or eye-corner features, (0, 1]; 0.4 is a head's
  // usual proportion.
  float face_height_fallback = 0.4f;
  // Non-rigid fit.
  // ARAP (CGAL, hard handles) rounds, then soft rounds; contours are re-found
  // every round.
  int icp_rounds = 1;  // ARAP rounds (0 and soft_rounds 0: global fit only), 0..20
  // ARAP per round: few local/global iterations keep the deformation close to a
  // smooth (Laplacian-like) interpolation of the handles, which fits faces
  // better than full rigidity.
  ArapOptions arap = {2, 1e-4, 0.0};
  // Soft refinement on top of the ARAP result (fitting/soft_deformer.h): the
  // round's observations become penalties (x - t)^T A (x - t) with A the
  // observation's own normal matrix, so a 2D measurement no longer pins the
  // unseen coordinate, against Laplacian detail preservation of the global
  // shape (rotated by the ARAP result's rotations), whose squared operator
  // spreads corrections smoothly where hard ARAP handles leave tents and
  // bulges.
  int soft_rounds = 1;        // 0..20
  float soft_weight = 10.0f;  // observation penalty against the shape term, > 0
  SoftArapOptions soft = softDefaults();
  float soft_contour_weight = 1.0f;  // silhouette penalties relative to landmark ones, > 0
  // The soft stage moves the vertices within this many face heights of a
  // matched landmark (the back of the head and the neck keep the ARAP result,
  // which halves the solver's cost); 0: all.
  float soft_region_radius = 1.2f;     // >= 0
  bool soft_patches = true;            // graded feature patches as penalties in the soft rounds
  float soft_patch_weight = 1.0f;      // their weight relative to the handle's, >= 0
  float contour_max_distance = 0.08f;  // correspondences farther than this * face height are
                                       // dropped (face height: eye line to chin), > 0
  // Silhouette terms of the non-rigid stage per view (the global fit always
  // uses both).
  bool nonrigid_front_contour = true;
  bool nonrigid_profile_contour = true;
  int contour_stride = 1;  // use every k-th contour vertex, >= 1
  // Contour vertices whose normal is within acos(this) of the view ray are not
  // on the occluding contour and take no silhouette constraint; 1 disables the
  // test (and the direction test: the outline must lie along the normal's image
  // direction). (0, 1]
  float contour_normal_max_cos = 0.4f;
  // The direction test: a correspondence farther than contour_direction_min_px
  // pixels (nearer ones have no reliable direction) must point within
  // acos(contour_direction_min_cos) of the image direction of the vertex
  // normal, which is measured over contour_normal_probe face heights along it
  // (short enough to stay local, long enough against rounding).
  float contour_direction_min_px = 1.0f;   // >= 0
  float contour_direction_min_cos = 0.7f;  // 0 .. 1
  float contour_normal_probe = 0.01f;      // (0, 1]
  // Fraction of the contour residual each non-rigid round moves a vertex
  // (damped ICP), (0, 1].
  float contour_step = 1.0f;
  // Graded falloff: each feature handle drags its neighbours within this radius
  // (* face height) with weight (1 - (d/r)^2)^2; 0 gives single-vertex handles.
  float feature_patch_radius = 0.05f;
  // Neighbours weighted below this are left out of the patch (to the deformer's
  // own smoothness: the outer half of the radius by default), 0 .. 1.
  float feature_patch_min_weight = 0.5f;
  float symmetry_weight = 0.3f;  // weight of the mirrored observations, 0 (off) .. 1
  // A landmark seen in one view only fixes two of its three coordinates; the
  // third follows the surface's tangent plane (the template point slides along
  // the surface instead of denting it), with this weight relative to the
  // observation, >= 0 (0: the unseen coordinate stays).
  float landmark_slide_weight = 0.5f;
  // Sliding applies only where the surface faces the view within acos(this)
  // (0.3: 73 degrees); closer to the silhouette it would turn small image
  // corrections into long depth spikes.
  float landmark_slide_min_cos = 0.3f;  // 0 .. 1
  // Also for landmarks both photos see: trades landmark exactness for less
  // denting where the template's landmark is not quite the person's anatomical
  // point.
  bool landmark_slide_both_views = false;
  // Per-vertex targets solve their observations' 3x3 normal equations with this
  // fraction of the matrix's trace added to the diagonal: a weak pull to the
  // current place that keeps the directions no view observes, [0, 0.1].
  float target_regularization = 1e-4f;
  // Rigid parts (and deformable pieces without a landmark) follow the
  // similarity of the rigid_anchor_count nearest deformable vertices, >= 3; a
  // piece with fewer than rigid_min_anchors such vertices stays put, 3 ..
  // rigid_anchor_count.
  int rigid_anchor_count = 40;
  int rigid_min_anchors = 4;
  float pinned_landmark_weight = 4.0f;  // see FitView::pinned; >= 1
  bool use_outline_features = true;     // constrain FitTemplate::outline_features in the front
  // Region of the silhouettes: front contours are used above this fraction of
  // the chin-to-eye height (0.45 would be the jaw angle, below which the jaw is
  // inside the neck's silhouette; the soft stage fits the jaw's outline down to
  // the chin), profile contours above the chin minus
  // `profile_contour_below_chin` face heights.
  float front_contour_min_height = 0.0f;  // -1 .. 1
  // Front contours are used below this height (same units: 1 is the eye line);
  // large: no limit.
  float front_contour_max_height = 100.0f;   // > front_contour_min_height
  float profile_contour_below_chin = 0.05f;  // 0 .. 1
  int max_raster_size = 512;  // cells along the internal silhouette raster over the head, 64..4096
  // FitTemplate::inner kept behind the skin after the non-rigid stage (see
  // inner_parts.h).
  bool keep_inner_parts_inside = true;
  InnerPartOptions inner_parts;

  Status check() const;
};

// One constraint's misfit after the fit, for QA.
struct ConstraintResidual {
  std::string id;            // landmark id, or "contour"
  int view = 0;              // 0 front, 1 profile
  float pixels = 0;          // image distance between the projected model point and the measurement
  bool global_only = false;  // FitView::global_only: not in landmark_rms_px
};

struct FitResult {
  Mesh mesh;              // the fitted head: template topology, parts and UVs
  Mesh global_mesh;       // after the global fit only (stage 1), same topology
  Camera front_camera;    // estimated, model frame of `mesh`
  Camera profile_camera;  // estimated; only meaningful when the profile had
                          // landmarks
  bool has_profile = false;
  Vec3f axis_scale = Vec3f::Ones();  // global per-axis scale of the template
  float front_roll_deg = 0, front_yaw_deg = 0,
        profile_pitch_deg = 0;                         // removed head pose
  std::vector<ConstraintResidual> landmark_residuals;  // every matched landmark, after the fit
  float landmark_rms_px[2] = {0, 0};                   // per view
  float contour_rms_px[2] = {0, 0};  // per view, over the last round's correspondences
  int contour_matches[2] = {0, 0};
  int arap_factorizations = 0;
  int inner_vertices_pushed = 0;  // FitTemplate::inner vertices the fit had left outside the skin
};

// Errors: INVALID_ARGUMENT (bad options, fewer than
// FitOptions::min_front_landmarks matched front landmarks, mask size not the
// camera size), INVALID_MESH, FIT_FAILED (solver failure).
Expected<FitResult> fitHead(const FitTemplate& tmpl, const FitInputs& inputs,
                            const FitOptions& options = {});

// The non-rigid stage alone, from known cameras (the shape prior's stage 1, whose cameras were
// fitted with its shape): the template's shape is the start and rest shape, and no global fit
// re-estimates the pose or proportions the prior has set. Errors: as fitHead.
Expected<FitResult> refineHead(const FitTemplate& tmpl, const FitInputs& inputs,
                               const FitOptions& options, const Camera& front_camera,
                               const Camera& profile_camera);

}  // namespace ph
