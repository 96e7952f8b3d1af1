// Stage 1 of the shape-prior fit on heads drawn from the shipped model itself: exact projected
// landmarks and rendered silhouettes, with known identity and expression coefficients.
#include "fitting/model_fit.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <random>

#include "core/landmarks.h"
#include "fitting/occluding_contour.h"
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

// Front (yaw 0) and profile (yaw 90, the person's left) orthographic photos of `positions`:
// every template feature the view shows (the profile: those not on the far side) and the
// rendered silhouette.
FitInputs photos(const Fixture& f, const std::vector<Vec3f>& positions) {
  Mesh m = f.tmpl.mesh;
  m.setPositions(positions);
  FitInputs in;
  const Eigen::AlignedBox3f box = m.bounds();
  for (int view = 0; view < 2; ++view) {
    const Camera cam =
        Camera::orbitOrthographic(view == 0 ? 0.0f : 90.0f, 0, box.center(), 2000.0f, 600, 700);
    FitView& fv = view == 0 ? in.front : in.profile;
    fv.camera = cam;
    shoot(f, m, cam, view == 1, fv);
  }
  return in;
}

// How far (face RMS, metres) the fit of `in` with `o` lands from `ref`'s neutral; infinite when
// the fit fails.
double movedFrom(const Fixture& f, const ModelFitResult& ref, const FitInputs& in,
                 const ModelFitOptions& o) {
  auto r = fitShapeModel(f.tmpl, f.model, in, o);
  return r ? faceRms(f, r->neutral, ref.neutral) : std::numeric_limits<double>::infinity();
}

TEST(ModelFit, OptionsAreChecked) {
  ModelFitOptions o;
  EXPECT_TRUE(o.check().ok());
  o.rounds = 0;
  EXPECT_FALSE(o.check().ok());
  o = {};
  o.huber = 0;
  EXPECT_FALSE(o.check().ok());
  o = {};
  o.landmark_sigma = -1;
  EXPECT_FALSE(o.check().ok());
  // The camera-step and silhouette tuning fields: each out-of-range value alone is rejected.
  const auto rejects = [](void (*set)(ModelFitOptions&)) {
    ModelFitOptions bad;
    set(bad);
    return !bad.check().ok();
  };
  EXPECT_TRUE(rejects([](ModelFitOptions& b) { b.profile_contour_below_chin = -0.1f; }));
  EXPECT_TRUE(rejects([](ModelFitOptions& b) { b.contour_max_facing = 0; }));
  EXPECT_TRUE(rejects([](ModelFitOptions& b) { b.contour_max_facing = 1.5f; }));
  EXPECT_TRUE(rejects([](ModelFitOptions& b) { b.contour_normal_offset = 0; }));
  EXPECT_TRUE(rejects([](ModelFitOptions& b) { b.camera_steps = -1; }));
  EXPECT_TRUE(rejects([](ModelFitOptions& b) { b.camera_min_observations = 0; }));
  EXPECT_TRUE(rejects([](ModelFitOptions& b) { b.camera_jacobian_step = 0; }));
  EXPECT_TRUE(rejects([](ModelFitOptions& b) { b.camera_translation_step_scale = 0; }));
  EXPECT_TRUE(rejects([](ModelFitOptions& b) { b.camera_damping = 0; }));
  EXPECT_TRUE(rejects([](ModelFitOptions& b) {
    b.front_anchor_offset_m = {{"ibug.30", Vec2f(0, 0.2f)}};
  }));
  EXPECT_TRUE(rejects([](ModelFitOptions& b) { b.profile_sigma_scale = 0; }));
  EXPECT_TRUE(rejects([](ModelFitOptions& b) { b.unconfirmed_profile_sigma_scale = 0.5f; }));
  EXPECT_TRUE(rejects([](ModelFitOptions& b) { b.outline_search_radius = 0; }));
  EXPECT_TRUE(rejects([](ModelFitOptions& b) { b.outline_anchor_sigma_scale = 0.5f; }));
  EXPECT_TRUE(rejects([](ModelFitOptions& b) { b.refine.icp_rounds = 21; }));
  EXPECT_TRUE(rejects([](ModelFitOptions& b) { b.refine.soft_rounds = -1; }));
  EXPECT_TRUE(rejects([](ModelFitOptions& b) { b.refine.symmetry_weight = 1.5f; }));
  EXPECT_TRUE(rejects([](ModelFitOptions& b) { b.refine.landmark_slide_weight = -1; }));
}

