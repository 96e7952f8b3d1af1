#pragma once
// What the fit's stages share: the matched landmarks, the views, the template's face frame and
// the 2D observations the solvers fit. Internal to photohead_fitting (fit.cpp's stages).

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/camera.h"
#include "core/error.h"
#include "core/types.h"
#include "fitting/fit.h"
#include "fitting/internal/global_params.h"
#include "fitting/silhouette.h"

namespace ph::fitting_internal {

inline const Mat3f kMirror = Vec3f(-1, 1, 1).asDiagonal();
// Guards against division by zero in scales and lengths (not tuning).
inline constexpr float kTinyLength = 1e-6f;
inline constexpr double kTinyCost = 1e-30;

Vec3f evalPoint(const SurfacePoint& sp, std::span<const Vec3f> pos);
int dominantVertex(const SurfacePoint& sp);
int findFeatureIndex(const FitTemplate& t, std::string_view id);
bool contains(const std::vector<std::string>& ids, std::string_view id);

// 2x3 Jacobian of the pixel projection at a world point.
Eigen::Matrix<float, 2, 3> projectionJacobian(const Camera& cam, const Vec3f& world);
// Pixels per model unit near the head, for normalising residuals of the two views.
float pixelsPerUnit(const Camera& cam);

// A 2D measurement of a model point: vertex (+ offset, or mirrored) seen in a view at a pixel.
struct Obs {
  int vertex = -1;
  Vec3f offset = Vec3f::Zero();  // model point = M * X[vertex] + offset, M = I or mirror
  bool mirrored = false;
  int view = kFront;
  Vec2f pixel = Vec2f::Zero();
  float weight = 1.0f;  // multiplies the residual in model units
  int landmark = -1;    // index into the feature matches, or -1 for contours
};

struct FeatureMatch {
  std::string id;
  int feature = -1;  // index into tmpl.features
  int view = kFront;
  Vec2f pixel;
  float confidence = 1.0f;   // the landmark's, times FitOptions::pinned_landmark_weight if pinned
  bool global_only = false;  // FitView::global_only
};

// The chin and eye-line heights of the template, for the contour regions and the face height.
struct FaceFrame {
  bool valid = false;
  int chin = -1;           // feature index
  int eyes[2] = {-1, -1};  // feature indices
  float chinY(std::span<const FeaturePoint> f, std::span<const Vec3f> pos) const;
  float eyeY(std::span<const FeaturePoint> f, std::span<const Vec3f> pos) const;
};
FaceFrame makeFaceFrame(const FitTemplate& t);

// The validated inputs of one fit (stage 0): everything later stages read but do not change,
// except contour_ok, which the non-rigid stage narrows to the vertices it solves.
struct FitContext {
  const FitTemplate& tmpl;
  const FitOptions& opt;
  std::span<const Vec3f> tmpl_pos;
  std::span<const Vec3i> tris;
  VertexFaces adjacency;
  // Per view, never null (FitView::contour or built from the mask; empty without a profile).
  std::shared_ptr<const ContourTarget> contour[2] = {std::make_shared<const ContourTarget>(),
                                                     std::make_shared<const ContourTarget>()};
  ViewSetup views[2];
  FaceFrame frame;
  std::vector<char> rigid;       // #V: FitTemplate::rigid
  std::vector<char> contour_ok;  // #V: may take a silhouette constraint at all
  std::vector<FeatureMatch> matches;
  bool has_profile = false;
};

// Checks the template and inputs, matches landmarks to features and sets up the views.
// Errors as fitHead's.
Expected<FitContext> setupFit(const FitTemplate& tmpl, const FitInputs& inputs,
                              const FitOptions& options);

// The face height (eye line to chin) of the mesh at `pos`, or FitOptions::face_height_fallback
// of its bounding box's height when the template has no face frame.
float faceHeight(const FitContext& ctx, std::span<const Vec3f> pos);

// Silhouette correspondences of the mesh at `pos` seen by `cam` in view `view` (weight 1).
std::vector<Obs> contourObservations(const FitContext& ctx, std::span<const Vec3f> pos,
                                     const Camera& cam, int view);
// Landmark observations with offsets taken on the mesh at `pos`; cams[2].
std::vector<Obs> landmarkObservations(const FitContext& ctx, std::span<const Vec3f> pos,
                                      const Camera* cams);
// Removes the landmarks FitOptions::nonrigid_only_features names (global fit only).
void dropGlobalExcluded(const FitContext& ctx, std::vector<Obs>* obs);

}  // namespace ph::fitting_internal
