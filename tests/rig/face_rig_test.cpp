#include "rig/face_rig.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <memory>
#include <set>

#include "tests/rig/synthetic_head.h"

namespace ph::rig {
namespace {

// Runs on the synthetic head (always) and on the derived template (when installed).
struct Case {
  TemplateHead head;
  FaceRig rig;
};

class FaceRigTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    static std::map<std::string, std::unique_ptr<Case>> cache;
    auto& c = cache[GetParam()];
    if (!c) {
      Expected<TemplateHead> h =
          GetParam() == "template" ? loadTemplateHead() : testing::syntheticHead();
      if (!h) GTEST_SKIP() << "template head not installed: " << h.error().toString();
      auto r = buildRig(*h, h->mesh);
      ASSERT_TRUE(r.ok()) << r.error().toString();
      c = std::make_unique<Case>(Case{std::move(*h), std::move(*r)});
    }
    head_ = &c->head;
    rig_ = &c->rig;
  }
  static Vec3f delta(const MorphTarget& t, int v) {
    auto it = std::lower_bound(t.vertices.begin(), t.vertices.end(), v);
    return it != t.vertices.end() && *it == v ? t.deltas[size_t(it - t.vertices.begin())]
                                              : Vec3f::Zero();
  }
  Vec3f fdpDelta(int fap, const std::string& fdp) const {
    const MorphTarget* t = rig_->target(fap);
    EXPECT_TRUE(t) << fap;
    if (!t) return Vec3f::Zero();
    const FeaturePoint* f = head_->findFeature("fdp." + fdp);
    EXPECT_TRUE(f) << fdp;
    Vec3f d = Vec3f::Zero();
    for (int k = 0; k < 3; ++k)
      if (f->point.vertices[k] >= 0) d += f->point.weights[k] * delta(*t, f->point.vertices[k]);
    return d;
  }
  std::set<int> regionSet(const std::string& name) const {
    const auto& r = head_->region(name);
    return {r.begin(), r.end()};
  }
  bool synthetic() const { return GetParam() == "synthetic"; }
  TemplateHead* head_ = nullptr;
  FaceRig* rig_ = nullptr;
};

TEST_P(FaceRigTest, EveryDeformableFapHasATarget) {
  for (int fap = 3; fap <= 68; ++fap) {
    const auto real = fapInfo(fap).realisation;
    const bool morph = real == FapRealisation::kMorph || real == FapRealisation::kJawRotation ||
                       real == FapRealisation::kLidRotation;
    const bool tongue = fap >= 43 && fap <= 47;
    if (morph && !(tongue && head_->mesh.partIndex("tongue") < 0))
      EXPECT_TRUE(rig_->target(fap)) << fapInfo(fap).name;
    else if (!morph)
      EXPECT_TRUE(rig_->channel(fap)) << fapInfo(fap).name;
  }
  // Only the tongue may be missing (the derived template has none).
  for (const auto& [fap, why] : rig_->skipped)
    if (synthetic() || fap < 43 || fap > 47) ADD_FAILURE() << fapInfo(fap).name << ": " << why;
}

TEST_P(FaceRigTest, TranslationsMoveTheirFdpPointByOneReferenceDistance) {
  for (const MorphTarget& t : rig_->targets) {
    const FapInfo& info = fapInfo(t.fap);
    if (info.realisation != FapRealisation::kMorph || directionVector(info.direction).isZero())
      continue;
    if (t.fap >= 43 && t.fap <= 46) continue;  // tongue points are derived, not annotated
    if (t.fap >= 65) continue;                 // ears move as a region
    const Vec3f d = fdpDelta(t.fap, std::string(info.fdp));
    const float expect = rig_->fapu.amount(t.fap, t.amplitude);
    // Template FDP points sit inside triangles whose corners have weights a little below 1.
    EXPECT_NEAR(d.dot(directionVector(info.direction)), expect,
                (synthetic() ? 0.02f : 0.1f) * expect)
        << info.name;
  }
}