// A profile read with every outline point one feature too high (the nose tip found at the brow,
// as on bearded realistic renders whose eye the read did not find) bends the head when it is
// trusted; unconfirmed, its noise is scaled up and the front photo and the prior decide. A read
// whose eye was found keeps its weight whatever the unconfirmed scale.
TEST(ModelFit, UnconfirmedProfileReadIsDiscounted) {
  const Fixture* f = fixture();
  ASSERT_NE(f, nullptr) << "template or shape model not installed";
  const std::vector<Vec3f> truth = f->model.evaluate(randomIdentity(20, 5));
  FitInputs misread = photos(*f, truth);
  const float px_per_m = misread.profile.camera.fy;  // orthographic: pixels per metre
  for (Landmark2D& l : misread.profile.landmarks)    // the skull's outline points stay right
    if (l.id.rfind("fdp.11.", 0) != 0 && l.id.rfind("profile.neck", 0) != 0)
      l.position.y() -= 0.03f * px_per_m;
  misread.profile.yaw_confidence = 0;
  ModelFitOptions trusted;
  trusted.fit_expressions = false;
  ModelFitOptions discounted = trusted;
  discounted.unconfirmed_profile_sigma_scale = 100;
  auto bent = fitShapeModel(f->tmpl, f->model, misread, trusted);
  auto kept = fitShapeModel(f->tmpl, f->model, misread, discounted);
  ASSERT_TRUE(bent.ok() && kept.ok());
  const double e_bent = faceRms(*f, bent->neutral, truth),
               e_kept = faceRms(*f, kept->neutral, truth);
  EXPECT_LT(e_kept, 0.8 * e_bent) << e_kept * 1000 << " mm against " << e_bent * 1000;

  FitInputs confirmed = misread;
  confirmed.profile.yaw_confidence = 0.8f;
  auto a = fitShapeModel(f->tmpl, f->model, confirmed, trusted);
  auto b = fitShapeModel(f->tmpl, f->model, confirmed, discounted);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->identity, b->identity);
}

// A front mask that took in the background beside one cheek (a wall the colour of the skin)
// widens the face when trusted; with the view's silhouette noise scaled up
// (FitView::silhouette_sigma_scale) the landmarks and the prior decide. A scale of 1 is the
// unscaled fit, to the bit, and a scale that is not > 0 is refused.
TEST(ModelFit, ADistrustedSilhouetteBendsTheHeadLess) {
  const Fixture* f = fixture();
  ASSERT_NE(f, nullptr) << "template or shape model not installed";
  const std::vector<Vec3f> truth = f->model.evaluate(randomIdentity(20, 7));
  const FitInputs exact = photos(*f, truth);
  FitInputs merged = exact;
  Raster<uint8_t>& m = merged.front.mask;
  const float px_per_m = exact.front.camera.fy;  // orthographic: pixels per metre
  const int grow = int(0.008f * px_per_m);       // 8 mm of background beside the left cheek
  Raster<uint8_t> grown = m;
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width / 2; ++x)
      for (int d = 1; d <= grow && x + d < m.width; ++d)
        if (m.at(x + d, y) >= 128) grown.at(x, y) = 255;
  m = grown;
  ModelFitOptions o;
  o.fit_expressions = false;
  auto bent = fitShapeModel(f->tmpl, f->model, merged, o);
  FitInputs distrusted = merged;
  distrusted.front.silhouette_sigma_scale = 4;
  auto kept = fitShapeModel(f->tmpl, f->model, distrusted, o);
  auto clean = fitShapeModel(f->tmpl, f->model, exact, o);
  ASSERT_TRUE(bent.ok() && kept.ok() && clean.ok());
  // What the merged background costs over the exact mask's fit.
  const double e_clean = faceRms(*f, clean->neutral, truth);
  const double e_bent = faceRms(*f, bent->neutral, truth) - e_clean,
               e_kept = faceRms(*f, kept->neutral, truth) - e_clean;
  EXPECT_GT(e_bent, 0.0001) << "the merged background did not bend the head";
  EXPECT_LT(e_kept, 0.5 * e_bent) << e_kept * 1000 << " mm against " << e_bent * 1000
                                  << " over the exact mask's " << e_clean * 1000;

  FitInputs unit = merged;
  unit.front.silhouette_sigma_scale = 1;
  auto same = fitShapeModel(f->tmpl, f->model, unit, o);
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->identity, bent->identity);
  FitInputs bad = merged;
  bad.front.silhouette_sigma_scale = 0;
  auto refused = fitShapeModel(f->tmpl, f->model, bad, o);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
}

