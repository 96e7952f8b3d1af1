#pragma once
// Two photos in, a rigged, textured, validated GLB out: decode -> front landmarks -> profile
// landmarks -> fit -> texture -> rig -> GLB, with a QA report (docs/report.md) and thumbnails.

#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "fitting/fit.h"
#include "fitting/model_fit.h"
#include "landmarks/background_spread.h"
#include "landmarks/front_eyes.h"
#include "landmarks/front_landmarks.h"
#include "landmarks/profile_landmarks.h"
#include "rig/face_rig.h"
#include "services/batch.h"
#include "services/landmark_corrections.h"
#include "texturing/texture_builder.h"

namespace ph {

// The fitter's settings for detected landmarks, which are noisier and sparser than the fitting
// bench's exact ones: a weaker observation penalty in the soft stage, and a pull of the soft
// stage towards the ARAP result, which keeps a correction near the point that asked for it (a
// profile eye corner set deeper than the template's no longer sinks the whole cheek). With
// exact landmarks the pull costs a little accuracy, so it is not the fitter's default.
inline FitOptions detectedLandmarkFitOptions() {
  FitOptions o;
  o.soft_weight = 1.0f;
  o.soft.regularization = 1e-2;
  return o;
}

// Stage 1's settings for the profile stage's reads: a read whose eye was not found on the face
// side is often the outline misread (the nose tip found at the brow or the back of the head;
// bench/RESULTS.md), so it is discounted (ModelFitOptions::unconfirmed_profile_sigma_scale) and
// the front photo and the prior shape the head.
inline ModelFitOptions detectedProfileModelFitOptions() {
  ModelFitOptions o;
  o.unconfirmed_profile_sigma_scale = 3.0f;
  return o;
}

// The top of the head (fdp.11.4) in the front photo, from its head mask: the highest mask
// pixel over the middle of the face box.
struct HeadTopOptions {
  float face_inset = 0.25f;  // of the face box width, left out on each side (the middle half)
  // Mask pixels this close to the photo's top edge: the head is cropped, no head top.
  int cropped_rows = 1;
  // A head top closer above the eyes than this fraction of eye-to-chin is not a head's.
  float min_above_eyes = 0.6f;
  float confidence = 0.8f;  // of the point, for the fit's weights

  Status check() const;
};

// Each view's silhouette noise from how busy the background next to its head mask is
// (landmarks/background_spread.h): a mask cut against a plain wall follows the head's outline,
// while one cut from a photographic or cluttered background often takes in some of it or leaves
// out some head, and the fit should lean on it less (bench/RESULTS.md, realistic).
struct SilhouetteTrustOptions {
  // The spread (8-bit levels) at or below which a background is plain (factor 1) and at or
  // above which it is busy (the view's max factor), linear between: a plain wall reads about
  // its JPEG noise, photographic and cluttered backgrounds tens of levels.
  float plain_spread = 8.0f;
  float busy_spread = 40.0f;
  // The factors on ModelFitOptions::contour_sigma for a busy background, per view; 1: off.
  float front_max_sigma_scale = 2.0f;
  float profile_max_sigma_scale = 2.0f;
  BackgroundSpreadOptions band;

