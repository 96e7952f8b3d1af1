// Ground truth of the synthetic photos: landmarks on the rendered face, the profile nose tip
// on the silhouette, determinism, and the ICT identity blend.
#include "synth/synth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "head/template_head.h"

namespace ph::synth {
namespace {

const std::filesystem::path kIctDir =
    std::filesystem::path(PHOTOHEAD_SHARED_DIR) / "datasets/ict-facekit";

// The ICT model is slow to parse; load it once per test binary (2 identities).
const IctModel* ictModel() {
  static const Expected<IctModel> model = loadIctModel(kIctDir, 2);
  return model.ok() ? &model.value() : nullptr;
}

const TemplateHead* templateHead() {
  static const Expected<TemplateHead> head = loadTemplateHead();
  return head.ok() && head->ibug.size() == 68 ? &head.value() : nullptr;
}

#define REQUIRE_ICT()                                                                     \
  if (!std::filesystem::exists(kIctDir)) GTEST_SKIP() << "no ICT-FaceKit at " << kIctDir; \
  ASSERT_NE(ictModel(), nullptr)

#define REQUIRE_TEMPLATE() \
  if (!templateHead()) GTEST_SKIP() << "template head with 68 iBUG annotations not installed"

float maskAt(const Raster<uint8_t>& m, const Vec2f& p) {
  const int x = int(std::floor(p.x())), y = int(std::floor(p.y()));
  return m.contains(x, y) ? m.at(x, y) : 0;
}

// Distance in pixels from p to the nearest mask boundary pixel (a covered pixel with an empty
// 4-neighbour), searched in a window.
float distanceToBoundary(const Raster<uint8_t>& m, const Vec2f& p, int radius) {
  float best = INFINITY;
  const int cx = int(std::floor(p.x())), cy = int(std::floor(p.y()));
  for (int y = cy - radius; y <= cy + radius; ++y)
    for (int x = cx - radius; x <= cx + radius; ++x) {
      if (!m.contains(x, y) || m.at(x, y) < 128) continue;
      bool edge = false;
      for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}})
        edge |= !m.contains(x + dx, y + dy) || m.at(x + dx, y + dy) < 128;
      if (edge) best = std::min(best, (Vec2f(x + 0.5f, y + 0.5f) - p).norm());
    }
  return best;
}

PhotoOptions smallPhoto(float yaw) {
  PhotoOptions o;
  o.width = 240;
  o.height = 300;
  o.yaw_deg = yaw;
  o.supersample = 1;
  return o;
}

void expectFrontOnFace(const SynthHead& head) {
  auto photo = renderPhoto(head, smallPhoto(0));
  ASSERT_TRUE(photo.ok()) << photo.error().toString();
  int ibug = 0;
  for (const Landmark2D& l : photo->landmarks) {
    if (!ibugIndex(l.id)) continue;
    ++ibug;
    EXPECT_GT(maskAt(photo->mask, l.position), 0) << l.id << " at " << l.position.transpose();
  }
  EXPECT_EQ(ibug, 68);
  // Jaw points follow the visible contour: outward of (or at) their fixed vertices, descending
  // from 0 to the chin (8) and rising again to 16, left-right balanced about the chin.
  auto at = [&](int i) {
    const Landmark2D* l = findLandmark(photo->landmarks, ibugId(i));
    EXPECT_NE(l, nullptr) << i;
    return l ? l->position : Vec2f(0, 0);
  };
  for (int i = 0; i < 8; ++i) EXPECT_LT(at(i).y(), at(i + 1).y() + 1.0f) << i;
  for (int i = 8; i < 16; ++i) EXPECT_GT(at(i).y(), at(i + 1).y() - 1.0f) << i;
  EXPECT_LT(std::abs(at(0).x() + at(16).x() - 2 * at(8).x()), 0.08f * (at(16).x() - at(0).x()));
  EXPECT_NEAR(photo->head_height_px, 0.55f * 300, 2.0f);
}