// The front anchor offset is the detector's convention: photos whose landmarks sit that far
// from the exact anchors fit to the head that exact photos give without the offset, and the
// same photos without the offset bend the head.
TEST(ModelFit, FrontAnchorOffsetAbsorbsTheDetectorsConvention) {
  const Fixture* f = fixture();
  ASSERT_NE(f, nullptr) << "template or shape model not installed";
  const std::vector<Vec3f> truth = f->model.evaluate(randomIdentity(20, 3));
  const FitInputs exact = photos(*f, truth);
  ModelFitOptions with_drop;
  // Fixed jaw points: the sliding ones' nearest-contour matches can differ by a vertex between
  // the two fits, which is not what this test measures.
  with_drop.slide_outline_features = false;
  ModelFitOptions no_drop = with_drop;
  no_drop.front_anchor_offset_m.clear();
  ASSERT_FALSE(with_drop.front_anchor_offset_m.empty());
  FitInputs shifted = exact;
  // Orthographic: a model-frame offset moves every projection by the same pixels.
  const Camera& cam = exact.front.camera;
  const auto pixels = [&](const Vec2f& d) {
    const Vec3f p = cam.project(Vec3f(d.x(), d.y(), 0)) - cam.project(Vec3f::Zero());
    return Vec2f(p.head<2>());
  };
  int moved = 0;
  for (Landmark2D& l : shifted.front.landmarks)
    for (const auto& [id, d] : with_drop.front_anchor_offset_m)
      if (l.id == id) l.position += pixels(d), ++moved;
  ASSERT_EQ(moved, int(with_drop.front_anchor_offset_m.size()));
  auto ref = fitShapeModel(f->tmpl, f->model, exact, no_drop);
  ASSERT_TRUE(ref.ok()) << ref.error().toString();
  const double d_absorbed = movedFrom(*f, *ref, shifted, with_drop);
  const double d_bent = movedFrom(*f, *ref, shifted, no_drop);
  EXPECT_LT(d_absorbed, 0.0001) << d_absorbed * 1000 << " mm";
  // Not zero: fitHead's global fit, which places the cameras first, has no drop.
  EXPECT_LT(d_absorbed, 0.5 * d_bent) << d_absorbed * 1000 << " mm against " << d_bent * 1000;
}