  Status check() const;
  // FitView::silhouette_sigma_scale for a view's spread (nullopt: unmeasured, 1).
  float sigmaScale(std::optional<float> spread, bool profile) const;
};

// Plausibility checks of the fitted head (services/plausibility.cpp; docs/report.md
// `qa.plausibility`). Lengths in metres (the shape model's units).
struct PlausibilityOptions {
  bool enabled = true;
  // A head failing a check is replaced by the conservative fit, the shape model's mean person
  // under the global fit alone (its own pose, proportions and cameras)
  // (report.fallback.conservative_fit); when that fails too, or without the fallback, the build
  // fails with IMPLAUSIBLE_HEAD instead of writing a broken GLB.
  bool conservative_fallback = true;
  double conservative_quality = 0.1;  // quality cap of a head the fallback replaced, [0, 1]
  // The conservative fit is stage 1 with its landmark and silhouette noise this many times the
  // fit's: the prior then outweighs the photos (100 to 1 at 10), so the head is the mean person
  // posed and sized by the photos. The global fit alone is no conservative head: its per-axis
  // scales and rigid groups can squash a cranium. >= 1
  float conservative_sigma_scale = 10.0f;
  // Skin faces crossing another skin face, beyond the template's own count (lips and lids that
  // touch at rest may graze). >= 0
  int max_intersecting_faces = 20;
  // Eyeball centre (mean of the eye part) against the centre of its lids, beyond the template's
  // offset: a socket is ~1 cm deep, and ICT's people keep the eyeball within ~2 mm of the
  // template's place in its lids. > 0
  float max_eye_offset = 0.005f;
  // Inner lip gap (iBUG 62 to 66) / mouth width (48 to 54) beyond the template's: the lips of a
  // neutral face meet; a jaw open by 1 cm gives ~0.2. > 0
  float max_mouth_gap = 0.15f;
  // Cranium (skin above the eyeball centres, ears left out): glabella-opisthocranion length and
  // breadth above the ears. Pheasant's Bodyspace tables (British adults 19-65, 5th-95th
  // percentile): length men 180-205 mm, women 165-190 (SD 7-8); breadth men 145-165, women
  // 135-150 (SD 6); Hong Kong adults breadth up to 170. Bounds: ~3 SD past those.
  float min_head_length = 0.14f, max_head_length = 0.23f;
  float min_head_breadth = 0.115f, max_head_breadth = 0.19f;
  // Cephalic index (breadth / length): 0.70-0.90 spans dolichocephalic to hyperbrachycephalic
  // populations (Martin and Saller's classes); widened by 0.05 and 0.1.
  float min_cephalic_index = 0.65f, max_cephalic_index = 1.0f;
  // Vertex-to-menton height / length: ~1.15-1.2 for mean adults (Farkas 1994: v-gn ~215-235
  // mm against g-op ~185-197); a cone or a flattened skull leaves the +-20% band.
  float min_height_ratio = 0.95f, max_height_ratio = 1.45f;

  Status check() const;
};

// How the QA report scores a build (docs/report.md): each component maps a figure linearly
// onto 0..1 and flags what it measures with a reason when weak; the quality, which orders the
// review queue, comes from a predicted error (below), because on the realistic bench the
// components do not follow the true error (bench/RESULTS.md).
struct QaOptions {
  // qa.quality = 1 - (predicted error - quality_full_mm) / quality_span_mm, clamped to 0..1. The
  // predicted error (qa.predicted_error_mm) is error_intercept_mm plus, per observable, its
  // weight times its value: the fitted face's departure from the shape model's mean person
  // (qa.plausibility.figures.face_departure_mm: a fit that moved far has more often moved the
  // wrong way), the front landmark RMS / face width, the eyeballs' offset in their lids against
  // the mean person (mm, the larger of the two), and the inner-lip gap / mouth width of the
  // rest shape (an expression the fit took for identity). The weights are a non-negative
  // least-squares fit of the true error on bench/run realistic --seed 2 --pairs 150, the bounds
  // its predictions' 5th and 95th percentiles; the Spearman figures, calibration and held out,
  // are in bench/RESULTS.md.
  double error_intercept_mm = 0.81;
  double error_per_face_departure_mm = 0.44;
  double error_per_landmark_rel = 6.4;
  double error_per_eye_offset_mm = 0.29;
  double error_per_mouth_gap = 0.0;
  double quality_full_mm = 1.17, quality_span_mm = 0.54;
  double reason_below = 0.6;  // components scoring below this give a reason in the report
  // Front landmark RMS / face width: full marks up to landmark_full, none landmark_span above
  // (the realistic bench's 5th and 95th percentiles, bench/RESULTS.md).
  double landmark_full = 0.02, landmark_span = 0.03;
  // Delta E of the front/side seam after blending: full marks up to seam_full.
  double seam_full = 2.0, seam_span = 6.0;
  // Delta E of the skin between the photos after a global colour transfer: a large step that
  // a change of light does not explain.
  double photo_agreement_full = 10.0, photo_agreement_span = 10.0;
  // Profile silhouette IoU (the photo mask has hair and neck the bald template lacks, so
  // silhouette_zero + silhouette_span is already good): 0 at silhouette_zero.
  double silhouette_zero = 0.5, silhouette_span = 0.25;
  double unregistered_profile = 0.3;  // the score when the profile was not registered
  // The score when the profile's read was unconfirmed (ModelFitResult::profile_unconfirmed).
  double unconfirmed_profile = 0.5;
  EyeStateOptions eyes;  // closed eyes in the front photo (landmarks/front_eyes.h)
  PlausibilityOptions plausibility;

