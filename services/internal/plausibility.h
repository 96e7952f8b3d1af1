#pragma once
// Internal to photohead_services: plausibility checks of a fitted head (docs/report.md
// `qa.plausibility`): self-intersections of the skin, eyeballs out of their sockets, a mouth
// open at rest, a cranium outside human proportions. Each failed check gives a reason.

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "fitting/fit.h"
#include "fitting/model_fit.h"
#include "head/template_head.h"
#include "services/pipeline.h"

namespace ph::services_internal {

// What the checks measure on any mesh of the template's topology, and the reference head's
// own figures (the relative checks compare against them).
struct HeadLayout {
  // Skin faces off the lids, lips, nose and ears: the shape model's mean person already has
  // ~1370 crossing skin faces there (folded lids and nostrils from the transfer onto the
  // template's topology), and a fitted person ~100-180 more, so there a crossing tells nothing.
  std::vector<int> skin_faces;
  std::vector<char> ear;             // #V: 1 on the ears (left out of the cranium's breadth)
  std::vector<int> eye[2], lids[2];  // [0] the subject's left (+x), [1] right
  SurfacePoint lip_inner[2];         // iBUG 62 (upper), 66 (lower)
  SurfacePoint mouth_corner[2];      // iBUG 48, 54
  SurfacePoint menton;               // iBUG 8
  // Skin vertices within face_radius of the reference's nose tip (iBUG 30), with the reference's
  // positions and normals there: how far a fitted face departs from the reference's.
  std::vector<int> face;
  std::vector<Vec3f> face_ref, face_normal;
  Vec3f eye_offset_ref[2] = {Vec3f::Zero(), Vec3f::Zero()};  // eyeball centre - lid centre
  float mouth_gap_ref = 0.0f;                                // inner lip gap / mouth width
  int intersecting_faces_ref = 0;
};
// The reference is the shape model's mean person when `model` is given (the heads the prior
// fits: its lids sit ~11 mm from the template's around the eyeball), else the template.
HeadLayout headLayout(const TemplateHead& head, const ShapeModel* model = nullptr);

struct PlausibilityCheck {
  bool ok = true;
  std::vector<std::string> reasons;  // one per failed check
  nlohmann::json figures;            // what was measured (mm, ratios, counts)
  // Set when the fitted head failed and a conservative shape replaced it: which one
  // ("stage1_neutral", "model_mean", "global_fit"), and the fitted head's check.
  std::string fallback;
  std::vector<std::string> fitted_reasons;
  nlohmann::json fitted_figures;
};

PlausibilityCheck checkPlausibility(const Mesh& mesh, const HeadLayout& layout,
                                    const PlausibilityOptions& options);

// Fits the conservative head from the photos: the shape model's mean person in a global pose
// and proportions of its own, with its own cameras and residuals.
using ConservativeFit = std::function<Expected<FitResult>()>;

// Checks fit->mesh; when it fails, *fit becomes the first conservative head that passes: the
// stage-1 neutral (when a refinement changed it; the mesh alone), the mean person from
// `conservative` (when given; the whole fit), the global fit (when it differs; the mesh
// alone). Errors: IMPLAUSIBLE_HEAD (none passes, or no fallback).
Expected<PlausibilityCheck> keepPlausible(FitResult* fit, const ModelFitResult* stage1,
                                          const ConservativeFit& conservative,
                                          const HeadLayout& layout,
                                          const PlausibilityOptions& options);

// Skin faces that cross another skin face (neighbours sharing a vertex are not tested).
int countIntersectingFaces(const Mesh& mesh, const std::vector<int>& faces);

}  // namespace ph::services_internal