TEST_P(FaceRigTest, CloseTopLeftEyelidMovesTheUpperLeftLidDownOverTheEye) {
  const Vec3f d = fdpDelta(19, "3.1");
  EXPECT_LT(d.y(), 0);
  EXPECT_NEAR(-d.y(), rig_->fapu.irisd0, 0.05f * rig_->fapu.irisd0);
  const MorphTarget& t = *rig_->target(19);
  const auto upper = regionSet("eyelid_upper_l");
  const auto lower = regionSet("eyelid_lower_l");
  int in_lid = 0;
  for (size_t k = 0; k < t.vertices.size(); ++k) {
    const int v = t.vertices[k];
    EXPECT_FALSE(lower.count(v)) << "moves the lower lid";
    EXPECT_GT(head_->mesh.positions()[size_t(v)].x(), 0) << "moves the right side";
    in_lid += upper.count(v);
    // Closing rotates about the eyeball centre: the lid slides over the eyeball, never into it.
    const Vec3f p0 = head_->mesh.positions()[size_t(v)] - rig_->eye_center_l;
    const Vec3f p1 = p0 + t.deltas[k];
    EXPECT_GT(p1.norm(), std::min(p0.norm(), rig_->eye_radius) - 1e-5f);
    if (p0.norm() < 1.5f * rig_->eye_radius) {
      EXPECT_GT(p1.norm(), 0.9f * p0.norm());
    }
  }
  EXPECT_GT(in_lid, 3);
  // The bottom lid closes upwards.
  EXPECT_GT(fdpDelta(21, "3.3").y(), 0);
}

TEST_P(FaceRigTest, OpenJawLowersTheChinTeethAndTongue) {
  const Vec3f d = fdpDelta(3, "2.1");
  EXPECT_LT(d.y(), 0);
  EXPECT_NEAR(-d.y(), rig_->fapu.mns0, 0.02f * rig_->fapu.mns0);
  const MorphTarget& t = *rig_->target(3);
  for (const char* part : {"teeth_lower", "tongue"})
    for (int v : head_->mesh.partVertices(part)) EXPECT_LT(delta(t, v).y(), 0) << part;
  for (int v : head_->region("lips_upper")) EXPECT_EQ(delta(t, v), Vec3f::Zero());
  for (int v : head_->mesh.partVertices("eye_l")) EXPECT_EQ(delta(t, v), Vec3f::Zero());
  EXPECT_LT(fdpDelta(3, "2.3").y(), 0);  // the lower lip goes with the jaw
}

TEST_P(FaceRigTest, StretchLeftCornerMovesOuterCornerOutward) {
  EXPECT_GT(fdpDelta(6, "2.4").x(), 0);
  EXPECT_GT(fdpDelta(6, "8.3").x(), 0);
  EXPECT_LT(fdpDelta(7, "8.4").x(), 0);  // the right corner outward is -X
}

TEST_P(FaceRigTest, LipsStaySeparate) {
  const auto upper = regionSet("lips_upper"), lower = regionSet("lips_lower");
  for (int fap : {4, 8, 9, 17, 51, 55, 56})
    for (int v : rig_->target(fap)->vertices) EXPECT_FALSE(lower.count(v)) << fapInfo(fap).name;
  for (int fap : {5, 10, 11, 16, 52, 57, 58})
    for (int v : rig_->target(fap)->vertices) EXPECT_FALSE(upper.count(v)) << fapInfo(fap).name;
  EXPECT_LT(fdpDelta(4, "2.2").y(), 0);
  EXPECT_GT(fdpDelta(5, "2.3").y(), 0);
}

TEST_P(FaceRigTest, TargetsAreRegionLimited) {
  // Skin FAPs never move the eyeballs, and no target moves more than a quarter of the head.
  const int nv = head_->mesh.numVertices();
  const auto eye_l = head_->mesh.partVertices("eye_l");
  std::set<int> eyes(eye_l.begin(), eye_l.end());
  for (int v : head_->mesh.partVertices("eye_r")) eyes.insert(v);
  for (const MorphTarget& t : rig_->targets) {
    EXPECT_LT(int(t.vertices.size()), nv / 4) << t.name;
    if (t.mesh == RigMesh::kFace)
      for (int v : t.vertices) EXPECT_FALSE(eyes.count(v)) << t.name;
    else
      for (int v : t.vertices) EXPECT_TRUE(eyes.count(v)) << t.name;
  }
  // Tongue FAPs move only the tongue.
  const auto tongue = head_->mesh.partVertices("tongue");
  const std::set<int> ts(tongue.begin(), tongue.end());
  for (int fap = 43; fap <= 47; ++fap)
    if (const MorphTarget* t = rig_->target(fap)) {
      for (int v : t->vertices) EXPECT_TRUE(ts.count(v)) << fap;
    }
}

