// detectProfile on realistic renders of ICT-FaceKit people (../shared, skipped without it):
// clutter, many hair strands, a pinhole camera, the profile turned 60 to 100 degrees. Ground
// truth: synth's mask, the same render without strands (which pixels are hair) and its yaw.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "landmarks/profile_landmarks.h"
#include "synth/synth.h"
#include "tests/landmarks/ict_people.h"

namespace ph {
namespace {

using landmarks_test::ictModel;
using landmarks_test::kIctDir;

struct Scene {
  synth::SynthPhoto photo, bald;  // with strands, and the same render without
};

Scene render(unsigned seed, float yaw, int strands, bool cluttered) {
  synth::IctOptions io;
  io.seed = seed;
  auto head = synth::makeIctHead(*ictModel(), io);
  EXPECT_TRUE(head.ok());
  synth::PhotoOptions po;
  po.width = 600;
  po.height = 800;
  po.yaw_deg = yaw;
  po.projection = Projection::kPinhole;
  po.focal_35mm = 26.0f;  // a phone's main lens, the head near
  po.background = cluttered ? synth::Background::kCluttered : synth::Background::kPlain;
  po.hair_strands = strands;
  po.seed = seed;
  Scene s;
  auto photo = synth::renderPhoto(*head, po);
  po.hair_strands = 0;
  auto bald = synth::renderPhoto(*head, po);
  EXPECT_TRUE(photo.ok() && bald.ok());
  if (photo.ok() && bald.ok()) {
    s.photo = std::move(*photo);
    s.bald = std::move(*bald);
  }
  return s;
}

bool isHair(const Scene& s, size_t i) {
  int diff = 0;
  for (size_t c = 0; c < 3; ++c)
    diff = std::max(
        diff, std::abs(int(s.photo.image.pixels[3 * i + c]) - int(s.bald.image.pixels[3 * i + c])));
  return s.bald.mask.data[i] < 128 || diff > 40;  // a strand drawn there
}

// Over clutter with 200 strands, the head mask matches synth's (IoU > 0.9), hair pixels in it
// are labelled not-skin (>= 95%) and the bald head's pixels skin (>= 90%); the top of the skull,
// on hair, drops below the pipeline's 0.5 confidence cut, and the nose tip's outline point is
// skin. Without strands nearly all of the outline is skin.
TEST(ProfileRealisticTest, HairIsLabelledAndKeptOffTheSkull) {
  if (!ictModel()) GTEST_SKIP() << "no ICT-FaceKit at " << kIctDir;
  for (unsigned seed = 41; seed < 44; ++seed) {
    const Scene s = render(seed, 80.0f, 200, true);
    auto r = detectProfile(s.photo.image);
    ASSERT_TRUE(r.ok()) << r.error().toString() << " seed " << seed;
    double inter = 0, uni = 0, hair = 0, hair_ok = 0, skin = 0, skin_ok = 0;
    for (size_t i = 0; i < r->mask.data.size(); ++i) {
      const bool a = s.photo.mask.data[i] >= 128, b = r->mask.data[i] >= 128;
      inter += a && b;
      uni += a || b;
      if (!(a && b)) continue;
      const bool labelled_skin = r->skin_mask.data[i] >= 128;
      if (isHair(s, i)) {
        ++hair;
        hair_ok += !labelled_skin;
      } else {
        ++skin;
        skin_ok += labelled_skin;
      }
    }
    EXPECT_GT(inter / uni, 0.9) << "seed " << seed;
    ASSERT_GT(hair, 0);
    EXPECT_GE(hair_ok / hair, 0.95) << "seed " << seed;
    EXPECT_GE(skin_ok / skin, 0.9) << "seed " << seed;
    const Landmark2D* top = findLandmark(r->landmarks, "fdp.11.4");
    ASSERT_NE(top, nullptr);
    EXPECT_LT(top->confidence, 0.5f) << "seed " << seed;
    ASSERT_EQ(r->outline.size(), r->outline_labels.size());
    // The outline point nearest the true nose tip is skin.
    const Landmark2D* tip = findLandmark(s.photo.landmarks, "fdp.9.3");
    ASSERT_NE(tip, nullptr);
    size_t nearest = 0;
    for (size_t k = 0; k < r->outline.size(); ++k)
      if ((r->outline[k] - tip->position).norm() < (r->outline[nearest] - tip->position).norm())
        nearest = k;
    EXPECT_EQ(r->outline_labels[nearest], OutlineLabel::kSkin) << "seed " << seed;

    // Without strands nearly all of the outline is skin (a bar of clutter joined to the crown
    // is not).
    auto rb = detectProfile(s.bald.image);
    ASSERT_TRUE(rb.ok()) << rb.error().toString();
    const auto skin_points =
        std::count(rb->outline_labels.begin(), rb->outline_labels.end(), OutlineLabel::kSkin);
    EXPECT_GE(double(skin_points), 0.9 * double(rb->outline_labels.size())) << "seed " << seed;
  }
}

// Profiles turned 60 to 100 degrees are profiles: no WRONG_VIEW, facing found; where the eye is
// seen (3 of 10 at 800 rows through a 26 mm lens) the yaw estimate lies within 15 degrees.
TEST(ProfileRealisticTest, SixtyToHundredDegreesAreProfilesWithTheirYaw) {
  if (!ictModel()) GTEST_SKIP() << "no ICT-FaceKit at " << kIctDir;
  int estimated = 0, photos = 0;
  for (unsigned seed = 51; seed < 53; ++seed)
    for (const float yaw : {60.0f, 70.0f, 80.0f, 90.0f, 100.0f}) {
      const Scene s = render(seed, yaw, 0, false);
      auto r = detectProfile(s.photo.image);
      ++photos;
      ASSERT_TRUE(r.ok()) << r.error().toString() << " seed " << seed << " yaw " << yaw;
      EXPECT_TRUE(r->facing_left) << "seed " << seed << " yaw " << yaw;
      if (r->yaw_confidence <= 0) continue;
      ++estimated;
      EXPECT_NEAR(r->yaw_deg, yaw, 15.0f) << "seed " << seed;
    }
  EXPECT_GE(estimated, 3) << "of " << photos;
}

// Share of the true head mask `truth` the detected `mask` covers, over their union (IoU).
double maskIou(const Raster<uint8_t>& truth, const Raster<uint8_t>& mask) {
  double inter = 0, uni = 0;
  for (size_t i = 0; i < truth.data.size(); ++i) {
    const bool a = truth.data[i] >= 128, b = mask.data[i] >= 128;
    inter += a && b;
    uni += a || b;
  }
  return uni > 0 ? inter / uni : 0.0;
}

// The true nose tip's distance to the detected one, in head heights.
double noseTipError(const synth::SynthPhoto& truth, const ProfileResult& r) {
  const Landmark2D* t = findLandmark(truth.landmarks, "fdp.9.3");
  const Landmark2D* d = findLandmark(r.landmarks, "fdp.9.3");
  if (t == nullptr || d == nullptr) return 1e9;
  return (t->position - d->position).norm() / truth.head_height_px;
}

// A green-yellow colour cast (light through foliage, a camera balanced for daylight: red at
// 0.85 and blue at 0.7 of green) moves dark and brown faces' hue past the first read's skin box:
// NO_HEAD without the second read; with it the head is read (IoU against synth's mask over 0.9,
// the nose tip within 3% of the head height).
TEST(ProfileRealisticTest, FacesUnderAColourCastAreReadByTheWideSkinBounds) {
  if (!ictModel()) GTEST_SKIP() << "no ICT-FaceKit at " << kIctDir;
  for (const Vec3f& skin : {Vec3f(0.12f, 0.06f, 0.04f), Vec3f(0.26f, 0.15f, 0.09f)}) {
    synth::IctOptions io;
    io.seed = 71;
    io.random_skin_color = false;
    io.skin_color = skin;  // linear: the realistic bench's darkest tones
    auto head = synth::makeIctHead(*ictModel(), io);
    ASSERT_TRUE(head.ok());
    synth::PhotoOptions po;
    po.width = 600;
    po.height = 800;
    po.yaw_deg = 85.0f;
    po.projection = Projection::kPinhole;
    po.focal_35mm = 26.0f;
    po.background_color = Vec3f(0.3f, 0.45f, 0.7f);  // sky blue
    po.ambient = 0.25f;
    po.diffuse = 0.5f;
    auto photo = synth::renderPhoto(*head, po);
    ASSERT_TRUE(photo.ok());
    const std::array<float, 3> gain = {0.85f, 1.0f, 0.7f};
    for (size_t i = 0; i < photo->image.pixels.size(); ++i)
      photo->image.pixels[i] = uint8_t(std::lround(gain[i % 3] * photo->image.pixels[i]));
    ProfileOptions narrow;
    narrow.retry_wide_skin = false;
    auto before = detectProfile(photo->image, narrow);
    ASSERT_FALSE(before.ok()) << "skin " << skin.x();
    EXPECT_EQ(before.error().code, ErrorCode::kNoHead);
    auto r = detectProfile(photo->image);
    ASSERT_TRUE(r.ok()) << r.error().toString() << " skin " << skin.x();
    EXPECT_TRUE(r->facing_left);
    EXPECT_GT(maskIou(photo->mask, r->mask), 0.9) << "skin " << skin.x();
    EXPECT_LT(noseTipError(*photo, *r), 0.03) << "skin " << skin.x();
  }
}

// Photos without a head stay NO_HEAD through the second read: clutter, and plain walls of a
// skin-like, a grey and a dark colour (the skin-like wall once threw in GrabCut: a core over the
// whole image left it no background); with a small skin-coloured cup on them, NO_HEAD or
// WRONG_VIEW.
TEST(ProfileRealisticTest, PhotosWithoutAHeadStayNoHead) {
  synth::PhotoOptions po;
  po.width = 1200;
  po.height = 800;
  for (int k = 0; k < 4; ++k) {
    po.background = k == 0 ? synth::Background::kCluttered : synth::Background::kPlain;
    po.background_color = k == 1   ? Vec3f(0.85f, 0.62f, 0.48f)
                          : k == 2 ? Vec3f(0.6f, 0.6f, 0.6f)
                                   : Vec3f(0.2f, 0.12f, 0.08f);
    po.seed = 80 + unsigned(k);
    auto bg = synth::renderBackground(po);
    ASSERT_TRUE(bg.ok());
    auto r = detectProfile(*bg);
    ASSERT_FALSE(r.ok()) << "background " << k;
    EXPECT_EQ(r.error().code, ErrorCode::kNoHead) << "background " << k;
    // A small skin-coloured cup with its handle (a body 10% of the rows high, shaded across).
    Image cup = *bg;
    const int x0 = 700, y0 = 500, w = 60, h = 80;
    for (int y = y0 - 12; y < y0 + h + 12; ++y)
      for (int x = x0 - 4; x < x0 + w + 40; ++x) {
        const float hx = float(x - (x0 + w)), hy = float(y - (y0 + h / 2));
        const float ring = std::sqrt(hx * hx + hy * hy);
        const bool body = x >= x0 && x < x0 + w && y >= y0 && y < y0 + h;
        if (!body && !(x >= x0 + w && ring > 22 && ring < 32)) continue;
        const float shade = 0.75f + 0.25f * std::sin(3.14159f * float(x - x0) / float(w + 40));
        const float c[3] = {0.93f, 0.72f, 0.58f};
        for (int ch = 0; ch < 3; ++ch)
          cup.pixels[(size_t(y) * size_t(cup.width) + size_t(x)) * 3 + size_t(ch)] =
              uint8_t(std::lround(255 * shade * c[ch]));
      }
    auto rc = detectProfile(cup);
    ASSERT_FALSE(rc.ok()) << "cup on background " << k;
    EXPECT_TRUE(rc.error().code == ErrorCode::kNoHead || rc.error().code == ErrorCode::kWrongView)
        << "cup on background " << k << ": " << rc.error().toString();
  }
}

}  // namespace
}  // namespace ph