// Where along a lid, brow or lip line the net puts the points between its ends is its own
// convention: those points moved 3 mm along their contour (toward one end, as the landmark net
// squeezes the lips' points toward the mouth's middle) fit as the exact ones do when they count
// only across the contour, and bend the face when both components count. Moved 1.5 mm across
// instead, they still move the fit.
TEST(ModelFit, ContourLandmarksCountOnlyAcrossTheirContour) {
  const Fixture* f = fixture();
  ASSERT_NE(f, nullptr) << "template or shape model not installed";
  const std::vector<Vec3f> truth = f->model.evaluate(randomIdentity(20, 4));
  const FitInputs exact = photos(*f, truth);
  ModelFitOptions across = model_fit_test::exactPhotoOptions();
  across.fit_expressions = false;
  across.landmark_sigma = 0.001f;  // exact data: the photos, not the prior, shape the head
  across.contour_sigma = 0.001f;
  across.slide_outline_features = false;  // as in FrontAnchorOffsetAbsorbsTheDetectorsConvention
  across.slide_contour_features = true;
  ModelFitOptions both = across;
  both.slide_contour_features = false;
  const auto at = [](const FitInputs& in, int i) {
    for (const Landmark2D& l : in.front.landmarks)
      if (l.id == "ibug." + std::to_string(i)) return l.position;
    return Vec2f(Vec2f::Constant(std::numeric_limits<float>::quiet_NaN()));
  };
  // Between-the-ends points with the neighbours that give their contour's direction.
  const int points[][3] = {{19, 18, 20}, {24, 23, 25}, {37, 36, 38}, {44, 43, 45}, {49, 48, 50},
                           {50, 49, 51}, {52, 51, 53}, {53, 52, 54}, {56, 55, 57}, {58, 57, 59},
                           {61, 60, 62}, {63, 62, 64}, {65, 64, 66}, {67, 66, 60}};
  const float step = 0.003f * exact.front.camera.fy;  // orthographic: pixels per metre
  FitInputs along = exact, off = exact;
  for (const auto& p : points) {
    const Vec2f t = (at(exact, p[2]) - at(exact, p[1])).normalized();
    ASSERT_TRUE(t.allFinite()) << "ibug." << p[0];
    const Vec2f n(-t.y(), t.x());
    for (FitInputs* in : {&along, &off})
      for (Landmark2D& l : in->front.landmarks)
        if (l.id == "ibug." + std::to_string(p[0]))
          l.position += in == &along ? Vec2f(step * t) : Vec2f(0.5f * step * n);
  }
  auto ref = fitShapeModel(f->tmpl, f->model, exact, across);
  ASSERT_TRUE(ref.ok()) << ref.error().toString();
  auto ref_both = fitShapeModel(f->tmpl, f->model, exact, both);
  ASSERT_TRUE(ref_both.ok()) << ref_both.error().toString();
  const double slid = movedFrom(*f, *ref, along, across);
  const double bent = movedFrom(*f, *ref_both, along, both);
  std::printf(
      "face RMS from the exact fit: moved along %.3f mm (both components %.3f), across "
      "%.3f (%.3f)\n",
      slid * 1000, bent * 1000, movedFrom(*f, *ref, off, across) * 1000,
      movedFrom(*f, *ref_both, off, both) * 1000);
  EXPECT_LT(slid, 0.3 * bent) << slid * 1000 << " mm against " << bent * 1000;
  const double off_across = movedFrom(*f, *ref, off, across);
  const double off_both = movedFrom(*f, *ref_both, off, both);
  EXPECT_GT(off_across, 0.5 * off_both) << off_across * 1000 << " mm against " << off_both * 1000;
  EXPECT_GT(off_across, 2 * slid) << off_across * 1000 << " mm against " << slid * 1000;
}

