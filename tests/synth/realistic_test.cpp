// Realistic synthetic pairs (synth/realistic.h): the sampler honours its ranges and is
// deterministic; hair hides the skull and is labelled hair, not skin; the pinhole camera sits at
// the scenario's distance with its focal length, and roll turns the face in the image.
#include "synth/realistic.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>

namespace ph::synth {
namespace {

// The environment's PHOTOHEAD_SHARED_DIR (as the benches take it) or the build's default.
const std::filesystem::path kIctDir =
    std::filesystem::path(std::getenv("PHOTOHEAD_SHARED_DIR") ? std::getenv("PHOTOHEAD_SHARED_DIR")
                                                              : PHOTOHEAD_SHARED_DIR) /
    "datasets/ict-facekit";

const IctModel* ictModel() {
  static const Expected<IctModel> model = loadIctModel(kIctDir, 2);
  return model.ok() ? &model.value() : nullptr;
}

#define REQUIRE_ICT()                                                                     \
  if (!std::filesystem::exists(kIctDir)) GTEST_SKIP() << "no ICT-FaceKit at " << kIctDir; \
  ASSERT_NE(ictModel(), nullptr)

TEST(RealisticScenario, RangesOverManySeeds) {
  int greyscale = 0, photo_backgrounds = 0, beards = 0, photos = 0;
  for (uint64_t seed = 1; seed <= 600; ++seed) {
    const Scenario s = sampleScenario(seed, 6, 10);
    ASSERT_EQ(s.expression.size(), 6u);
    for (float e : s.expression) EXPECT_TRUE(e >= 0 && e <= 1);
    EXPECT_GE(s.profile.yaw_deg, 60.0f);
    EXPECT_LE(s.profile.yaw_deg, 100.0f);
    EXPECT_LE(std::abs(s.front.yaw_deg), 8.0f);
    beards += s.beard.kind != BeardStyle::kNone;
    for (const PhotoScenario* p : {&s.front, &s.profile}) {
      ++photos;
      EXPECT_LE(std::abs(p->pitch_deg), 12.0f);
      EXPECT_LE(std::abs(p->roll_deg), 12.0f);
      EXPECT_GE(p->focal_35mm, 22.0f);
      EXPECT_LE(p->focal_35mm, 52.0f);
      EXPECT_GE(p->distance_m, 0.35f);
      EXPECT_LE(p->distance_m, 1.5f);
      const double mp = double(p->width) * p->height / 1e6;
      EXPECT_GE(mp, 0.299);
      EXPECT_LE(mp, 12.01);
      EXPECT_GE(p->jpeg_quality, 60);
      EXPECT_LE(p->jpeg_quality, 95);
      EXPECT_LT(p->background_photo, 10);
      greyscale += p->greyscale;
      photo_backgrounds += p->background == BackgroundKind::kPhoto;
    }
  }
  // "Some" greyscale photos, photographic backgrounds for about half, beards for some.
  EXPECT_GT(greyscale, photos / 30);
  EXPECT_LT(greyscale, photos / 5);
  EXPECT_GT(photo_backgrounds, photos / 3);
  EXPECT_LT(photo_backgrounds, photos * 2 / 3);
  EXPECT_GT(beards, 100);
  EXPECT_EQ(scenarioJson(sampleScenario(7, 6, 10)), scenarioJson(sampleScenario(7, 6, 10)));
  EXPECT_NE(scenarioJson(sampleScenario(7, 6, 10)), scenarioJson(sampleScenario(8, 6, 10)));
  EXPECT_EQ(sampleScenario(7, 6, 0).front.background_photo, -1);
}

// A small, plain, front-lit photo of the scenario's person.
PhotoScenario smallPhoto(const PhotoScenario& p) {
  PhotoScenario q = p;
  q.width = 360;
  q.height = 480;
  q.focal_35mm = 40;
  q.crop_factor = 1;
  q.distance_m = 0.9f;
  q.head_offset = Vec2f(0, 0);
  q.background = BackgroundKind::kPlain;
  q.greyscale = false;
  q.noise_sd = 0;
  return q;
}

TEST(RealisticPhoto, HairHidesTheSkullAndIsLabelledHair) {
  REQUIRE_ICT();
  IctOptions io;
  auto head = makeIctHead(*ictModel(), io);
  ASSERT_TRUE(head.ok());
  Scenario s = sampleScenario(3, 0, 0);
  s.hair.enabled = true;
  s.hair.thickness = 0.03f;
  s.hair.front_above_brows = 0.05f;
  s.beard.kind = BeardStyle::kFull;
  Scenario bald = s;
  bald.hair.enabled = false;
  bald.beard.kind = BeardStyle::kNone;
  auto dressed = dressHead(*head, s);
  auto undressed = dressHead(*head, bald);
  ASSERT_TRUE(dressed.ok() && undressed.ok());
  for (float yaw : {0.0f, 90.0f}) {
    PhotoScenario p = smallPhoto(yaw == 0 ? s.front : s.profile);
    p.yaw_deg = yaw;
    p.pitch_deg = p.roll_deg = 0;
    auto with = renderRealisticPhoto(*dressed, p, nullptr);
    auto without = renderRealisticPhoto(*undressed, p, nullptr);
    ASSERT_TRUE(with.ok() && without.ok());
    // A scalp point facing the camera (mid-forehead 7.5 cm above the brows from the front,
    // above the ear from the side): bald it shows skin, under 3 cm of hair it shows hair.
    Vec3f brow = Vec3f::Zero();
    for (int i = 17; i <= 26; ++i) brow += findLandmark(head->landmarks, ibugId(i))->position / 10;
    const Vec3f eye = 0.5f * (findLandmark(head->landmarks, ibugId(36))->position +
                              findLandmark(head->landmarks, ibugId(45))->position);
    const Vec3f aim = yaw == 0
                          ? brow + Vec3f(0, 0.075f, 0.0f)
                          : Vec3f(head->mesh.bounds().max().x(), eye.y() + 0.06f, eye.z() - 0.09f);
    Vec3f scalp = aim;
    float best = 1e9f;
    for (int v : head->mesh.partVertices("skin"))
      if ((head->mesh.positions()[size_t(v)] - aim).norm() < best)
        best = (head->mesh.positions()[size_t(v)] - aim).norm(),
        scalp = head->mesh.positions()[size_t(v)];
    const Vec3f px = with->photo.camera.project(scalp);
    EXPECT_EQ(with->labels.at(int(px.x()), int(px.y())), kLabelHair) << yaw;
    EXPECT_EQ(without->labels.at(int(px.x()), int(px.y())), kLabelSkin) << yaw;
    // Hair that ends 5 cm above the brows leaves them visible in the truth.
    EXPECT_NE(findLandmark(with->photo.landmarks, ibugId(yaw == 0 ? 19 : 24)), nullptr) << yaw;
    // The hair raises the silhouette by about its thickness (> 1.5 cm) at the top.
    const auto topRow = [](const Raster<uint8_t>& labels) {
      for (int y = 0; y < labels.height; ++y)
        for (int x = 0; x < labels.width; ++x)
          if (labels.at(x, y) != kLabelBackground) return y;
      return labels.height;
    };
    const float ppm = with->photo.head_height_px / head->head_height;
    EXPECT_GT(float(topRow(without->labels) - topRow(with->labels)), 0.015f * ppm) << yaw;
    // Every labelled pixel is inside the mask, hair and beard pixels exist, no skin where the
    // bald render shows background beside the head.
    int hair = 0, beard = 0;
    for (size_t i = 0; i < with->labels.data.size(); ++i) {
      if (with->labels.data[i] != kLabelBackground) EXPECT_GT(with->photo.mask.data[i], 0);
      hair += with->labels.data[i] == kLabelHair;
      beard += with->labels.data[i] == kLabelBeard;
      if (without->labels.data[i] == kLabelBackground) EXPECT_NE(with->labels.data[i], kLabelSkin);
    }
    EXPECT_GT(hair, 500) << yaw;
    EXPECT_GT(beard, 50) << yaw;
  }
}

TEST(RealisticPhoto, PinholeCameraRollAndGreyscale) {
  REQUIRE_ICT();
  auto head = makeIctHead(*ictModel(), IctOptions{});
  ASSERT_TRUE(head.ok());
  const Scenario s = sampleScenario(11, 0, 0);
  auto dressed = dressHead(*head, s);
  ASSERT_TRUE(dressed.ok());
  PhotoScenario p = smallPhoto(s.front);
  p.yaw_deg = p.pitch_deg = p.roll_deg = 0;
  auto straight = renderRealisticPhoto(*dressed, p, nullptr);
  p.roll_deg = 10;
  p.greyscale = true;
  auto rolled = renderRealisticPhoto(*dressed, p, nullptr);
  ASSERT_TRUE(straight.ok() && rolled.ok());
  EXPECT_EQ(rolled->photo.image.channels, 1);
  EXPECT_EQ(straight->photo.image.channels, 3);
  const Camera& cam = rolled->photo.camera;
  EXPECT_EQ(cam.projection, Projection::kPinhole);
  EXPECT_NEAR(cam.fx, Camera::focalPixelsFrom35mm(40, 360, 480), 1e-3f);
  // The camera is the scenario's distance from the head's centre (the orbit target).
  const Vec3f centre(findLandmark(head->landmarks, fdpId(9, 3))->position.x(),
                     0.5f * (findLandmark(head->landmarks, fdpId(11, 4))->position.y() +
                             findLandmark(head->landmarks, fdpId(2, 1))->position.y()),
                     0.5f * (findLandmark(head->landmarks, fdpId(9, 3))->position.z() +
                             findLandmark(head->landmarks, fdpId(11, 6))->position.z()));
  EXPECT_NEAR((cam.position() - centre).norm(), 0.9f, 1e-3f);
  // Visible truth landmarks are the projections of the 3D points (jaw points excepted: they
  // follow the outline), and roll turns the nose-bridge-to-chin line by the roll angle.
  for (const Landmark2D& l : rolled->photo.landmarks) {
    const auto ib = ibugIndex(l.id);
    if (ib && *ib <= 16) continue;
    const Vec3f q = cam.project(findLandmark(head->landmarks, l.id)->position);
    EXPECT_NEAR((q.head<2>() - l.position).norm(), 0.0f, 1e-3f) << l.id;
  }
  const auto angle = [&](const SynthPhoto& ph) {
    const Vec2f a =
        ph.camera.project(findLandmark(head->landmarks, ibugId(27))->position).head<2>();
    const Vec2f b = ph.camera.project(findLandmark(head->landmarks, ibugId(8))->position).head<2>();
    return std::atan2(b.x() - a.x(), b.y() - a.y()) * 180.0f / std::numbers::pi_v<float>;
  };
  EXPECT_NEAR(std::abs(angle(rolled->photo) - angle(straight->photo)), 10.0f, 0.5f);
}

}  // namespace
}  // namespace ph::synth
