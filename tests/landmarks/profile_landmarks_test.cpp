// detectProfile on committed synthetic renders (tests/landmarks/profile_data, made by
// profile_make_fixtures.sh from the template): ground-truth points and mask, facing, and
// every error code.
#include "landmarks/profile_landmarks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/image.h"
#include "tests/landmarks/profile_fixtures.h"
#ifdef PHOTOHEAD_HAVE_SYNTH
#include "head/template_head.h"
#include "synth/synth.h"
#endif

namespace ph {
namespace {

using testing_profile::kData;
using testing_profile::load;

struct Truth {
  Landmarks2D landmarks;
  float head_height_px = 0;
};

Truth truth(const std::string& name) {
  std::ifstream in(kData / name);
  const nlohmann::json j = nlohmann::json::parse(in);
  Truth t;
  t.head_height_px = j.at("head_height_px").get<float>();
  for (const auto& l : j.at("landmarks"))
    t.landmarks.push_back(
        {l.at("id"), Vec2f(l.at("x").get<float>(), l.at("y").get<float>()), 1.0f});
  return t;
}

float iou(const Raster<uint8_t>& a, const Image& b) {
  double inter = 0, uni = 0;
  for (size_t i = 0; i < a.data.size(); ++i) {
    const bool x = a.data[i] >= 128, y = b.pixels[i] >= 128;
    inter += x && y;
    uni += x || y;
  }
  return uni > 0 ? float(inter / uni) : 0.0f;
}

// Error in % of head height of each outline id present in both.
std::vector<float> errors(const ProfileResult& r, const Truth& t) {
  std::vector<float> e;
  for (const char* id : {"fdp.11.4", "profile.nasion", "fdp.9.3", "profile.subnasale", "fdp.8.1",
                         "fdp.8.2", "fdp.2.10", "fdp.2.1", "fdp.11.6"}) {
    const Landmark2D* g = findLandmark(t.landmarks, id);
    const Landmark2D* d = findLandmark(r.landmarks, id);
    if (!g) continue;
    EXPECT_NE(d, nullptr) << id;
    if (d) e.push_back(100.0f * (d->position - g->position).norm() / t.head_height_px);
  }
  return e;
}

float median(std::vector<float> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 1e9f : v[v.size() / 2];
}

TEST(ProfileLandmarksTest, PlainBackgroundMatchesGroundTruth) {
  auto r = detectProfile(load("profile_plain.png"));
  ASSERT_TRUE(r.ok()) << r.error().toString();
  EXPECT_TRUE(r->facing_left);  // yaw +90 renders face the image's left
  const Truth t = truth("profile_plain.json");
  const std::vector<float> e = errors(*r, t);
  EXPECT_GE(e.size(), 8u);
  EXPECT_LT(median(e), 2.5f);
  const Landmark2D* tip = findLandmark(r->landmarks, "fdp.9.3");
  ASSERT_NE(tip, nullptr);
  EXPECT_LT((tip->position - findLandmark(t.landmarks, "fdp.9.3")->position).norm(),
            0.02f * t.head_height_px);
  EXPECT_GT(iou(r->mask, load("profile_plain_mask.png", 1)), 0.95f);
  EXPECT_GT(r->segmentation_confidence, 0.3f);
  EXPECT_NEAR(r->head_height_px, t.head_height_px, 0.05f * t.head_height_px);
  for (const Landmark2D& l : r->landmarks) {
    EXPECT_GE(l.confidence, 0.0f);
    EXPECT_LE(l.confidence, 1.0f);
  }
  // Nasion by its anthropometric definition (most posterior point between nose and brows).
  const Landmark2D* nasion = findLandmark(r->landmarks, "profile.nasion");
  ASSERT_NE(nasion, nullptr);
  EXPECT_LT((nasion->position - findLandmark(t.landmarks, "profile.nasion")->position).norm(),
            0.02f * t.head_height_px);
  // Ear points come from the template prior relative to the nose tip plus local texture.
  for (const char* id : {"fdp.10.1", "fdp.10.3", "fdp.10.5"}) {
    const Landmark2D* d = findLandmark(r->landmarks, id);
    const Landmark2D* g = findLandmark(t.landmarks, id);
    ASSERT_TRUE(d && g) << id;
    EXPECT_LT((d->position - g->position).norm(), 0.06f * t.head_height_px) << id;
  }
  // The visible side is the person's left.
  EXPECT_NE(findLandmark(r->landmarks, "fdp.8.3"), nullptr);
  EXPECT_NE(findLandmark(r->landmarks, "fdp.10.1"), nullptr);
  EXPECT_EQ(findLandmark(r->landmarks, "fdp.10.2"), nullptr);
}

// A skin-coloured background rectangle sits on the crown and others touch the head: the
// skin core is cut along colour steps so that they do not become sure foreground.
TEST(ProfileLandmarksTest, ClutteredBackgroundWithHair) {
  auto r = detectProfile(load("profile_clutter.png"));
  ASSERT_TRUE(r.ok()) << r.error().toString();
  const Truth t = truth("profile_clutter.json");
  EXPECT_LT(median(errors(*r, t)), 4.0f);
  EXPECT_GT(iou(r->mask, load("profile_clutter_mask.png", 1)), 0.9f);
}

// A thin bar of the head's own colour from the back of the head to the frame is a leak, not a
// cropped head: it must be cut from the mask and not raise HEAD_CROPPED.
TEST(ProfileLandmarksTest, ThinLeakToTheFrameIsNotHeadCropped) {
  Image img = load("profile_plain.png");
  const Image gt_mask = load("profile_plain_mask.png", 1);
  auto clean = detectProfile(img);
  ASSERT_TRUE(clean.ok()) << clean.error().toString();
  const Landmark2D* back = findLandmark(clean->landmarks, "fdp.11.6");
  ASSERT_NE(back, nullptr);
  // Colour of the head just inside the back of the head.
  const int bx = int(back->position.x()), by = int(back->position.y());
  uint8_t skin[3];
  std::copy_n(img.pixel(bx - 6, by), 3, skin);
  for (int x = bx - 2; x < img.width; ++x)
    for (int y = by - 2; y <= by + 2; ++y) std::copy_n(skin, 3, img.pixel(x, y));
  auto r = detectProfile(img);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  EXPECT_TRUE(r->facing_left);
  EXPECT_GT(iou(r->mask, gt_mask), 0.95f);
  int leak = 0;  // mask pixels on the bar well away from the head
  for (int x = bx + 10; x < img.width; ++x) leak += r->mask.at(x, by) >= 128;
  EXPECT_EQ(leak, 0);
}

TEST(ProfileLandmarksTest, MirroredPhotoFacesRight) {
  Image img = load("profile_plain.png");
  Image flipped = img;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      std::copy_n(img.pixel(img.width - 1 - x, y), 3, flipped.pixel(x, y));
  auto a = detectProfile(img);
  auto b = detectProfile(flipped);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_FALSE(b->facing_left);
  const Landmark2D* ta = findLandmark(a->landmarks, "fdp.9.3");
  const Landmark2D* tb = findLandmark(b->landmarks, "fdp.9.3");
  ASSERT_TRUE(ta && tb);
  EXPECT_NEAR(tb->position.x(), float(img.width) - ta->position.x(), 1.5f);
  EXPECT_NEAR(tb->position.y(), ta->position.y(), 1.5f);
  EXPECT_NE(findLandmark(b->landmarks, "fdp.8.4"), nullptr);  // the person's right side
}

// A skin-coloured point sticking out of the back of the head at the nose's height (a bun, an
// ear seen edge-on) out-protrudes the nose; the visible eye, found only on the face's side,
// puts the facing right.
TEST(ProfileLandmarksTest, EyeCorrectsAFacingThatABunBehindTheHeadMisleads) {
  Image img = load("profile_plain.png");
  const Image mask = load("profile_plain_mask.png", 1);
  const Truth t = truth("profile_plain.json");
  const Vec2f tip = findLandmark(t.landmarks, "fdp.9.3")->position;
  const int row = int(tip.y());
  int back = 0;  // the head's rearmost pixel on the tip's row
  for (int x = 0; x < mask.width; ++x)
    if (*mask.pixel(x, row) >= 128) back = x;
  ASSERT_GT(back, int(tip.x()));
  const uint8_t* skin = img.pixel(back - 4, row);
  const std::array<uint8_t, 3> colour = {skin[0], skin[1], skin[2]};
  // A triangle: 12% of the head height out, its base 8% high on the outline.
  const float hh = t.head_height_px, len = 0.12f * hh, half = 0.04f * hh;
  for (int y = row - int(half); y <= row + int(half); ++y)
    for (int x = back - 2; x <= back + int(len) && x < img.width; ++x)
      if (std::abs(y - row) <= half * (1.0f - float(x - back) / len))
        std::copy(colour.begin(), colour.end(), img.pixel(x, y));
  ProfileOptions unchecked;
  unchecked.facing_eye_check = false;
  auto misled = detectProfile(img, unchecked);
  ASSERT_TRUE(misled.ok()) << misled.error().toString();
  EXPECT_FALSE(misled->facing_left) << "the bun did not mislead the protrusion test";
  auto r = detectProfile(img);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  EXPECT_TRUE(r->facing_left);
  EXPECT_GT(r->yaw_confidence, 0.0f);
  const Landmark2D* found = findLandmark(r->landmarks, "fdp.9.3");
  ASSERT_NE(found, nullptr);
  EXPECT_LT((found->position - tip).norm(), 0.02f * hh);
}

// The same render in the middle of a photo four times its height (a side photo taken from
// further away): too small for the coarse segmentation, read on a crop around its skin, with
// every point, the mask and the facing where the render's truth puts them.
TEST(ProfileLandmarksTest, SmallHeadIsReadOnACropAroundItsSkin) {
  const Image img = load("profile_plain.png");
  const Image mask = load("profile_plain_mask.png", 1);
  Truth t = truth("profile_plain.json");
  double border[3] = {0, 0, 0};
  int n = 0;
  for (int x = 0; x < img.width; ++x, ++n)
    for (int c = 0; c < 3; ++c) border[c] += img.pixel(x, 0)[c];
  Image big(4 * img.width, 4 * img.height, 3);
  Image big_mask(big.width, big.height, 1, 0);
  for (int y = 0; y < big.height; ++y)
    for (int x = 0; x < big.width; ++x)
      for (int c = 0; c < 3; ++c) big.pixel(x, y)[c] = uint8_t(border[c] / n + 0.5);
  const int ox = 3 * img.width / 2, oy = 3 * img.height / 2;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      std::copy_n(img.pixel(x, y), 3, big.pixel(x + ox, y + oy));
      *big_mask.pixel(x + ox, y + oy) = *mask.pixel(x, y);
    }
  for (Landmark2D& l : t.landmarks) l.position += Vec2f(float(ox), float(oy));
  ProfileOptions whole_photo;
  whole_photo.small_head.enabled = false;
  EXPECT_EQ(detectProfile(big, whole_photo).code(), ErrorCode::kNoHead);
  auto r = detectProfile(big);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  EXPECT_TRUE(r->facing_left);
  EXPECT_GT(r->yaw_confidence, 0.0f);
  EXPECT_LT(median(errors(*r, t)), 2.5f);
  ASSERT_EQ(r->mask.width, big.width);
  EXPECT_GT(iou(r->mask, big_mask), 0.9f);
  EXPECT_NEAR(r->head_height_px, t.head_height_px, 0.05f * t.head_height_px);
}

// GrabCut's k-means seeding draws from OpenCV's global RNG, which every call advances: without a
// local seed, two calls on the same photo start from different states and differ slightly.
TEST(ProfileLandmarksTest, RepeatedCallsGiveIdenticalResults) {
  const Image img = load("profile_clutter.png");
  auto a = detectProfile(img);
  auto b = detectProfile(img);
  auto c = segmentHead(img, ProfileOptions{}, {});
  auto d = segmentHead(img, ProfileOptions{}, {});
  ASSERT_TRUE(a.ok() && b.ok() && c.ok() && d.ok());
  EXPECT_EQ(a->mask.data, b->mask.data);
  EXPECT_EQ(c->data, d->data);
  ASSERT_EQ(a->landmarks.size(), b->landmarks.size());
  for (size_t i = 0; i < a->landmarks.size(); ++i) {
    EXPECT_EQ(a->landmarks[i].id, b->landmarks[i].id);
    EXPECT_EQ(a->landmarks[i].position, b->landmarks[i].position) << a->landmarks[i].id;
    EXPECT_EQ(a->landmarks[i].confidence, b->landmarks[i].confidence) << a->landmarks[i].id;
  }
}

TEST(ProfileLandmarksTest, FrontPhotoIsWrongView) {
  auto r = detectProfile(load("profile_front.png"));
  EXPECT_EQ(r.code(), ErrorCode::kWrongView)
      << (r.ok() ? "detected a profile" : r.error().toString());
}

TEST(ProfileLandmarksTest, CroppedHeadIsHeadCropped) {
  auto r = detectProfile(load("profile_cropped.png"));
  EXPECT_EQ(r.code(), ErrorCode::kHeadCropped) << (r.ok() ? "accepted" : r.error().toString());
}

TEST(ProfileLandmarksTest, EmptyPhotoIsNoHead) {
  auto r = detectProfile(load("profile_empty.png"));
  EXPECT_EQ(r.code(), ErrorCode::kNoHead) << (r.ok() ? "found a head" : r.error().toString());
  auto blank = detectProfile(Image(200, 250, 3, 180));
  EXPECT_EQ(blank.code(), ErrorCode::kNoHead);
}

TEST(ProfileLandmarksTest, JsonCarriesEveryLandmark) {
  auto r = detectProfile(load("profile_plain.png"));
  ASSERT_TRUE(r.ok());
  const nlohmann::json j = nlohmann::json::parse(profileResultJson(*r));
  EXPECT_EQ(j.at("facing"), "left");
  EXPECT_EQ(j.at("landmarks").size(), r->landmarks.size());
  EXPECT_FLOAT_EQ(j.at("landmarks").at("fdp.9.3").at("x").get<float>(),
                  findLandmark(r->landmarks, "fdp.9.3")->position.x());
}

TEST(ProfileLandmarksTest, RejectsBadOptionsAndImages) {
  ProfileOptions o;
  o.work_height = 1;
  EXPECT_EQ(o.check().code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(detectProfile(Image(), ProfileOptions{}).code(), ErrorCode::kInvalidArgument);
}

#ifdef PHOTOHEAD_HAVE_SYNTH
// Skin from very dark to light, under the renderer's shading: the dark tones (0.35, 0.45) fall
// outside a fixed chroma box, and then only a sliver of the head was found (IoU 0.46 / 0.59,
// facing and points wrong). Every tone must give the whole head.
TEST(ProfileLandmarksTest, EverySkinToneGivesTheWholeHead) {
  auto tmpl = loadTemplateHead();
  if (!tmpl.ok()) GTEST_SKIP() << "template head asset missing";
  synth::DeformOptions d;
  d.num_bumps = 0;
  d.scale_sd = 0;
  auto head = synth::makeTemplateHead(*tmpl, d);
  ASSERT_TRUE(head.ok());
  std::fill(head->part_texture.begin(), head->part_texture.end(), -1);
  // Linear skin colours, synth's ICT tone range (0.80, 0.60, 0.50) x 0.35 .. 1.
  for (const float tone : {0.35f, 0.45f, 0.6f, 1.0f}) {
    const Vec3f skin = tone * Vec3f(0.80f, 0.60f, 0.50f);
    for (Vec3f& c : head->part_colors) c = skin;
    synth::PhotoOptions po;
    po.yaw_deg = 90;
    auto photo = synth::renderPhoto(*head, po);
    ASSERT_TRUE(photo.ok());
    auto r = detectProfile(photo->image);
    ASSERT_TRUE(r.ok()) << r.error().toString();
    EXPECT_TRUE(r->facing_left) << skin.transpose();
    Image truth_mask(photo->mask.width, photo->mask.height, 1, 0);
    truth_mask.pixels = photo->mask.data;
    EXPECT_GT(iou(r->mask, truth_mask), 0.95f) << skin.transpose();
    const Landmark2D* nose = findLandmark(r->landmarks, "fdp.9.3");
    const Landmark2D* true_nose = findLandmark(photo->landmarks, "fdp.9.3");
    ASSERT_TRUE(nose && true_nose);
    EXPECT_LT((nose->position - true_nose->position).norm(), 0.03f * photo->head_height_px)
        << skin.transpose();
  }
}
// The ICT-FaceKit model from ../shared; the tests that use it skip when it is absent.
const std::filesystem::path kIctDir =
    std::filesystem::path(PHOTOHEAD_SHARED_DIR) / "datasets/ict-facekit";
bool haveIct() { return std::filesystem::exists(kIctDir / "generic_neutral_mesh.obj"); }

// A 640 x 800 profile photo (yaw 90) of the ICT person `seed`.
Expected<synth::SynthPhoto> ictProfile(const synth::IctModel& model, unsigned seed) {
  synth::IctOptions io;
  io.seed = seed;
  auto head = synth::makeIctHead(model, io);
  if (!head) return head.error();
  synth::PhotoOptions po;
  po.width = 640;
  po.height = 800;
  po.yaw_deg = 90;
  po.seed = seed;
  return synth::renderPhoto(*head, po);
}

// ICT-FaceKit people (../shared, skipped without it) rendered with painted brows and irises:
// the outer eye corner and the brow's rear end read from appearance lie within 1.5% of the
// head height of the true iBUG 45 and 26, the lids' lateral points (44, 46) within 1%; without
// brows no brow end is reported, and with the eye whites in skin colour no eye point. Fair skin
// with a brow reaching the outline keeps its nasion (the cut once ran round the brow, 12% of the
// head height off).
TEST(ProfileLandmarksTest, EyeCornerAndBrowEndOfIctPeople) {
  if (!haveIct()) GTEST_SKIP() << "no ICT-FaceKit at " << kIctDir;
  auto model = synth::loadIctModel(kIctDir, 30);
  ASSERT_TRUE(model.ok()) << model.error().toString();
  int eyes = 0, lids = 0, brows = 0;
  for (unsigned seed = 20261001; seed < 20261005; ++seed) {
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
    auto r = detectProfile(photo->image);
    ASSERT_TRUE(r.ok()) << r.error().toString();
    const float hh = photo->head_height_px;
    const auto near = [&](const char* id, float tolerance) {
      const Landmark2D* d = findLandmark(r->landmarks, id);
      const Landmark2D* g = findLandmark(photo->landmarks, id);
      if (!d) return false;
      EXPECT_NE(g, nullptr) << id << " reported where it is hidden, seed " << seed;
      if (g) {
        EXPECT_LT((d->position - g->position).norm(), tolerance * hh) << id << " seed " << seed;
      }
      return true;
    };
    eyes += near("ibug.45", 0.015f);
    lids += near("ibug.44", 0.01f) && near("ibug.46", 0.01f);
    brows += near("ibug.26", 0.015f);
    for (const char* right : {"ibug.36", "ibug.37", "ibug.41"})
      EXPECT_EQ(findLandmark(r->landmarks, right), nullptr) << right << ": the right eye is hidden";
    const Landmark2D* n = findLandmark(r->landmarks, "profile.nasion");
    const Landmark2D* gn = findLandmark(photo->landmarks, "profile.nasion");
    ASSERT_TRUE(n && gn);
    EXPECT_LT((n->position - gn->position).norm(), 0.03f * hh) << "seed " << seed;

    // No brows: no brow end. Eye whites in skin colour: no eye corner.
    io.face_detail = false;
    auto bare = synth::makeIctHead(*model, io);
    ASSERT_TRUE(bare.ok());
    for (const std::string eye : {"eye_l", "eye_r"})
      bare->part_colors[size_t(bare->mesh.partIndex(eye))] = bare->part_colors[0];
    auto bare_photo = synth::renderPhoto(*bare, po);
    ASSERT_TRUE(bare_photo.ok());
    auto b = detectProfile(bare_photo->image);
    ASSERT_TRUE(b.ok()) << b.error().toString();
    EXPECT_EQ(findLandmark(b->landmarks, "ibug.26"), nullptr) << "seed " << seed;
    for (const char* eye : {"ibug.44", "ibug.45", "ibug.46"})
      EXPECT_EQ(findLandmark(b->landmarks, eye), nullptr) << eye << " seed " << seed;
  }
  EXPECT_GE(eyes, 3);
  EXPECT_GE(lids, 3);
  EXPECT_GE(brows, 3);
}
// ICT people whose chin recedes without a local maximum of its own (seeds checked by eye):
// the lips are still found, with a confidence that reaches the fit (>= 0.5) and within 1.5%
// of the head height of the truth. They once fell back to fixed heights at confidence 0.3.
TEST(ProfileLandmarksTest, RecedingChinKeepsTheLips) {
  if (!haveIct()) GTEST_SKIP() << "no ICT-FaceKit at " << kIctDir;
  auto model = synth::loadIctModel(kIctDir, 30);
  ASSERT_TRUE(model.ok()) << model.error().toString();
  for (unsigned seed : {20261000u, 20261004u, 20261005u}) {
    auto photo = ictProfile(*model, seed);
    ASSERT_TRUE(photo.ok()) << photo.error().toString();
    auto r = detectProfile(photo->image);
    ASSERT_TRUE(r.ok()) << r.error().toString();
    for (const char* id : {"fdp.8.1", "fdp.8.2", "profile.subnasale"}) {
      const Landmark2D* d = findLandmark(r->landmarks, id);
      const Landmark2D* g = findLandmark(photo->landmarks, id);
      ASSERT_TRUE(d && g) << id << " seed " << seed;
      EXPECT_GE(d->confidence, 0.5f) << id << " seed " << seed;
      EXPECT_LT((d->position - g->position).norm(), 0.015f * photo->head_height_px)
          << id << " seed " << seed;
    }
  }
}
// A flat upper lip (seed 20261025) and a chin with a flat crest (two maxima): the lower lip
// and the chin are not taken for the upper and the lower lip, and the points come in order.
TEST(ProfileLandmarksTest, FlatLipAndChinKeepTheirOrder) {
  if (!haveIct()) GTEST_SKIP() << "no ICT-FaceKit at " << kIctDir;
  auto model = synth::loadIctModel(kIctDir, 30);
  ASSERT_TRUE(model.ok()) << model.error().toString();
  for (unsigned seed : {20261023u, 20261025u}) {
    auto photo = ictProfile(*model, seed);
    ASSERT_TRUE(photo.ok()) << photo.error().toString();
    auto r = detectProfile(photo->image);
    ASSERT_TRUE(r.ok()) << r.error().toString();
    const float hh = photo->head_height_px;
    const Landmark2D* ul = findLandmark(r->landmarks, "fdp.8.1");
    const Landmark2D* ll = findLandmark(r->landmarks, "fdp.8.2");
    const Landmark2D* pog = findLandmark(r->landmarks, "fdp.2.10");
    const Landmark2D* true_ll = findLandmark(photo->landmarks, "fdp.8.2");
    const Landmark2D* true_pog = findLandmark(photo->landmarks, "fdp.2.10");
    ASSERT_TRUE(ul && ll && pog && true_ll && true_pog) << "seed " << seed;
    EXPECT_GE(ll->confidence, 0.5f) << "seed " << seed;
    EXPECT_LT((ll->position - true_ll->position).norm(), 0.015f * hh) << "seed " << seed;
    EXPECT_LT((pog->position - true_pog->position).norm(), 0.03f * hh) << "seed " << seed;
    EXPECT_LT(ul->position.y(), ll->position.y() - 0.02f * hh) << "seed " << seed;
    EXPECT_LT(ll->position.y(), pog->position.y() - 0.02f * hh) << "seed " << seed;
  }
}
#endif

}  // namespace
}  // namespace ph