// The landmark net marks the face's edge, wherever along it: front outline points moved along
// the true head's outline (the cheeks': a frontal view sees no occluding contour at the chin)
// fit as the exact ones do when they slide, while fixed anchors follow them and bend the face.
TEST(ModelFit, OutlineLandmarksSlideAlongTheJaw) {
  const Fixture* f = fixture();
  ASSERT_NE(f, nullptr) << "template or shape model not installed";
  const std::vector<Vec3f> truth = f->model.evaluate(randomIdentity(20, 9));
  const FitInputs exact = photos(*f, truth);
  Mesh m = f->tmpl.mesh;
  m.setPositions(truth);
  const Camera& cam = exact.front.camera;
  const auto contour = fitting_internal::occludingContour(
      m.positions(), m.vertexNormals(), fitting_internal::meshEdges(m.triangles()), cam);
  // The outline points on the true head's contour, where it passes nearest the anchors (on
  // `edge`), and 8 mm further down it (on `moved`).
  FitInputs edge = exact, moved = exact;
  const float px_per_m = cam.fy;  // orthographic: pixels per metre
  int n = 0;
  for (size_t k = 0; k < exact.front.landmarks.size(); ++k) {
    const Landmark2D& l = exact.front.landmarks[k];
    const int i = l.id.rfind("ibug.", 0) == 0 ? std::stoi(l.id.substr(5)) : -1;
    if (i < 0 || (i > 3 && i < 13) || i > 16) continue;  // the cheeks' outline, not the chin's
    const Vec3f anchor = f->head.findFeature(l.id)->point.position(m);
    const auto* at = fitting_internal::nearestContourPoint(contour, anchor, 0.03f, l.position);
    const auto* down = fitting_internal::nearestContourPoint(
        contour, anchor, 0.03f, l.position + Vec2f(0, 0.008f * px_per_m));
    ASSERT_TRUE(at && down) << l.id;
    edge.front.landmarks[k].position = at->pixel;
    moved.front.landmarks[k].position = down->pixel;
    ++n;
  }
  ASSERT_EQ(n, 8);
  ModelFitOptions sliding = model_fit_test::exactPhotoOptions();
  sliding.fit_expressions = false;
  sliding.landmark_sigma = 0.001f;  // exact data: the photos, not the prior, shape the head
  sliding.contour_sigma = 0.001f;
  // The inner features' both components: with only their across-contour residuals the jaw's
  // points weigh more against them, which is not what this test measures.
  sliding.slide_contour_features = false;
  ModelFitOptions fixed = sliding;
  fixed.slide_outline_features = false;
  auto ref = fitShapeModel(f->tmpl, f->model, edge, sliding);
  auto slid = fitShapeModel(f->tmpl, f->model, moved, sliding);
  auto bent = fitShapeModel(f->tmpl, f->model, moved, fixed);
  ASSERT_TRUE(ref.ok() && slid.ok() && bent.ok());
  const double e_ref = faceRms(*f, ref->neutral, truth), e_slid = faceRms(*f, slid->neutral, truth),
               e_bent = faceRms(*f, bent->neutral, truth);
  const double d_slid = faceRms(*f, slid->neutral, ref->neutral),
               d_bent = faceRms(*f, bent->neutral, ref->neutral);
  std::printf(
      "face RMS: on the edge %.3f mm, moved and sliding %.3f (%.3f from the edge's fit), moved "
      "and fixed %.3f (%.3f)\n",
      e_ref * 1000, e_slid * 1000, d_slid * 1000, e_bent * 1000, d_bent * 1000);
  EXPECT_LT(e_slid, e_bent);
  EXPECT_LT(d_slid, 0.5 * d_bent);
}

TEST(ModelFit, RecoversKnownCoefficientsFromExactLandmarks) {
  const Fixture* f = fixture();
  ASSERT_NE(f, nullptr) << "template or shape model not installed";
  const std::vector<float> truth_w = randomIdentity(8, 11);
  const std::vector<Vec3f> truth = f->model.evaluate(truth_w);
  ModelFitOptions o = model_fit_test::exactPhotoOptions();
  o.identity_modes = 8;
  o.fit_expressions = false;
  o.landmark_sigma = 0.0003f;  // exact data: the prior barely matters
  o.contour_sigma = 0.0005f;
  o.rounds = 8;
  auto r = fitShapeModel(f->tmpl, f->model, photos(*f, truth), o);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  // Mode 0 is mostly the head's size, which orthographic photos leave to the prior.
  for (int k = 1; k < 8; ++k) EXPECT_NEAR(r->identity[size_t(k)], truth_w[size_t(k)], 0.25) << k;
  const double before = faceRms(*f, f->model.neutral, truth);
  const double after = faceRms(*f, r->neutral, truth);
  EXPECT_LT(after, 0.0005) << "RMS " << after * 1000 << " mm (unfitted " << before * 1000 << ")";
  EXPECT_LT(after, 0.2 * before);
  EXPECT_LT(r->landmark_rms_px[0], 1.0f);
}

TEST(ModelFit, OneGrossOutlierDoesNotBendTheHead) {
  const Fixture* f = fixture();
  ASSERT_NE(f, nullptr) << "template or shape model not installed";
  const std::vector<Vec3f> truth = f->model.evaluate(randomIdentity(20, 5));
  FitInputs clean = photos(*f, truth);
  FitInputs bad = clean;
  float face_px = 0;  // eye corner to eye corner
  Landmark2D* nose = nullptr;
  for (Landmark2D& l : bad.front.landmarks) {
    if (l.id == "ibug.33") nose = &l;
    if (l.id == "ibug.36") face_px -= l.position.x();
    if (l.id == "ibug.45") face_px += l.position.x();
  }
  ASSERT_NE(nose, nullptr);
  // A gross detector failure: the nose tip's point 0.7 eye-corner distances off (~6 cm).
  nose->position += Vec2f(0.4f, 0.6f) * std::abs(face_px);
  ModelFitOptions robust = model_fit_test::exactPhotoOptions();
  ModelFitOptions plain = robust;
  plain.huber = 1e6f;  // effectively least squares
  auto ref = fitShapeModel(f->tmpl, f->model, clean, robust);
  ASSERT_TRUE(ref.ok()) << ref.error().toString();
  const double moved_robust = movedFrom(*f, *ref, bad, robust);
  const double moved_plain = movedFrom(*f, *ref, bad, plain);
  EXPECT_LT(moved_robust, 0.4 * moved_plain)
      << moved_robust * 1000 << " mm against " << moved_plain * 1000 << " mm";
  EXPECT_LT(moved_robust, 0.0003) << moved_robust * 1000 << " mm";
}