TEST_P(FaceRigTest, LeftRightPairsAreMirrorImages) {
  int pairs = 0;
  for (const MorphTarget& l : rig_->targets) {
    std::string name = l.name;
    if (auto pos = name.find("_l_"); pos != std::string::npos)
      name.replace(pos, 3, "_r_");
    else if (pos = name.find("_lm"); pos != std::string::npos)
      name.replace(pos, 3, "_rm");
    else
      continue;
    const MorphTarget* r = rig_->target(*fapNumber(name));
    ASSERT_TRUE(r) << name;
    ++pairs;
    EXPECT_EQ(l.vertices.size(), r->vertices.size()) << l.name;
    for (size_t k = 0; k < l.vertices.size(); ++k) {
      const Vec3f m = delta(*r, head_->symmetry[size_t(l.vertices[k])]);
      const Vec3f want(-l.deltas[k].x(), l.deltas[k].y(), l.deltas[k].z());
      // The template's mirrored vertices agree to about 0.1 mm; the synthetic head's exactly.
      const float tol = synthetic() ? 1e-5f + 1e-3f * want.norm() : 2e-4f + 2e-2f * want.norm();
      EXPECT_LT((m - want).norm(), tol) << l.name << " v" << l.vertices[k];
    }
  }
  EXPECT_EQ(pairs, 20);  // every left/right morph pair (16 *_l_*, 4 *_lm*)
}

TEST_P(FaceRigTest, PoseAppliesMorphsAndNodes) {
  const auto p0 = head_->mesh.positions();
  FapVector f;
  f[3] = 512;  // half a jaw opening
  auto p = posePositions(*rig_, p0, f);
  const MorphTarget& jaw = *rig_->target(3);
  for (size_t k = 0; k < jaw.vertices.size(); ++k)
    EXPECT_LT(
        (p[size_t(jaw.vertices[k])] - p0[size_t(jaw.vertices[k])] - 0.5f * jaw.deltas[k]).norm(),
        1e-6f);
  // Head yaw +0.2 rad turns the nose tip towards the person's left (+X).
  FapVector yaw;
  yaw[49] = 20000;
  const int nose = head_->findFeature("fdp.9.3")->point.vertices[0];
  EXPECT_GT(posePositions(*rig_, p0, yaw)[size_t(nose)].x(), p0[size_t(nose)].x() + 0.005f);
  // Left eyeball yaw moves the left pupil towards +X and leaves the right eye alone.
  FapVector eye;
  eye[23] = 30000;
  const int pl = head_->findFeature("fdp.3.5")->point.vertices[0];
  const int pr = head_->findFeature("fdp.3.6")->point.vertices[0];
  const auto pe = posePositions(*rig_, p0, eye);
  EXPECT_GT(pe[size_t(pl)].x(), p0[size_t(pl)].x() + 0.002f);
  EXPECT_EQ(pe[size_t(pr)], p0[size_t(pr)]);
  // Head pitch positive looks down: the nose tip drops.
  FapVector pitch;
  pitch[48] = 20000;
  EXPECT_LT(posePositions(*rig_, p0, pitch)[size_t(nose)].y(), p0[size_t(nose)].y() - 0.005f);
}

INSTANTIATE_TEST_SUITE_P(Heads, FaceRigTest, ::testing::Values("synthetic", "template"));

TEST(FaceRig, RejectsOtherTopology) {
  TemplateHead h = testing::syntheticHead();
  Mesh other = Mesh::create({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}).value();
  EXPECT_EQ(buildRig(h, other).code(), ErrorCode::kInvalidMesh);
  RigOptions bad;
  bad.translation_amplitude = 0;
  EXPECT_EQ(buildRig(h, h.mesh, bad).code(), ErrorCode::kInvalidArgument);
}

// The influence radii are options: a wider upper-lip radius moves more skin with FAP 4, never
// less, and the FDP point still moves by the FAP amount; a bad radius is refused.
TEST(RigShape, LipRadiusWidensTheInfluenceAndIsChecked) {
  const TemplateHead head = testing::syntheticHead();
  auto base = buildRig(head, head.mesh);
  ASSERT_TRUE(base.ok()) << base.error().toString();
  RigOptions wide;
  wide.shape.lip_middle_radius = 2.0f * RigOptions().shape.lip_middle_radius;
  auto wider = buildRig(head, head.mesh, wide);
  ASSERT_TRUE(wider.ok()) << wider.error().toString();
  const MorphTarget* a = base->target(4);
  const MorphTarget* b = wider->target(4);
  ASSERT_TRUE(a && b);
  EXPECT_GT(b->vertices.size(), a->vertices.size());
  EXPECT_TRUE(std::includes(b->vertices.begin(), b->vertices.end(), a->vertices.begin(),
                            a->vertices.end()));
  // Targets of other FAP groups do not change.
  const MorphTarget* brow_a = base->target(31);
  const MorphTarget* brow_b = wider->target(31);
  ASSERT_TRUE(brow_a && brow_b);
  EXPECT_EQ(brow_a->vertices, brow_b->vertices);

  RigOptions bad;
  bad.shape.brow_radius = 0.0f;
  auto refused = buildRig(head, head.mesh, bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace ph::rig