void expectProfileOnSilhouette(const SynthHead& head) {
  auto photo = renderPhoto(head, smallPhoto(90));
  ASSERT_TRUE(photo.ok()) << photo.error().toString();
  for (const char* id :
       {"fdp.9.3", "profile.nasion", "fdp.8.1", "fdp.8.2", "fdp.2.10", "fdp.11.4", "fdp.11.6"}) {
    const Landmark2D* l = findLandmark(photo->landmarks, id);
    ASSERT_NE(l, nullptr) << id;
    EXPECT_LT(distanceToBoundary(photo->mask, l->position, 6), 2.0f) << id;
  }
  // yaw +90 looks from the person's left: the face points to the image's left, so the nose
  // tip is the leftmost silhouette pixel of the face rows.
  const Landmark2D* tip = findLandmark(photo->landmarks, "fdp.9.3");
  const Landmark2D* top = findLandmark(photo->landmarks, "fdp.11.4");
  const Landmark2D* men = findLandmark(photo->landmarks, "fdp.2.1");
  ASSERT_TRUE(tip && top && men);
  int min_x = 1 << 30;
  for (int y = int(top->position.y()); y <= int(men->position.y()); ++y)
    for (int x = 0; x < photo->mask.width; ++x)
      if (photo->mask.at(x, y) >= 128) {
        min_x = std::min(min_x, x);
        break;
      }
  EXPECT_NEAR(tip->position.x(), min_x, 1.5f);
  // The person's right-side points are hidden.
  EXPECT_EQ(findLandmark(photo->landmarks, "ibug.36"), nullptr);
  EXPECT_NE(findLandmark(photo->landmarks, "ibug.45"), nullptr);
}

TEST(IctTest, IdentityBlendSumsDeltas) {
  REQUIRE_ICT();
  const IctModel& model = *ictModel();
  ASSERT_EQ(model.identities.size(), 2u);
  ASSERT_EQ(model.ibug_vertices.size(), 68u);
  std::vector<float> w;
  IctOptions io;
  io.seed = 7;
  auto head = makeIctHead(model, io, &w);
  ASSERT_TRUE(head.ok()) << head.error().toString();
  ASSERT_EQ(w.size(), 2u);
  // Independent check against the raw files, in centimetres.
  auto neutral = readMesh(kIctDir / "generic_neutral_mesh.obj");
  auto id0 = readMesh(kIctDir / "identity000.obj");
  auto id1 = readMesh(kIctDir / "identity001.obj");
  ASSERT_TRUE(neutral.ok() && id0.ok() && id1.ok());
  for (int v : {0, 1225, 5000, 10000, 11247}) {
    const Vec3f n = neutral->positions()[size_t(v)];
    const Vec3f expected_cm =
        n + w[0] * (id0->positions()[size_t(v)] - n) + w[1] * (id1->positions()[size_t(v)] - n);
    EXPECT_LT((head->mesh.positions()[size_t(v)] - 0.01f * expected_cm).norm(), 1e-5f) << v;
  }
  EXPECT_GT(head->head_height, 0.17f);
  EXPECT_LT(head->head_height, 0.32f);
  // Same seed, same weights.
  std::vector<float> w2;
  auto again = makeIctHead(model, io, &w2);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(w, w2);
}

TEST(IctTest, MidlineLandmarksAreAnatomicallyOrdered) {
  REQUIRE_ICT();
  auto head = makeIctHead(*ictModel(), IctOptions{});
  ASSERT_TRUE(head.ok());
  auto y = [&](const char* id) {
    const Landmark3D* l = findLandmark(head->landmarks, id);
    EXPECT_NE(l, nullptr) << id;
    return l ? l->position.y() : 0.0f;
  };
  auto z = [&](const char* id) {
    const Landmark3D* l = findLandmark(head->landmarks, id);
    return l ? l->position.z() : 0.0f;
  };
  EXPECT_GT(y("fdp.11.4"), y("profile.glabella"));
  EXPECT_GT(y("profile.glabella"), y("profile.nasion"));
  EXPECT_GT(y("profile.nasion"), y("fdp.9.3"));
  EXPECT_GT(y("fdp.9.3"), y("profile.subnasale"));
  EXPECT_GT(y("profile.subnasale"), y("fdp.8.1"));
  EXPECT_GT(y("fdp.8.1"), y("profile.stomion"));
  EXPECT_GT(y("profile.stomion"), y("fdp.8.2"));
  EXPECT_GT(y("fdp.8.2"), y("fdp.2.10"));
  EXPECT_GT(y("fdp.2.10"), y("fdp.2.1"));
  EXPECT_GT(z("fdp.9.3"), z("profile.nasion") + 0.01f);
  EXPECT_GT(z("fdp.9.3"), z("profile.subnasale") + 0.01f);
  EXPECT_LT(z("fdp.11.6"), z("fdp.9.3") - 0.15f);
}

TEST(IctTest, FrontLandmarksOnTheFace) {
  REQUIRE_ICT();
  auto head = makeIctHead(*ictModel(), IctOptions{});
  ASSERT_TRUE(head.ok());
  expectFrontOnFace(*head);
}

TEST(IctTest, ProfileLandmarksOnTheSilhouette) {
  REQUIRE_ICT();
  auto head = makeIctHead(*ictModel(), IctOptions{});
  ASSERT_TRUE(head.ok());
  expectProfileOnSilhouette(*head);
}