  Status check() const;
};

struct PipelineOptions {
  int texture_size = 2048;         // 1024, 2048 or 4096
  int threads = 1;                 // OpenCV/worker threads for one head, >= 1
  bool pick_largest_face = false;  // else MULTIPLE_FACES when two comparable faces are found
  // Photos are decoded at the smallest JPEG scale whose longer side reaches this; 0 picks
  // 3/4 of the texture size (the face covers well under half of the atlas).
  int decode_dimension = 0;
  int64_t max_pixels = 120'000'000;  // larger photos fail with IMAGE_TOO_LARGE
  bool thumbnails = true;            // front, 45 degree and side renders next to the GLB
  int thumbnail_size = 384;
  int jpeg_quality = 90;         // embedded skin texture
  int segmentation_rows = 800;   // head segmentation and profile points run at most this high
  bool front_silhouette = true;  // segment the head in the front photo for fit, texture and QA
  // A front mask holding fewer of the inner face points (iBUG 17..67) than this share is not
  // the head (skin-coloured clothes or wall taken instead) and is dropped: a wrong silhouette
  // misleads the fit and hides the face from the texture; without one the build goes on.
  float front_mask_min_face_share = 0.9f;
  // Label each view's head mask as skin or not (the face's own colour) so that the fit's
  // silhouette term is not drawn to hair or clothing over the head's outline (FitView::skin).
  bool front_silhouette_skin = true;
  bool profile_silhouette_skin = true;
  SilhouetteTrustOptions silhouette_trust;
  // When the profile stage fails (NO_HEAD, HEAD_CROPPED, WRONG_VIEW) on a photo in which the
  // face search sees a face turned away and no frontal one, build from the front photo alone:
  // depth from the shape prior; QA's profile component and the report's `fallback` say why. A
  // profile photo without a head, a blank, or a second front photo still fails (and see
  // greyscale_max_spread, front_only_on_unread_profile).
  bool front_only_fallback = true;
  // A greyscale profile photo (measureTones' mean channel spread at most this, 8-bit units)
  // whose profile stage finds no head and whose face search finds no face falls back too,
  // unless it is nearly blank (luma sd below blank_max_luma_sd). Real greyscale JPEGs have
  // no spread; a colour photo's is tens of units.
  float greyscale_max_spread = 3.0f;
  float blank_max_luma_sd = 8.0f;
  bool front_only_on_greyscale = true;  // false: the greyscale case's NO_HEAD stands
  // A profile stage that found a head-like region but could not read it (HEAD_CROPPED,
  // WRONG_VIEW) falls back too when the face search sees no face in the photo and it is not
  // blank: skin-coloured clutter (leaves, wood) merged with the head or hid its nose, and
  // the realistic bench's front-only heads are as accurate as those with a profile.
  bool front_only_on_unread_profile = true;
  float min_profile_confidence = 0.5f;  // profile landmarks below this do not constrain the fit
  // Front FDP points that constrain the whole fit besides the 68: those measured in the photo
  // (the pupils, by their dark-blob search); the head top (11.4, from the front head mask)
  // always does. The FDP points derived from the 68 shape the global fit only
  // (FitView::global_only): in the whole fit they double-count the 68, and out of it the
  // cranium can end short of the head top, which then pulls it into a cone.
  std::vector<std::string> front_fit_fdp = {"fdp.3.5", "fdp.3.6"};
  FrontLandmarksOptions front;
  ProfileOptions profile;
  FitOptions fit = detectedLandmarkFitOptions();
  // Shape prior (fitting/model_fit.h, issue 18): kOff fits the template alone; kModelOnly
  // outputs the statistical model's fit (stage 1, with its residuals measured at its own
  // cameras); kModelThenRefine refines that by the non-rigid stage (ModelFitOptions::refine).
  // On varied photos (perspective, hair, other light) the refinement follows the detected
  // landmarks' and silhouettes' errors and loses (bench/RESULTS.md), so the model alone is the
  // default; a refit with a reviewer's corrected landmarks refines toward the placed points
  // alone (PriorRefineOptions::placed_only).
  enum class ShapePrior { kOff, kModelOnly, kModelThenRefine };
  ShapePrior shape_prior = ShapePrior::kModelOnly;
  ModelFitOptions model_fit = detectedProfileModelFitOptions();
  rig::RigOptions rig;
  // The texture stage; its atlas size is always `texture_size`.
  TextureBuilderOptions texture;
  HeadTopOptions head_top;
  QaOptions qa;

