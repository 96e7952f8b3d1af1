// frontSkinMask on realistic front renders of ICT-FaceKit people (../shared, skipped without
// it): hair over the forehead and a full beard, against synth's per-pixel labels.
#include "landmarks/front_skin.h"

#include <gtest/gtest.h>

#include "synth/realistic.h"
#include "tests/landmarks/ict_people.h"

namespace ph {
namespace {

using landmarks_test::ictModel;
using landmarks_test::kIctDir;

// The truth's head mask (every label but background and clothing) and the share of its skin,
// hair and beard pixels that frontSkinMask calls skin.
struct SkinScore {
  double skin = 0, hair = 0, beard = 0;
};
SkinScore score(const synth::RealisticPhoto& p) {
  Raster<uint8_t> mask(p.labels.width, p.labels.height);
  for (size_t i = 0; i < mask.data.size(); ++i)
    mask.data[i] =
        p.labels.data[i] != synth::kLabelBackground && p.labels.data[i] != synth::kLabelClothing
            ? 255
            : 0;
  Landmarks2D ibug;
  for (int i = 0; i < 68; ++i) {
    const Landmark2D* l = findLandmark(p.photo.landmarks, ibugId(i));
    ibug.push_back(l ? *l : Landmark2D{ibugId(i), {0, 0}, 0});
  }
  const Raster<uint8_t> skin = frontSkinMask(p.photo.image, mask, ibug);
  SkinScore s;
  if (skin.empty()) return s;
  double n[3] = {0, 0, 0}, hit[3] = {0, 0, 0};
  for (size_t i = 0; i < skin.data.size(); ++i) {
    const uint8_t l = p.labels.data[i];
    const int k = l == synth::kLabelSkin    ? 0
                  : l == synth::kLabelHair  ? 1
                  : l == synth::kLabelBeard ? 2
                                            : -1;
    if (k < 0) continue;
    ++n[k];
    hit[k] += skin.data[i] >= 128;
  }
  s.skin = hit[0] / std::max(1.0, n[0]);
  s.hair = hit[1] / std::max(1.0, n[1]);
  s.beard = hit[2] / std::max(1.0, n[2]);
  return s;
}

// Fair and medium skin under dark and light-brown hair: the face's skin is found and the hair
// and the beard are not skin. Dark skin under brown hair (the same chromaticity within 0.04, and
// over half its lightness) is the colour rule's known limit: the hair then reads as skin, and
// the fit treats that silhouette as it does without labels.
TEST(FrontSkin, HairAndBeardAreNotSkin) {
  if (!ictModel()) GTEST_SKIP() << "no ICT-FaceKit at " << kIctDir;
  const Vec3f tones[2] = {{0.8f, 0.6f, 0.5f}, {0.45f, 0.28f, 0.18f}};
  const Vec3f hair_colours[2] = {{0.03f, 0.02f, 0.015f}, {0.25f, 0.14f, 0.06f}};
  const int cases[4][2] = {{0, 0}, {0, 1}, {1, 0}, {1, 1}};  // tone, hair colour
  for (const auto [t, h] : cases) {
    synth::IctOptions io;
    io.seed = 7 + unsigned(t + 3 * h);
    io.skin_color = tones[t];
    io.random_skin_color = false;
    auto head = synth::makeIctHead(*ictModel(), io);
    ASSERT_TRUE(head.ok());
    synth::Scenario s = synth::sampleScenario(5 + uint64_t(t + 3 * h), 0, 0);
    s.skin_color = tones[t];
    s.hair.enabled = true;
    s.hair.thickness = 0.02f;
    s.hair.front_above_brows = 0.03f;
    s.hair.color = hair_colours[h];
    s.beard.kind = synth::BeardStyle::kFull;
    s.beard.moustache = true;
    auto dressed = synth::dressHead(*head, s);
    ASSERT_TRUE(dressed.ok());
    synth::PhotoScenario p = s.front;
    p.width = 600;
    p.height = 800;
    p.greyscale = false;
    p.focal_35mm = 35;
    p.crop_factor = 1;
    p.distance_m = 0.7f;
    p.head_offset = Vec2f(0, 0);
    p.background = synth::BackgroundKind::kPlain;
    auto photo = synth::renderRealisticPhoto(*dressed, p, nullptr);
    ASSERT_TRUE(photo.ok()) << photo.error().toString();
    const SkinScore sc = score(*photo);
    EXPECT_GT(sc.skin, 0.8) << "tone " << t << " hair " << h;
    EXPECT_LT(sc.hair, 0.05) << "tone " << t << " hair " << h;
    EXPECT_LT(sc.beard, 0.2) << "tone " << t << " hair " << h;
  }
}

// Without the 68 points, or with a mask of another size, nothing is labelled.
TEST(FrontSkin, NoLandmarksNoLabels) {
  const Image img(40, 40, 3, 128);
  Raster<uint8_t> mask(40, 40);
  EXPECT_TRUE(frontSkinMask(img, mask, {}).empty());
  Landmarks2D ibug(68);
  EXPECT_TRUE(frontSkinMask(img, Raster<uint8_t>(20, 20), ibug).empty());
}

}  // namespace
}  // namespace ph