TEST(SynthPhotoTest, DeterministicForASeed) {
  REQUIRE_ICT();
  auto head = makeIctHead(*ictModel(), IctOptions{});
  ASSERT_TRUE(head.ok());
  PhotoOptions o = smallPhoto(90);
  o.background = Background::kCluttered;
  o.hair_strands = 20;
  o.seed = 3;
  auto a = renderPhoto(*head, o), b = renderPhoto(*head, o);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->image.pixels, b->image.pixels);
  EXPECT_EQ(a->mask.data, b->mask.data);
  o.seed = 4;
  auto c = renderPhoto(*head, o);
  ASSERT_TRUE(c.ok());
  EXPECT_NE(a->image.pixels, c->image.pixels);
  // Strands join the mask: more covered pixels than the bare head.
  o.hair_strands = 0;
  auto bare = renderPhoto(*head, o);
  ASSERT_TRUE(bare.ok());
  size_t with = 0, without = 0;
  for (size_t i = 0; i < a->mask.data.size(); ++i) {
    with += a->mask.data[i] >= 128;
    without += bare->mask.data[i] >= 128;
  }
  EXPECT_GT(with, without);
}

TEST(SynthPhotoTest, WritesAndReadsGroundTruth) {
  REQUIRE_ICT();
  auto head = makeIctHead(*ictModel(), IctOptions{});
  ASSERT_TRUE(head.ok());
  auto photo = renderPhoto(*head, smallPhoto(90));
  ASSERT_TRUE(photo.ok());
  const auto dir = std::filesystem::temp_directory_path() / "photohead_synth_test";
  ASSERT_TRUE(writePhoto(*photo, dir, "profile", "png", "ict").ok());
  auto back = readGroundTruthLandmarks(dir / "profile.json");
  ASSERT_TRUE(back.ok()) << back.error().toString();
  ASSERT_EQ(back->size(), photo->landmarks.size());
  for (size_t i = 0; i < back->size(); ++i) {
    EXPECT_EQ((*back)[i].id, photo->landmarks[i].id);
    EXPECT_LT(((*back)[i].position - photo->landmarks[i].position).norm(), 1e-3f);
  }
  auto img = readImage(dir / "profile.png");
  ASSERT_TRUE(img.ok());
  EXPECT_EQ(img->pixels, photo->image.pixels);
  std::filesystem::remove_all(dir);
}

TEST(SynthPhotoTest, RejectsBadOptions) {
  PhotoOptions o;
  o.width = 4;
  EXPECT_EQ(o.check().code(), ErrorCode::kInvalidArgument);
  DeformOptions d;
  d.bump_radius = 0;
  EXPECT_EQ(d.check().code(), ErrorCode::kInvalidArgument);
}

TEST(TemplateSynthTest, DeformationIsSmoothAndSeeded) {
  REQUIRE_TEMPLATE();
  DeformOptions d;
  d.seed = 5;
  auto a = makeTemplateHead(*templateHead(), d), b = makeTemplateHead(*templateHead(), d);
  ASSERT_TRUE(a.ok() && b.ok()) << (a.ok() ? "" : a.error().toString());
  EXPECT_TRUE(std::equal(a->mesh.positions().begin(), a->mesh.positions().end(),
                         b->mesh.positions().begin()));
  // Neighbouring vertices move alike: the displacement field is smooth.
  const auto p0 = templateHead()->mesh.positions();
  const auto p1 = a->mesh.positions();
  const auto nbrs = templateHead()->mesh.vertexNeighbors();
  float max_rel = 0;
  for (size_t v = 0; v < p0.size(); v += 7)
    for (int u : nbrs[v]) {
      const float e0 = (p0[v] - p0[size_t(u)]).norm();
      if (e0 < 1e-5f) continue;
      const float e1 = (p1[v] - p1[size_t(u)]).norm();
      max_rel = std::max(max_rel, std::abs(e1 - e0) / e0);
    }
  EXPECT_LT(max_rel, 0.35f);
  EXPECT_GT(a->head_height, 0.15f);
}

TEST(TemplateSynthTest, FrontLandmarksOnTheFace) {
  REQUIRE_TEMPLATE();
  auto head = makeTemplateHead(*templateHead(), DeformOptions{});
  ASSERT_TRUE(head.ok()) << head.error().toString();
  expectFrontOnFace(*head);
}

TEST(TemplateSynthTest, ProfileLandmarksOnTheSilhouette) {
  REQUIRE_TEMPLATE();
  auto head = makeTemplateHead(*templateHead(), DeformOptions{});
  ASSERT_TRUE(head.ok()) << head.error().toString();
  expectProfileOnSilhouette(*head);
}

}  // namespace
}  // namespace ph::synth
