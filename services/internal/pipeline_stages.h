#pragma once
// Internal to photohead_services: the typed results of Pipeline::build's stages, in data-flow
// order (decode -> front landmarks -> profile landmarks -> front mask -> fit -> texture -> rig
// -> GLB -> QA), and the QA and report assembly that reads them.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/image.h"
#include "fitting/fit.h"
#include "fitting/model_fit.h"
#include "landmarks/front_eyes.h"
#include "landmarks/front_landmarks.h"
#include "landmarks/profile_landmarks.h"
#include "rig/face_rig.h"
#include "services/pipeline.h"
#include "texturing/texture_builder.h"

namespace ph::services_internal {

// The two photos, decoded at the resolution the texture needs.
struct DecodedPhotos {
  Image front, profile;
  ImageInfo front_info, profile_info;  // sizes of the files, before the decode scale
};

// Front landmarks after any reviewer's corrections, in decoded photo pixels.
struct FrontStage {
  FrontLandmarks landmarks;
  std::vector<std::string> fit_fdp;    // FDP ids that constrain the whole fit
  std::vector<std::string> corrected;  // ids a reviewer placed
  EyeState eyes;                       // closed eyes' lid points do not constrain the fit
};

// A view's silhouette trust (PipelineOptions::silhouette_trust), measured where its head mask
// is made: the background's spread next to the mask (nullopt: no mask) and the factor it puts
// on the view's silhouette noise (FitView::silhouette_sigma_scale).
struct SilhouetteTrust {
  std::optional<float> background_spread;
  float sigma_scale = 1.0f;
};

// Profile landmarks (photo pixels) and head mask, at photo size and at segmentation size.
struct ProfileStage {
  ProfileResult result;  // mask: photo size
  Raster<uint8_t> mask_small;
  float small_scale = 1.0f;  // segmentation copy / photo pixels
  std::vector<std::string> corrected;
  // Set when the profile stage failed and the head is built from the front photo alone
  // (PipelineOptions::front_only_fallback): the profile stage's error.
  std::string fallback_error;
  SilhouetteTrust trust;  // of mask_small
};

// The front photo's head mask; empty where the photo could not be segmented.
struct FrontMask {
  Raster<uint8_t> full, small;
  Raster<uint8_t> skin_small;  // the skin in `small` (frontSkinMask); empty: not labelled
  float small_scale = 1.0f;    // segmentation copy / photo pixels
  SilhouetteTrust trust;       // of `small`
};

// The GLB as written, and the mesh in it (the atlas UVs, the eyes' stock UVs).
struct GlbStage {
  Mesh mesh;
  std::vector<uint8_t> bytes;
};

struct QaResult {
  nlohmann::json qa;     // the report's "qa" object
  double quality = 0.0;  // overall score: from the predicted error (QaOptions)
};

struct PlausibilityCheck;  // services/internal/plausibility.h

// Everything the report is assembled from.
struct BuildRecord {
  const DecodedPhotos& photos;
  const FrontStage& front;
  const ProfileStage& profile;
  const FrontMask& front_mask;
  const FitResult& fit;
  const TextureResult& texture;
  const rig::FaceRig& rig;
  const GlbStage& glb;
  const ModelFitResult* stage1 = nullptr;  // the shape prior's fit; null when it did not run
  const PlausibilityCheck* plausibility = nullptr;  // of the head as written
};

// The top of the head (fdp.11.4) in the front photo from its head mask: the highest mask
// pixel over the middle of the face box. Both photos show it (the profile's fdp.11.4 comes from
// its silhouette too), so it ties the two photos' vertical scales together where the profile's
// lips and chin are unsure. Nothing when the head runs into the top edge or the mask ends
// implausibly close above the eyes. `face_*`, `eye_y`, `chin_y`: mask pixels.
std::optional<Landmark2D> frontHeadTop(const Raster<uint8_t>& mask, float face_x0, float face_x1,
                                       float eye_y, float chin_y, const HeadTopOptions& options);

// Why a failed profile stage (its error `profile_error`) gives way to a head from the front
// photo alone, given the face search's status on the profile photo and its tones; kNone: the
// error stands (PipelineOptions::front_only_fallback, greyscale_max_spread, blank_max_luma_sd,
// front_only_on_unread_profile).
enum class FrontOnlyReason { kNone, kTurnedFace, kGreyscale, kUnreadProfile };
FrontOnlyReason frontOnlyReason(ErrorCode profile_error, ErrorCode face_search,
                                const ImageTones& tones, const PipelineOptions& options);

// The camera of a copy of the photo resized by `scale` to width x height.
Camera scaledCamera(Camera c, float scale, int width, int height);

// QA figures and scores (docs/report.md); renders the fitted head for the silhouette IoU.
QaResult assessBuild(const BuildRecord& r, const QaOptions& options);

// The report's stage sections (photos, front, profile, corrected_landmarks, texture_cpu_ms,
// qa, fdp_model, fapu_reference_m, fit, output) into `report`.
void addBuildReport(const BuildRecord& r, const QaResult& qa, const std::string& glb_path,
                    nlohmann::json* report);

}  // namespace ph::services_internal