TEST(ModelFit, SmileAndOpenJawStillGiveAClosedNeutralMouth) {
  const Fixture* f = fixture();
  ASSERT_NE(f, nullptr) << "template or shape model not installed";
  const int jaw = f->model.expressionIndex("jawOpen");
  const int smile_l = f->model.expressionIndex("mouthSmile_L");
  const int smile_r = f->model.expressionIndex("mouthSmile_R");
  ASSERT_GE(jaw, 0);
  ASSERT_GE(smile_l, 0);
  std::vector<float> e(size_t(f->model.numExpressions()), 0.0f);
  e[size_t(jaw)] = 0.4f;
  e[size_t(smile_l)] = e[size_t(smile_r)] = 0.7f;
  const std::vector<float> w = randomIdentity(20, 9);
  const std::vector<Vec3f> neutral_truth = f->model.evaluate(w);
  const std::vector<Vec3f> photo_truth = f->model.evaluate(w, e);
  auto r = fitShapeModel(f->tmpl, f->model, photos(*f, photo_truth),
                         model_fit_test::exactPhotoOptions());
  ASSERT_TRUE(r.ok()) << r.error().toString();
  EXPECT_GT(r->expression[size_t(jaw)], 0.2f);
  EXPECT_GT(r->expression[size_t(smile_l)], 0.35f);
  // Mouth opening: inner upper lip (ibug.62) to inner lower lip (ibug.66).
  Mesh m = f->tmpl.mesh;
  const auto gap = [&](const std::vector<Vec3f>& p) {
    m.setPositions(p);
    return (f->head.findFeature("ibug.62")->point.position(m) -
            f->head.findFeature("ibug.66")->point.position(m))
        .norm();
  };
  EXPECT_GT(gap(photo_truth), gap(neutral_truth) + 0.004f) << "the photo's mouth is open";
  EXPECT_NEAR(gap(r->neutral), gap(neutral_truth), 0.0015f);
  const double err = faceRms(*f, r->neutral, neutral_truth);
  const double ignore_expression = [&] {
    ModelFitOptions o = model_fit_test::exactPhotoOptions();
    o.fit_expressions = false;
    auto n = fitShapeModel(f->tmpl, f->model, photos(*f, photo_truth), o);
    return n ? faceRms(*f, n->neutral, neutral_truth) : 1.0;
  }();
  EXPECT_LT(err, 0.0015) << err * 1000 << " mm";
  EXPECT_LT(err, ignore_expression) << "explaining the expression beats ignoring it";
}