  Status check() const;
  int decodeDimension() const {
    return decode_dimension > 0 ? decode_dimension : texture_size * 3 / 4;
  }
  // A hash of every field of these options as JSON (services/options_json.h), after the fields
  // that do not change the output are normalised (`threads`; `decode_dimension` 0 and the
  // texture's atlas size, which follow other fields). The batch rebuilds a head when it changes.
  std::string fingerprint() const;
};

struct PipelineOutputs {
  std::filesystem::path glb;            // required
  std::filesystem::path report;         // optional JSON report
  std::filesystem::path thumbnail_dir;  // optional; front.png, 45.png, side.png
  // Optional progress: called with each stage's name as it starts (decode, front_landmarks,
  // profile_landmarks, front_mask, fit, texture, rig, glb, qa, then thumbnails when they are
  // written; the report's timings_ms uses the same names). Not an option: it changes no output.
  std::function<void(std::string_view stage)> on_stage;
};

struct BuildSummary {
  double quality = 0.0;  // overall QA score, 0..1
  double wall_ms = 0.0;
  size_t glb_bytes = 0;
  // Empty, or the unread profile photo's error when the head was built from the front photo
  // alone (PipelineOptions::front_only_fallback; the report's `fallback`).
  std::string profile_fallback;
};

class Pipeline {
 public:
  // Loads the template, the landmark models and the texture atlas once.
  // Errors: INVALID_ARGUMENT, ASSET_MISSING, ASSET_CORRUPT.
  static Expected<Pipeline> create(const PipelineOptions& options = {});
  Pipeline(Pipeline&&) noexcept;
  Pipeline& operator=(Pipeline&&) noexcept;
  ~Pipeline();

  // Every stage's error code comes through unchanged; the message names the stage and photo.
  // `corrections` (optional) replace detected landmarks by id before the fit: a reviewer's
  // refit (services/landmark_corrections.h).
  Expected<BuildSummary> build(const std::filesystem::path& front,
                               const std::filesystem::path& profile, const PipelineOutputs& outputs,
                               nlohmann::json* report = nullptr, Mesh* fitted_mesh = nullptr,
                               const LandmarkCorrections* corrections = nullptr);

  const PipelineOptions& options() const;

 private:
  Pipeline();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The batch's and the service's worker job: builds `job` with `pipeline` into `dir` (head.glb,
// report.json, and the thumbnails when the options ask for them), applying the job's landmark
// corrections file when it names one. `pipeline` must outlive the builder.
HeadBuilder pipelineHeadBuilder(Pipeline* pipeline);

}  // namespace ph
