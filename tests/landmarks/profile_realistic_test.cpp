// detectProfile on realistic renders of ICT-FaceKit people (../shared, skipped without it):
// clutter, many hair strands, a pinhole camera, the profile turned 60 to 100 degrees. Ground
// truth: synth's mask, the same render without strands (which pixels are hair) and its yaw.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "landmarks/profile_landmarks.h"
#include "synth/synth.h"

namespace ph {
namespace {

// ../shared, or $PHOTOHEAD_SHARED_DIR (a worktree beside the lead's checkout has no ../shared).
const std::filesystem::path kIctDir =
    std::filesystem::path(std::getenv("PHOTOHEAD_SHARED_DIR") ? std::getenv("PHOTOHEAD_SHARED_DIR")
                                                              : PHOTOHEAD_SHARED_DIR) /
    "datasets/ict-facekit";

const synth::IctModel* ictModel() {
  static const Expected<synth::IctModel> model = [] {
    if (!std::filesystem::exists(kIctDir / "generic_neutral_mesh.obj"))
      return Expected<synth::IctModel>(makeError(ErrorCode::kNotFound, "no ICT-FaceKit"));
    return synth::loadIctModel(kIctDir, 30);
  }();
  return model.ok() ? &*model : nullptr;
}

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

}  // namespace
}  // namespace ph
