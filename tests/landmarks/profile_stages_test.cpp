// The stages of detectProfile (landmarks/internal/profile_stages.h) one by one against ground
// truth: the segmentation's mask against the renderer's, the facing of left and right renders,
// the outline chains through the true silhouette points, the midline points against the true
// ones, the eye stage from the true nasion; and the options' checks.
#include "landmarks/internal/profile_stages.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "core/image.h"
#include "landmarks/internal/cv_image.h"
#include "landmarks/internal/profile_eye.h"
#include "landmarks/profile_landmarks.h"
#include "tests/landmarks/profile_fixtures.h"
#ifdef PHOTOHEAD_HAVE_SYNTH
#include "head/template_head.h"
#include "synth/synth.h"
#endif

namespace ph {
namespace {

using internal::ProfileMidline;
using internal::ProfileOutline;
using internal::ProfileSegmentation;
using internal::ProfileView;

using testing_profile::kData;
using testing_profile::load;

// A photo with its true mask, points and head height (photo pixels).
struct Truth {
  Image image;
  std::vector<uint8_t> mask;  // 255 on the head
  Landmarks2D landmarks;
  float head_height_px = 0;
};

Truth fixture(const std::string& stem) {
  Truth t;
  t.image = load(stem + ".png");
  t.mask = load(stem + "_mask.png", 1).pixels;
  std::ifstream in(kData / (stem + ".json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  t.head_height_px = j.at("head_height_px").get<float>();
  for (const auto& l : j.at("landmarks"))
    t.landmarks.push_back(
        {l.at("id"), Vec2f(l.at("x").get<float>(), l.at("y").get<float>()), 1.0f});
  return t;
}

Image mirrored(const Image& img) {
  Image out = img;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      std::copy_n(img.pixel(img.width - 1 - x, y), img.channels, out.pixel(x, y));
  return out;
}

Truth mirrored(const Truth& t) {
  Truth m = t;
  m.image = mirrored(t.image);
  Image mask(t.image.width, t.image.height, 1, 0);
  mask.pixels = t.mask;
  m.mask = mirrored(mask).pixels;
  for (Landmark2D& l : m.landmarks) l.position.x() = float(t.image.width) - l.position.x();
  return m;
}

float iou(const cv::Mat& a, const std::vector<uint8_t>& b) {
  double inter = 0, uni = 0;
  for (size_t i = 0; i < b.size(); ++i) {
    const bool x = a.data[i] >= 128, y = b[i] >= 128;
    inter += x && y;
    uni += x || y;
  }
  return uni > 0 ? float(inter / uni) : 0.0f;
}

// A photo-pixel point in the canonical (face to +x) frame.
Vec2f canonical(const Vec2f& p, bool facing_left, int width) {
  return facing_left ? Vec2f(float(width) - p.x(), p.y()) : p;
}

float nearestOnChain(const std::vector<Vec2f>& chain, const Vec2f& p) {
  float best = INFINITY;
  for (const Vec2f& q : chain) best = std::min(best, (q - p).norm());
  return best;
}

// Every stage up to the midline on one photo.
struct Stages {
  cv::Mat rgb;
  ProfileSegmentation seg;
  ProfileView view;
  ProfileOutline outline;
  ProfileMidline mid;
};

Stages runStages(const Image& image, const ProfileOptions& o = {}) {
  Stages s;
  const internal::ScopedRngSeed seed;
  s.rgb = internal::toRgbMat(image).clone();
  auto seg = internal::segmentProfile(s.rgb, o);
  EXPECT_TRUE(seg.ok()) << seg.error().toString();
  if (!seg) return s;
  s.seg = *seg;
  auto view = internal::checkProfileView(s.rgb, s.seg, o);
  EXPECT_TRUE(view.ok()) << view.error().toString();
  if (!view) return s;
  s.view = *view;
  s.outline = internal::canonicalOutline(s.rgb, s.seg, s.view, o);
  auto mid = internal::findMidline(s.outline, s.view, o);
  EXPECT_TRUE(mid.ok()) << mid.error().toString();
  if (mid) s.mid = *mid;
  return s;
}

// Segmentation: the mask against the renderer's, on a plain and a cluttered background, and
// the outline is the mask's edge.
TEST(ProfileStagesTest, SegmentationMatchesTheTrueMask) {
  for (const char* stem : {"profile_plain", "profile_clutter"}) {
    const Truth t = fixture(stem);
    const internal::ScopedRngSeed seed;
    const cv::Mat rgb = internal::toRgbMat(t.image);
    auto seg = internal::segmentProfile(rgb, ProfileOptions{});
    ASSERT_TRUE(seg.ok()) << stem << ": " << seg.error().toString();
    EXPECT_GT(iou(seg->mask, t.mask), std::string(stem) == "profile_plain" ? 0.95f : 0.9f) << stem;
    EXPECT_GT(seg->confidence, 0.3f) << stem;
    // The true nose tip and back of the skull lie on the outline.
    for (const char* id : {"fdp.9.3", "fdp.11.6"}) {
      const Landmark2D* g = findLandmark(t.landmarks, id);
      ASSERT_NE(g, nullptr) << id;
      float best = INFINITY;
      for (const cv::Point& q : seg->outline)
        best = std::min(best, (Vec2f(q.x + 0.5f, q.y + 0.5f) - g->position).norm());
      EXPECT_LT(best, 0.02f * t.head_height_px) << stem << " " << id;
    }
  }
  // A blank photo has no head.
  const internal::ScopedRngSeed seed;
  const Image blank(200, 250, 3, 180);
  EXPECT_EQ(internal::segmentProfile(internal::toRgbMat(blank), ProfileOptions{}).code(),
            ErrorCode::kNoHead);
}

// View: the facing of a left and a right render, a head-height guess near the truth, and the
// front and cropped photos rejected with their codes.
TEST(ProfileStagesTest, ViewFindsTheFacingAndRejectsOtherViews) {
  const Truth left = fixture("profile_plain");
  for (const bool flip : {false, true}) {
    const Truth t = flip ? mirrored(left) : left;
    const Stages s = runStages(t.image);
    EXPECT_EQ(s.view.facing_left, !flip);
    EXPECT_NEAR(s.view.hb, t.head_height_px, 0.2f * t.head_height_px);
    EXPECT_LT(s.view.symmetry, ProfileOptions{}.max_symmetry);
    EXPECT_GT(s.view.protrusion, ProfileOptions{}.min_nose_protrusion * s.view.hb);
  }
  const ProfileOptions o;
  for (const auto& [name, code] : {std::pair{"profile_front.png", ErrorCode::kWrongView},
                                   std::pair{"profile_cropped.png", ErrorCode::kHeadCropped}}) {
    const internal::ScopedRngSeed seed;
    const Image image = load(name);
    const cv::Mat rgb = internal::toRgbMat(image);  // a view: `image` must outlive it
    auto seg = internal::segmentProfile(rgb, o);
    ASSERT_TRUE(seg.ok()) << name << ": " << seg.error().toString();
    EXPECT_EQ(internal::checkProfileView(rgb, *seg, o).code(), code) << name;
  }
}

// Outline: in the canonical frame the front chain runs from the top of the head through the
// true nose tip, lips and chin, the back chain through the back of the skull; the same for the
// mirrored photo.
TEST(ProfileStagesTest, OutlineChainsPassThroughTheTruePoints) {
  const Truth left = fixture("profile_plain");
  for (const bool flip : {false, true}) {
    const Truth t = flip ? mirrored(left) : left;
    const Stages s = runStages(t.image);
    ASSERT_FALSE(s.outline.front.empty());
    const int w = t.image.width;
    for (const char* id : {"fdp.9.3", "fdp.8.1", "fdp.8.2", "fdp.2.10", "profile.nasion"}) {
      const Landmark2D* g = findLandmark(t.landmarks, id);
      ASSERT_NE(g, nullptr) << id;
      const Vec2f p = canonical(g->position, s.view.facing_left, w);
      EXPECT_LT(nearestOnChain(s.outline.front, p), 0.01f * t.head_height_px) << id << flip;
    }
    const Vec2f back =
        canonical(findLandmark(t.landmarks, "fdp.11.6")->position, s.view.facing_left, w);
    EXPECT_LT(nearestOnChain(s.outline.back, back), 0.01f * t.head_height_px) << flip;
    // The back chain runs down the back of the head, behind the face: above the nose tip it
    // never comes near the nasion.
    const Vec2f tip =
        canonical(findLandmark(t.landmarks, "fdp.9.3")->position, s.view.facing_left, w);
    const Vec2f nasion =
        canonical(findLandmark(t.landmarks, "profile.nasion")->position, s.view.facing_left, w);
    for (const Vec2f& q : s.outline.back)
      if (q.y() < tip.y()) EXPECT_LT(q.x(), nasion.x() - 0.3f * t.head_height_px) << flip;
    EXPECT_GT(s.outline.face_luma, 0.0f);
  }
}

// Midline: each point against the truth, in % of the true head height (canonical frame).
TEST(ProfileStagesTest, MidlinePointsMatchTheTrueOnes) {
  const Truth t = fixture("profile_plain");
  const Stages s = runStages(t.image);
  const auto& f = s.outline.front;
  const ProfileMidline& m = s.mid;
  ASSERT_GE(m.tip, 0);
  EXPECT_TRUE(m.lips_found);
  const std::vector<std::pair<const char*, int>> points = {{"fdp.9.3", m.tip},
                                                           {"profile.nasion", m.nasion},
                                                           {"fdp.8.1", m.upper_lip},
                                                           {"fdp.8.2", m.lower_lip},
                                                           {"fdp.2.10", m.pogonion},
                                                           {"fdp.2.1", m.menton},
                                                           {"profile.subnasale", m.subnasale}};
  for (const auto& [id, i] : points) {
    const Landmark2D* g = findLandmark(t.landmarks, id);
    ASSERT_TRUE(g && i >= 0) << id;
    const Vec2f p = canonical(g->position, s.view.facing_left, t.image.width);
    EXPECT_LT((f[size_t(i)] - p).norm(), 0.03f * t.head_height_px) << id;
  }
  // In order down the outline, and the measured head height near the truth.
  EXPECT_LT(m.nasion, m.tip);
  EXPECT_LT(m.tip, m.upper_lip);
  EXPECT_LT(m.upper_lip, m.lower_lip);
  EXPECT_LT(m.lower_lip, m.pogonion);
  EXPECT_LE(m.pogonion, m.menton);
  EXPECT_NEAR(m.head_h, t.head_height_px, 0.05f * t.head_height_px);
  const Vec2f top =
      canonical(findLandmark(t.landmarks, "fdp.11.4")->position, s.view.facing_left, t.image.width);
  EXPECT_LT((m.skull_top - top).norm(), 0.03f * t.head_height_px);
  // A nearly level head: the pitch-corrected frame turns by at most a few degrees.
  EXPECT_GT(m.ant.x(), std::cos(10.0f * 3.14159265f / 180.0f));
}

// Side points stage: on the visible side only, each id once, confidences below the outline's.
TEST(ProfileStagesTest, SidePointsOnTheVisibleSideOnly) {
  const Truth t = fixture("profile_plain");
  const Stages s = runStages(t.image);
  Landmarks2D lm;
  internal::addSidePoints(s.outline, s.mid, s.view.facing_left, s.seg.confidence, ProfileOptions{},
                          lm);
  ASSERT_FALSE(lm.empty());
  for (const char* id : {"fdp.8.3", "fdp.10.1", "fdp.10.3", "fdp.10.5", "fdp.2.13"})
    EXPECT_NE(findLandmark(lm, id), nullptr) << id;
  for (const char* id : {"fdp.8.4", "fdp.10.2", "fdp.2.14", "ibug.36"})
    EXPECT_EQ(findLandmark(lm, id), nullptr) << id;
  for (const Landmark2D& l : lm) EXPECT_LE(l.confidence, s.seg.confidence) << l.id;
  // The ear's points against the truth (the fixture's render of the template).
  for (const char* id : {"fdp.10.1", "fdp.10.3", "fdp.10.5"}) {
    const Vec2f g =
        canonical(findLandmark(t.landmarks, id)->position, s.view.facing_left, t.image.width);
    EXPECT_LT((findLandmark(lm, id)->position - g).norm(), 0.06f * t.head_height_px) << id;
  }
}

TEST(ProfileStagesTest, DefaultOptionsPassTheirChecks) {
  EXPECT_TRUE(ProfileOptions{}.check().ok());
  EXPECT_TRUE(AnthropometricPriors{}.check().ok());
  EXPECT_TRUE(ProfileSegmentationOptions{}.check().ok());
  EXPECT_TRUE(ProfileViewOptions{}.check().ok());
  EXPECT_TRUE(ProfileOutlineOptions{}.check().ok());
  EXPECT_TRUE(ProfileSideOptions{}.check().ok());
  EXPECT_TRUE(ProfileEyeOptions{}.check().ok());
  EXPECT_TRUE(ProfileConfidences{}.check().ok());
}

// Out-of-range and inconsistent fields are rejected, by the struct and by detectProfile and
// segmentHead where the options enter.
TEST(ProfileStagesTest, ChecksRejectOutOfRangeValues) {
  const auto rejects = [](auto change) {
    ProfileOptions o;
    change(o);
    return o.check().code() == ErrorCode::kInvalidArgument;
  };
  EXPECT_TRUE(rejects([](ProfileOptions& o) { o.priors.upper_lip_below_tip = -0.1f; }));
  // The lips and chin must come in order below the nose.
  EXPECT_TRUE(rejects([](ProfileOptions& o) { o.priors.lower_lip_below_tip = 0.05f; }));
  EXPECT_TRUE(rejects([](ProfileOptions& o) { o.priors.nose_tip_height = 1.5f; }));
  EXPECT_TRUE(rejects([](ProfileOptions& o) { o.priors.ear_length = NAN; }));
  EXPECT_TRUE(rejects([](ProfileOptions& o) { o.priors.nasion_above_tip_max = 0.05f; }));
  EXPECT_TRUE(rejects([](ProfileOptions& o) { o.segmentation.skin_ycrcb_max[1] = 100; }));
  EXPECT_TRUE(rejects([](ProfileOptions& o) { o.segmentation.bay_shrink = 0; }));
  EXPECT_TRUE(rejects([](ProfileOptions& o) { o.view.lead_margin = 0.5f; }));
  EXPECT_TRUE(rejects([](ProfileOptions& o) { o.view.nose_band_bottom = 0.1f; }));
  EXPECT_TRUE(rejects([](ProfileOptions& o) { o.outline.lip_window = -1; }));
  EXPECT_TRUE(rejects([](ProfileOptions& o) { o.outline.flat_lip_prominence = 0.01f; }));
  EXPECT_TRUE(rejects([](ProfileOptions& o) { o.side.ear_scales[2] = 0; }));
  EXPECT_TRUE(rejects([](ProfileOptions& o) { o.eye.eye_window.a1 = -0.5f; }));
  EXPECT_TRUE(rejects([](ProfileOptions& o) { o.confidence.chin = 1.5f; }));
  EXPECT_TRUE(rejects([](ProfileOptions& o) { o.work_height = 10; }));
  ProfileOptions bad;
  bad.priors.pogonion_below_tip = 2.0f;
  EXPECT_EQ(detectProfile(load("profile_plain.png"), bad).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(segmentHead(load("profile_plain.png"), bad, {}).code(), ErrorCode::kInvalidArgument);
}

#ifdef PHOTOHEAD_HAVE_SYNTH
std::filesystem::path ictDir() {
  const char* env = std::getenv("PHOTOHEAD_SHARED_DIR");
  return std::filesystem::path(env ? env : PHOTOHEAD_SHARED_DIR) / "datasets/ict-facekit";
}

// Segmentation and facing on fresh template renders, yaw +90 and -90 (the person's left and
// right side): the mask against the renderer's, and the facing.
TEST(ProfileStagesTest, TemplateRendersBothSides) {
  auto tmpl = loadTemplateHead();
  if (!tmpl.ok()) GTEST_SKIP() << "template head asset missing";
  synth::DeformOptions d;
  d.seed = 7;
  auto head = synth::makeTemplateHead(*tmpl, d);
  ASSERT_TRUE(head.ok());
  for (const float yaw : {90.0f, -90.0f}) {
    synth::PhotoOptions po;
    po.yaw_deg = yaw;
    auto photo = synth::renderPhoto(*head, po);
    ASSERT_TRUE(photo.ok());
    const Stages s = runStages(photo->image);
    EXPECT_GT(iou(s.seg.mask, photo->mask.data), 0.95f) << yaw;
    EXPECT_EQ(s.view.facing_left, yaw > 0) << yaw;
    ASSERT_GE(s.mid.tip, 0);
    const Vec2f tip = canonical(findLandmark(photo->landmarks, "fdp.9.3")->position,
                                s.view.facing_left, photo->image.width);
    EXPECT_LT((s.outline.front[size_t(s.mid.tip)] - tip).norm(), 0.02f * photo->head_height_px)
        << yaw;
  }
}

// The eye stage alone, given the true nasion and menton of ICT people with painted eyes: the
// canthus and the lids near the true iBUG 45, 44 and 46 (canonical frame: face to +x).
TEST(ProfileStagesTest, EyeStageFromTheTrueNasion) {
  if (!std::filesystem::exists(ictDir() / "generic_neutral_mesh.obj"))
    GTEST_SKIP() << "no ICT-FaceKit at " << ictDir();
  auto model = synth::loadIctModel(ictDir(), 30);
  ASSERT_TRUE(model.ok()) << model.error().toString();
  int found = 0;
  for (unsigned seed = 20261001; seed < 20261004; ++seed) {
    synth::IctOptions io;
    io.seed = seed;
    auto head = synth::makeIctHead(*model, io);
    ASSERT_TRUE(head.ok());
    synth::PhotoOptions po;
    po.width = 640;
    po.height = 800;
    po.yaw_deg = 90;
    po.seed = seed;
    auto photo = synth::renderPhoto(*head, po);
    ASSERT_TRUE(photo.ok());
    const int w = photo->image.width;
    const auto truth = [&](const char* id) {
      const Landmark2D* l = findLandmark(photo->landmarks, id);
      EXPECT_NE(l, nullptr) << id;
      return l ? canonical(l->position, true, w) : Vec2f(0, 0);
    };
    cv::Mat rgb, mask;
    cv::flip(internal::toRgbMat(photo->image), rgb, 1);
    cv::flip(cv::Mat(photo->mask.height, photo->mask.width, CV_8U, photo->mask.data.data()), mask,
             1);
    const Vec2f nasion = truth("profile.nasion"), menton = truth("fdp.2.1");
    const float face_h = menton.y() - nasion.y();
    const internal::ProfileEyeBrow eb =
        internal::findProfileEyeAndBrow(rgb, mask, nasion, Vec2f(1, 0), Vec2f(0, 1), face_h);
    if (!eb.canthus) continue;
    ++found;
    const float hh = photo->head_height_px;
    EXPECT_LT((*eb.canthus - truth("ibug.45")).norm(), 0.02f * hh) << seed;
    ASSERT_TRUE(eb.upper_lid && eb.lower_lid);
    EXPECT_LT((*eb.upper_lid - truth("ibug.44")).norm(), 0.015f * hh) << seed;
    EXPECT_LT((*eb.lower_lid - truth("ibug.46")).norm(), 0.015f * hh) << seed;
    EXPECT_LT(eb.upper_lid->y(), eb.lower_lid->y()) << seed;
  }
  EXPECT_GE(found, 2);
}
#endif

}  // namespace
}  // namespace ph
