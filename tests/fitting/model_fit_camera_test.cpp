// Stage 1's cameras on heads drawn from the shipped model, photographed by perspective (phone)
// cameras with exact landmarks and rendered silhouettes: a known focal length fits both views,
// an unknown one is estimated, and the pose priors hold on inconsistent input.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/landmarks.h"
#include "fitting/model_fit.h"
#include "head/shape_model.h"
#include "head/template_head.h"
#include "render/renderer.h"
#include "tests/fitting/model_fit_fixtures.h"

namespace ph {
namespace {

using model_fit_test::faceRms;
using model_fit_test::Fixture;
using model_fit_test::fixture;
using model_fit_test::randomIdentity;
using model_fit_test::shoot;

constexpr int kWidth = 900, kHeight = 1200;

struct Shot {
  float yaw_deg = 0;
  float pitch_deg = 0;
  float distance_m = 0;  // 0: orthographic
  float focal_35mm = 26;
};

Camera cameraFor(const Shot& s, const Vec3f& target) {
  if (s.distance_m <= 0)
    return Camera::orbitOrthographic(s.yaw_deg, s.pitch_deg, target, 3500.0f, kWidth, kHeight);
  return Camera::orbitPinhole(s.yaw_deg, s.pitch_deg, target, s.distance_m,
                              Camera::focalPixelsFrom35mm(s.focal_35mm, kWidth, kHeight), kWidth,
                              kHeight);
}

// The photos' intrinsics as the pipeline gives them: pinhole with the focal length when EXIF
// has it (known), else orthographic.
Camera intrinsics(const Camera& truth, bool known) {
  Camera c;
  c.width = truth.width, c.height = truth.height;
  c.cx = truth.width * 0.5f, c.cy = truth.height * 0.5f;
  if (known && truth.projection == Projection::kPinhole) {
    c.projection = Projection::kPinhole;
    c.fx = truth.fx, c.fy = truth.fy;
  }
  return c;
}

// Front and profile photos of `positions`: the template features each view shows (the profile:
// those not on the far side of the midline) and the rendered silhouettes.
FitInputs photos(const Fixture& f, const std::vector<Vec3f>& positions, const Shot& front,
                 const Shot& profile, bool focal_known, Camera truth[2]) {
  Mesh m = f.tmpl.mesh;
  m.setPositions(positions);
  FitInputs in;
  const Vec3f target = m.bounds().center();
  for (int view = 0; view < 2; ++view) {
    const Camera cam = cameraFor(view == 0 ? front : profile, target);
    truth[view] = cam;
    FitView& fv = view == 0 ? in.front : in.profile;
    fv.camera = intrinsics(cam, focal_known);
    shoot(f, m, cam, view == 1, fv);
  }
  return in;
}

float focal35(const Camera& c) {
  return c.fx * std::hypot(36.0f, 24.0f) / std::hypot(float(c.width), float(c.height));
}

struct Case {
  const char* name;
  Shot front, profile;
};

// Stage 1 on `in` with the focal estimate and without it (no expressions).
struct EstimatePair {
  Expected<ModelFitResult> estimated, orthographic;
};
EstimatePair fitBothWays(const Fixture& f, const FitInputs& in) {
  ModelFitOptions o = model_fit_test::exactPhotoOptions();
  o.fit_expressions = false;
  o.focal.enabled = true;
  ModelFitOptions fixed = o;
  fixed.focal.enabled = false;
  return {fitShapeModel(f.tmpl, f.model, in, o), fitShapeModel(f.tmpl, f.model, in, fixed)};
}

TEST(ModelFitCamera, KnownFocalLengthFitsBothViews) {
  const Fixture* f = fixture();
  ASSERT_NE(f, nullptr) << "template or shape model not installed";
  const Case cases[] = {
      {"phone 26 mm at 0.45 m, profile 75", {0, 0, 0.45f, 26}, {75, 0, 0.45f, 26}},
      {"30 mm at 0.8 m, profile 90", {0, 0, 0.8f, 30}, {90, 0, 0.8f, 30}},
      {"orthographic, profile 90", {0, 0, 0, 0}, {90, 0, 0, 0}}};
  for (const Case& c : cases) {
    const std::vector<Vec3f> truth = f->model.evaluate(randomIdentity(20, 3));
    Camera true_cams[2];
    const FitInputs in = photos(*f, truth, c.front, c.profile, true, true_cams);
    ModelFitOptions o = model_fit_test::exactPhotoOptions();
    o.fit_expressions = false;
    auto r = fitShapeModel(f->tmpl, f->model, in, o);
    ASSERT_TRUE(r.ok()) << r.error().toString();
    const double err = faceRms(*f, r->neutral, truth);
    std::printf("%s: landmark rms %.2f / %.2f px, face %.3f mm\n", c.name, r->landmark_rms_px[0],
                r->landmark_rms_px[1], err * 1000);
    // Exact data: the misfit is the model's 20 modes against the fit's prior, under 1 mm.
    EXPECT_LT(r->landmark_rms_px[0], 3.5f) << c.name;
    EXPECT_LT(r->landmark_rms_px[1], 3.5f) << c.name;
    EXPECT_LT(err, 0.001) << c.name;
  }
}

// A 26 mm-equivalent phone camera at 0.45 m (the close phone-style case of issue #19) and at
// 0.8 m, without EXIF: the focal length is estimated within 25%, and the head is closer to the
// truth than when the photos are taken as orthographic.
TEST(ModelFitCamera, UnknownFocalLengthIsRecovered) {
  const Fixture* f = fixture();
  ASSERT_NE(f, nullptr) << "template or shape model not installed";
  const Case cases[] = {{"26 mm at 0.45 m, profile 75", {0, 0, 0.45f, 26}, {75, 0, 0.45f, 26}},
                        {"35 mm at 0.8 m, profile 90", {0, 0, 0.8f, 35}, {90, 0, 0.8f, 35}}};
  for (const Case& c : cases) {
    const std::vector<Vec3f> truth = f->model.evaluate(randomIdentity(20, 4));
    Camera true_cams[2];
    const FitInputs in = photos(*f, truth, c.front, c.profile, false, true_cams);
    auto [r, ortho] = fitBothWays(*f, in);
    ASSERT_TRUE(r.ok() && ortho.ok());
    const double err = faceRms(*f, r->neutral, truth),
                 err_ortho = faceRms(*f, ortho->neutral, truth);
    std::printf("%s: focal %.1f / %.1f mm (true %.0f), face %.3f mm (orthographic %.3f)\n", c.name,
                r->estimated_focal_35mm[0], r->estimated_focal_35mm[1], c.front.focal_35mm,
                err * 1000, err_ortho * 1000);
    EXPECT_NEAR(r->estimated_focal_35mm[0], c.front.focal_35mm, 0.25f * c.front.focal_35mm)
        << c.name;
    EXPECT_NEAR(focal35(r->front_camera), c.front.focal_35mm, 0.25f * c.front.focal_35mm);
    // The camera distance follows: the fitted camera's distance to the head within 25%.
    const auto centre = [&](const std::vector<Vec3f>& p) {
      Mesh m = f->tmpl.mesh;
      m.setPositions(p);
      return m.bounds().center();
    };
    const float d_true = (true_cams[0].position() - centre(truth)).norm();
    const float d_fit = (r->front_camera.position() - centre(r->expressive)).norm();
    EXPECT_NEAR(d_fit, d_true, 0.25f * d_true) << c.name;
    EXPECT_LT(err, err_ortho) << c.name;
  }
}

// Orthographic photos (the far limit) without EXIF stay far: the estimate goes to long focal
// lengths and the head is no worse than when it is known to be orthographic.
TEST(ModelFitCamera, OrthographicPhotosStayFar) {
  const Fixture* f = fixture();
  ASSERT_NE(f, nullptr) << "template or shape model not installed";
  const std::vector<Vec3f> truth = f->model.evaluate(randomIdentity(20, 6));
  Camera true_cams[2];
  const FitInputs in = photos(*f, truth, {0, 0, 0, 0}, {90, 0, 0, 0}, false, true_cams);
  ModelFitOptions o = model_fit_test::exactPhotoOptions();
  o.fit_expressions = false;
  o.focal.enabled = true;
  ModelFitOptions fixed = o;
  fixed.focal.enabled = false;
  auto r = fitShapeModel(f->tmpl, f->model, in, o);
  auto ortho = fitShapeModel(f->tmpl, f->model, in, fixed);
  ASSERT_TRUE(r.ok() && ortho.ok());
  const double err = faceRms(*f, r->neutral, truth), err_ortho = faceRms(*f, ortho->neutral, truth);
  std::printf("orthographic: focal %.1f / %.1f mm, face %.3f mm (known orthographic %.3f)\n",
              r->estimated_focal_35mm[0], r->estimated_focal_35mm[1], err * 1000, err_ortho * 1000);
  EXPECT_GT(r->estimated_focal_35mm[0], 150.0f);
  EXPECT_LT(err, err_ortho * 1.1 + 0.0001);
}

// Adds Gaussian noise of sd_px pixels to every landmark (a detector's scatter).
void jitter(FitInputs& in, float sd_px, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> n(0, sd_px);
  for (FitView* fv : {&in.front, &in.profile})
    for (Landmark2D& l : fv->landmarks) l.position += Vec2f(n(rng), n(rng));
}

// The selection against orthographic (FocalEstimateOptions::select) on ground truth: photos
// that are orthographic, or nearly so (a long lens far away), with landmarks scattered as a
// detector's are, are taken as orthographic and fit as well as when that is known; a close
// phone photo (26 mm at 0.45 m) keeps its perspective by far, its focal length within 25%, and
// fits better than orthographic.
TEST(ModelFitCamera, SelectionAgainstOrthographic) {
  const Fixture* f = fixture();
  ASSERT_NE(f, nullptr) << "template or shape model not installed";
  struct SelectionCase {
    const char* name;
    Shot front, profile;
    bool perspective;  // what the selection should keep
  };
  const SelectionCase cases[] = {
      {"orthographic, profile 90", {0, 0, 0, 0}, {90, 0, 0, 0}, false},
      {"200 mm at 6 m, profile 80", {0, 0, 6.0f, 200}, {80, 0, 6.0f, 200}, false},
      {"26 mm at 0.45 m, profile 75", {0, 0, 0.45f, 26}, {75, 0, 0.45f, 26}, true}};
  int seed = 10;
  for (const SelectionCase& c : cases) {
    const std::vector<Vec3f> truth = f->model.evaluate(randomIdentity(20, uint64_t(seed)));
    Camera true_cams[2];
    FitInputs in = photos(*f, truth, c.front, c.profile, false, true_cams);
    jitter(in, 1.5f, uint64_t(seed++));
    auto [r, ortho] = fitBothWays(*f, in);
    ASSERT_TRUE(r.ok() && ortho.ok()) << c.name;
    const double err = faceRms(*f, r->neutral, truth),
                 err_ortho = faceRms(*f, ortho->neutral, truth);
    std::printf(
        "%s: evidence %.1f (penalty %.1f), focal %.1f mm, face %.3f mm (orthographic %.3f)\n",
        c.name, r->perspective_evidence, r->perspective_penalty, r->estimated_focal_35mm[0],
        err * 1000, err_ortho * 1000);
    EXPECT_GT(r->perspective_penalty, 0.0f) << c.name << ": the selection ran";
    if (c.perspective) {
      EXPECT_GT(r->perspective_evidence, 3 * r->perspective_penalty) << c.name;
      EXPECT_EQ(r->front_camera.projection, Projection::kPinhole) << c.name;
      EXPECT_NEAR(focal35(r->front_camera), c.front.focal_35mm, 0.25f * c.front.focal_35mm);
      EXPECT_LT(err, 0.8 * err_ortho) << c.name;
    } else {
      EXPECT_EQ(r->front_camera.projection, Projection::kOrthographic) << c.name;
      EXPECT_EQ(r->estimated_focal_35mm[0], FocalEstimateOptions{}.max_35mm) << c.name;
      // The fit then begins again as without the estimate: the same head.
      EXPECT_EQ(r->identity, ortho->identity) << c.name;
    }
  }
}

// FocalEstimateOptions::max_selected_35mm: an estimate longer than it is taken as
// orthographic even against strong evidence, and the fit then is the one without the estimate.
// Here the bound is set below the close phone photo's 26 mm to make its estimate "long".
TEST(ModelFitCamera, EstimatesBeyondTheLensBoundAreTakenAsOrthographic) {
  const Fixture* f = fixture();
  ASSERT_NE(f, nullptr) << "template or shape model not installed";
  const std::vector<Vec3f> truth = f->model.evaluate(randomIdentity(20, 12));
  Camera true_cams[2];
  FitInputs in = photos(*f, truth, {0, 0, 0.45f, 26}, {75, 0, 0.45f, 26}, false, true_cams);
  jitter(in, 1.5f, 12);
  ModelFitOptions o = model_fit_test::exactPhotoOptions();
  o.fit_expressions = false;
  o.focal.enabled = true;
  o.focal.max_selected_35mm = 20.0f;
  ModelFitOptions fixed = o;
  fixed.focal.enabled = false;
  auto r = fitShapeModel(f->tmpl, f->model, in, o);
  auto ortho = fitShapeModel(f->tmpl, f->model, in, fixed);
  ASSERT_TRUE(r.ok() && ortho.ok());
  EXPECT_GT(r->perspective_evidence, 3 * r->perspective_penalty) << "strong evidence";
  EXPECT_EQ(r->front_camera.projection, Projection::kOrthographic);
  EXPECT_EQ(r->identity, ortho->identity);
}

TEST(ModelFitCamera, SelectionOptionsAreChecked) {
  ModelFitOptions o;
  o.focal.selection_round = o.rounds;
  EXPECT_EQ(o.check().code(), ErrorCode::kInvalidArgument);
  o = {};
  o.focal.selection_steps = 0;
  EXPECT_EQ(o.check().code(), ErrorCode::kInvalidArgument);
  o = {};
  o.focal.selection_penalty = -1;
  EXPECT_EQ(o.check().code(), ErrorCode::kInvalidArgument);
  o = {};
  o.focal.max_selected_35mm = 0;
  EXPECT_EQ(o.check().code(), ErrorCode::kInvalidArgument);
}

// The profile camera's pose about the head, degrees: nod (the image's roll seen from the side).
float profileNodDeg(const Camera& c) {
  const Vec3f up = c.rotation * Vec3f::UnitY();
  return std::atan2(up.x(), -up.y()) * 180.0f / std::numbers::pi_v<float>;
}

// A profile whose landmarks came out turned 60 degrees in the image (a misread outline), without
// its silhouette: the camera prior keeps the profile's nod within its bound instead of
// following the landmarks, as issue #19's real pair did (pitched -70 degrees).
TEST(ModelFitCamera, PosePriorsHoldOnAnInconsistentProfile) {
  const Fixture* f = fixture();
  ASSERT_NE(f, nullptr) << "template or shape model not installed";
  const std::vector<Vec3f> truth = f->model.evaluate(randomIdentity(20, 8));
  Camera true_cams[2];
  FitInputs in = photos(*f, truth, {0, 0, 0, 0}, {90, 0, 0, 0}, true, true_cams);
  in.profile.mask = {};
  Vec2f centre = Vec2f::Zero();
  for (const Landmark2D& l : in.profile.landmarks) centre += l.position;
  centre /= float(in.profile.landmarks.size());
  const Eigen::Rotation2Df turn(60.0f * std::numbers::pi_v<float> / 180.0f);
  for (Landmark2D& l : in.profile.landmarks) l.position = centre + turn * (l.position - centre);
  ModelFitOptions o = model_fit_test::exactPhotoOptions();
  ModelFitOptions free = o;
  free.camera_prior.enabled = false;
  FitOptions init;
  auto r = fitShapeModel(f->tmpl, f->model, in, o, init);
  auto unbounded = fitShapeModel(f->tmpl, f->model, in, free, init);
  ASSERT_TRUE(r.ok() && unbounded.ok());
  const float nod = profileNodDeg(r->profile_camera),
              nod_free = profileNodDeg(unbounded->profile_camera);
  std::printf("profile nod %.1f deg with the prior, %.1f without\n", nod, nod_free);
  EXPECT_LE(std::abs(nod), o.camera_prior.profile_max_roll_deg + 5.0f);
  EXPECT_GT(std::abs(nod_free), std::abs(nod) + 10.0f) << "the prior did the work";
}

TEST(ModelFitCamera, ScaleBoundIsChecked) {
  ModelFitOptions o;
  o.camera_prior.max_scale_change = 0.9f;
  EXPECT_EQ(o.check().code(), ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace ph