// A reviewer's refit refines stage 1 toward their points (fitHeadWithPrior with refine), and
// those points show the photo's expression: the refinement starts from the expressive stage-1
// shape at stage 1's cameras and takes the expression back out, so the neutral head's mouth
// still closes, though the refinement follows the placed lips too. Refining the neutral toward
// the smiling points instead opened it by 12 mm.
TEST(ModelFit, RefinedFitOfASmileKeepsTheNeutralMouthClosed) {
  const Fixture* f = fixture();
  ASSERT_NE(f, nullptr) << "template or shape model not installed";
  std::vector<float> e(size_t(f->model.numExpressions()), 0.0f);
  const int jaw = f->model.expressionIndex("jawOpen");
  const int smile_l = f->model.expressionIndex("mouthSmile_L");
  const int smile_r = f->model.expressionIndex("mouthSmile_R");
  ASSERT_GE(jaw, 0);
  ASSERT_GE(smile_l, 0);
  e[size_t(jaw)] = 0.4f;
  e[size_t(smile_l)] = e[size_t(smile_r)] = 0.7f;
  const std::vector<float> w = randomIdentity(20, 9);
  const std::vector<Vec3f> neutral_truth = f->model.evaluate(w);
  FitInputs in = photos(*f, f->model.evaluate(w, e));
  for (const Landmark2D& l : in.front.landmarks) in.front.pinned.push_back(l.id);
  Mesh m = f->tmpl.mesh;
  const auto gap = [&](std::span<const Vec3f> p) {
    m.setPositions(p);
    return (f->head.findFeature("ibug.62")->point.position(m) -
            f->head.findFeature("ibug.66")->point.position(m))
        .norm();
  };
  ModelFitResult stage1;
  auto r = fitHeadWithPrior(f->tmpl, f->model, in, FitOptions{},
                            model_fit_test::exactPhotoOptions(), true, &stage1);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  const std::vector<Vec3f> refined(r->mesh.positions().begin(), r->mesh.positions().end());
  // The photo's lips part over 4 mm more than the neutral's
  // (SmileAndOpenJawStillGiveAClosedNeutralMouth).
  EXPECT_LT(gap(refined), gap(neutral_truth) + 0.003f) << "the neutral mouth closes";
  const double err = faceRms(*f, refined, neutral_truth);
  const double stage1_err = faceRms(*f, stage1.neutral, neutral_truth);
  EXPECT_LT(err, 1.25 * stage1_err) << err * 1000 << " mm against stage 1's " << stage1_err * 1000;
  EXPECT_LT(r->landmark_rms_px[0], 0.5f * stage1.landmark_rms_px[0])
      << "the refinement follows the placed points";
  // No second global fit: the cameras are stage 1's.
  EXPECT_TRUE(r->front_camera.rotation.isApprox(stage1.front_camera.rotation, 1e-6f));
  EXPECT_NEAR(r->front_camera.fx, stage1.front_camera.fx, 1e-3f * stage1.front_camera.fx);
}

// With any point placed by a person, the refinement follows those alone: a detected point,
// which stage 1 weighs as one of many under the prior, does not drag the refined surface to it.
TEST(ModelFit, RefinementFollowsOnlyThePlacedPoints) {
  const Fixture* f = fixture();
  ASSERT_NE(f, nullptr) << "template or shape model not installed";
  FitInputs in = photos(*f, f->model.evaluate(randomIdentity(20, 4)));
  for (int i = 36; i < 48; ++i) in.front.pinned.push_back(ibugId(i));  // the eyes, placed
  FitInputs moved = in;
  bool found = false;
  for (Landmark2D& l : moved.front.landmarks)
    if (l.id == "ibug.30") l.position.x() += 8.0f, found = true;  // the nose tip, 4 mm aside
  ASSERT_TRUE(found);
  const auto nose_shift = [&](bool placed_only) {
    ModelFitOptions o = model_fit_test::exactPhotoOptions();
    o.refine.placed_only = placed_only;
    auto a = fitHeadWithPrior(f->tmpl, f->model, in, FitOptions{}, o, true);
    auto b = fitHeadWithPrior(f->tmpl, f->model, moved, FitOptions{}, o, true);
    if (!a || !b) return std::numeric_limits<double>::infinity();
    const SurfacePoint& tip = f->head.findFeature("ibug.30")->point;
    return double((tip.position(b->mesh) - tip.position(a->mesh)).norm());
  };
  const double placed_only = nose_shift(true), all = nose_shift(false);
  EXPECT_LT(placed_only, 0.5 * all) << placed_only * 1000 << " mm against " << all * 1000;
}

// Exact-photo options for a person drawn from the first `modes` identity modes, in 4 rounds.
ModelFitOptions fewModeOptions(int modes) {
  ModelFitOptions o = model_fit_test::exactPhotoOptions();
  o.identity_modes = modes;
  o.rounds = 4;
  return o;
}

