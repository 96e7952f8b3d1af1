#pragma once
// Two photos in, a rigged, textured, validated GLB out: decode -> front landmarks -> profile
// landmarks -> fit -> texture -> rig -> GLB, with a QA report (docs/report.md) and thumbnails.

#include <filesystem>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "fitting/fit.h"
#include "fitting/model_fit.h"
#include "landmarks/front_landmarks.h"
#include "landmarks/profile_landmarks.h"
#include "rig/face_rig.h"
#include "services/landmark_corrections.h"
#include "texturing/texture_builder.h"

namespace ph {

// The fitter's settings for detected landmarks, which are noisier and sparser than the fitting
// bench's exact ones (30 ICT heads end to end, median mm within 100 / 60 mm of the nose tip):
// - a weaker observation penalty in the soft stage: soft_weight 10 -> 1: 1.432 -> 1.390,
//   1.365 -> 1.358;
// - a pull of the soft stage towards the ARAP result, which keeps a correction near the point
//   that asked for it: a profile eye corner set deeper than the template's no longer sinks the
//   whole cheek (about 3 mm too deep below the eye before). Regularisation 1e-6 -> 1e-2:
//   1.362 -> 1.273, 1.322 -> 1.266, p95 fitted-to-true 4.16 -> 3.50 (5e-3: 1.271; 20 heads:
//   1e-3 1.173, 5e-3 1.163, 1e-2 1.167, 3e-2 1.179, 1e-1 1.194). With the bench's exact
//   landmarks it costs a little (0.883 -> 0.912), so it is not the fitter's default.
inline FitOptions detectedLandmarkFitOptions() {
  FitOptions o;
  o.soft_weight = 1.0f;
  o.soft.regularization = 1e-2;
  return o;
}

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
  float min_profile_confidence = 0.5f;  // profile landmarks below this do not constrain the fit
  // Front FDP points that constrain the whole fit besides the 68: those measured in the photo
  // (the pupils, by their dark-blob search); the head top (11.4, from the front head mask)
  // always does. The FDP points derived from the 68 shape the global fit only
  // (FitView::global_only). 30 ICT heads end to end, derived points in the whole fit instead:
  // p95 4.39 against 4.14 mm (medians 1.390 / 1.392); out of the fit altogether, the cranium
  // can end short of the head top and the head-top point pulls it into a cone.
  std::vector<std::string> front_fit_fdp = {"fdp.3.5", "fdp.3.6"};
  FrontLandmarksOptions front;
  ProfileOptions profile;
  FitOptions fit = detectedLandmarkFitOptions();
  // Shape prior (fitting/model_fit.h, issue 18): kOff fits the template alone; kModelOnly
  // outputs the statistical model's fit (stage 1; its FitResult carries no per-landmark
  // residuals, so QA scores it low); kModelThenRefine refines that by fitHead, which keeps the
  // model's shape between the landmarks where the template's own shape does not know the face
  // (better on people beyond the model's modes too; costs a model fit more per head).
  enum class ShapePrior { kOff, kModelOnly, kModelThenRefine };
  ShapePrior shape_prior = ShapePrior::kModelThenRefine;
  ModelFitOptions model_fit;
  rig::RigOptions rig;

  Status check() const;
  int decodeDimension() const {
    return decode_dimension > 0 ? decode_dimension : texture_size * 3 / 4;
  }
  // Identifies everything that changes the output; the batch rebuilds a head when it changes.
  std::string fingerprint() const;
};

struct PipelineOutputs {
  std::filesystem::path glb;            // required
  std::filesystem::path report;         // optional JSON report
  std::filesystem::path thumbnail_dir;  // optional; front.png, 45.png, side.png
};

struct BuildSummary {
  double quality = 0.0;  // overall QA score, 0..1
  double wall_ms = 0.0;
  size_t glb_bytes = 0;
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

}  // namespace ph