// The shared boundary lookups (withContourTargets) give the fit built without them to the bit,
// and are what a fit reads: a view's target taken from another mask moves the head.
TEST(ModelFit, SharedContourTargetsAreTheMasksOwn) {
  const Fixture* f = fixture();
  ASSERT_NE(f, nullptr) << "template or shape model not installed";
  const ModelFitOptions o = fewModeOptions(8);
  const FitInputs in = photos(*f, f->model.evaluate(randomIdentity(8, 5)));
  auto own = fitShapeModel(f->tmpl, f->model, in, o);
  auto shared = fitShapeModel(f->tmpl, f->model, withContourTargets(in), o);
  ASSERT_TRUE(own.ok()) << own.error().toString();
  ASSERT_TRUE(shared.ok()) << shared.error().toString();
  EXPECT_EQ(own->identity, shared->identity);
  EXPECT_EQ(own->neutral, shared->neutral);
  ASSERT_NE(withContourTargets(in).front.contour, nullptr);

  FitInputs swapped = withContourTargets(in);
  swapped.front.contour = swapped.profile.contour;  // the profile's outline in the front view
  auto wrong = fitShapeModel(f->tmpl, f->model, swapped, o);
  ASSERT_TRUE(wrong.ok()) << wrong.error().toString();
  EXPECT_GT(faceRms(*f, wrong->neutral, own->neutral), 1e-4);
}

// `mask` with a hair volume: `px` pixels grown around the head in the rows above `hair_row`.
Raster<uint8_t> withHair(const Raster<uint8_t>& mask, int hair_row, int px) {
  Raster<uint8_t> rows = mask, out = mask;
  for (int y = 0; y < hair_row; ++y)  // square dilation, rows then columns
    for (int x = 0; x < mask.width; ++x)
      for (int d = -px; d <= px; ++d)
        if (mask.contains(x + d, y) && mask.at(x + d, y) >= 128) {
          rows.at(x, y) = 255;
          break;
        }
  for (int y = 0; y < hair_row; ++y)
    for (int x = 0; x < mask.width; ++x)
      for (int d = -px; d <= px; ++d)
        if (y + d >= 0 && y + d < mask.height && rows.at(x, y + d) >= 128) {
          out.at(x, y) = 255;
          break;
        }
  return out;
}

// Hair over the cranium (a 12 mm volume above the brows in both photos) pulls the silhouette
// fit outward; labelled as not skin (FitView::skin), the skull under it is left to the model
// and the landmarks, and the head lands near the hairless photos' fit.
TEST(ModelFit, LabelledHairDoesNotPullTheSkull) {
  const Fixture* f = fixture();
  ASSERT_NE(f, nullptr) << "template or shape model not installed";
  const std::vector<Vec3f> truth = f->model.evaluate(randomIdentity(12, 9));
  const ModelFitOptions o = fewModeOptions(12);
  const FitInputs bald = photos(*f, truth);
  FitInputs hairy = bald, labelled = bald;
  for (int view = 0; view < 2; ++view) {
    const FitView& b = view == 0 ? bald.front : bald.profile;
    const Landmark2D* brow = findLandmark(b.landmarks, "ibug.24");
    ASSERT_NE(brow, nullptr);
    const int hair_row = int(brow->position.y());
    const Raster<uint8_t> hair_mask = withHair(b.mask, hair_row, 24);  // 2000 px/m: 12 mm
    FitView& l = view == 0 ? labelled.front : labelled.profile;
    (view == 0 ? hairy.front : hairy.profile).mask = l.mask = hair_mask;
    l.skin = b.mask;  // the bald head's skin, without the hair's rows
    for (int y = 0; y < hair_row; ++y)
      for (int x = 0; x < l.skin.width; ++x) l.skin.at(x, y) = 0;
  }
  const auto fit = [&](const FitInputs& in) {
    auto r = fitShapeModel(f->tmpl, f->model, in, o);
    return r ? faceRms(*f, r->neutral, truth) : std::numeric_limits<double>::infinity();
  };
  const double e_bald = fit(bald), e_hairy = fit(hairy), e_labelled = fit(labelled);
  EXPECT_GT(e_hairy, e_bald + 2e-4) << "unlabelled hair pulls the fit";
  EXPECT_LT(e_labelled, e_bald + 0.3 * (e_hairy - e_bald)) << e_bald << " " << e_hairy;
}

}  // namespace
}  // namespace ph
