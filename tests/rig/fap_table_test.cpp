#include "rig/fap_table.h"

#include <gtest/gtest.h>

#include <set>

#include "rig/fapu.h"

namespace ph::rig {
namespace {

TEST(FapTable, SixtyEightUniqueNumberedFaps) {
  const auto& t = fapTable();
  std::set<std::string_view> names;
  for (int i = 0; i < kNumFaps; ++i) {
    EXPECT_EQ(t[size_t(i)].number, i + 1);
    names.insert(t[size_t(i)].name);
    EXPECT_EQ(fapNumber(t[size_t(i)].name), i + 1);
  }
  EXPECT_EQ(names.size(), 68u);
  EXPECT_FALSE(fapNumber("no_such_fap"));
}

TEST(FapTable, MpegNumberingVisemeIsOneExpressionIsTwo) {
  EXPECT_EQ(fapInfo(1).name, "viseme");
  EXPECT_EQ(fapInfo(2).name, "expression");
  EXPECT_EQ(fapInfo(3).name, "open_jaw");
  EXPECT_EQ(fapInfo(68).name, "pull_r_ear");
}

TEST(FapTable, KnownStandardFacts) {
  // Spot checks against ISO/IEC 14496-2 Annex C.
  EXPECT_EQ(fapInfo(3).unit, FapUnit::kMNS);
  EXPECT_FALSE(fapInfo(3).bidirectional);
  EXPECT_EQ(fapInfo(3).direction, FapDirection::kDown);
  EXPECT_EQ(fapInfo(3).fdp, "2.1");
  EXPECT_EQ(fapInfo(6).unit, FapUnit::kMW);
  EXPECT_EQ(fapInfo(6).direction, FapDirection::kLeft);
  EXPECT_EQ(fapInfo(19).unit, FapUnit::kIRISD);
  EXPECT_EQ(fapInfo(19).fdp, "3.1");
  EXPECT_EQ(fapInfo(23).unit, FapUnit::kAU);
  EXPECT_EQ(fapInfo(37).direction, FapDirection::kRight);  // squeeze_l towards the midline
  EXPECT_EQ(fapInfo(53).fdp, "8.3");
  EXPECT_EQ(fapInfo(64).fdp, "9.3");
  EXPECT_EQ(fdpLandmarkId(fapInfo(18)), "fdp.2.10");
}

TEST(FapTable, LeftRightPairsMirror) {
  // Every *_l_* FAP has a *_r_* partner with the same unit and a mirrored direction.
  for (const FapInfo& f : fapTable()) {
    std::string n(f.name);
    const auto p = n.find("_l_");
    if (p == std::string::npos) continue;
    std::string r = n;
    r.replace(p, 3, "_r_");
    auto rn = fapNumber(r);
    ASSERT_TRUE(rn) << n;
    const FapInfo& g = fapInfo(*rn);
    EXPECT_EQ(f.unit, g.unit) << n;
    const Vec3f d = directionVector(f.direction), e = directionVector(g.direction);
    if (f.name.find("eyeball") == std::string_view::npos) {  // eyeball yaw: both "left"
      EXPECT_TRUE(d.isApprox(Vec3f(-e.x(), e.y(), e.z())) || d.isZero()) << n;
    }
  }
}

TEST(Fapu, FromFdpPoints) {
  Landmarks3D l = {
      {"fdp.3.5", {0.031f, 0.03f, 0.08f}},     {"fdp.3.6", {-0.031f, 0.03f, 0.08f}},
      {"fdp.3.1", {0.031f, 0.0355f, 0.085f}},  {"fdp.3.3", {0.031f, 0.0245f, 0.085f}},
      {"fdp.3.2", {-0.031f, 0.0355f, 0.085f}}, {"fdp.3.4", {-0.031f, 0.0245f, 0.085f}},
      {"fdp.9.15", {0.0f, 0.0f, 0.1f}},        {"fdp.2.2", {0.0f, -0.016f, 0.095f}},
      {"fdp.8.3", {0.025f, -0.02f, 0.08f}},    {"fdp.8.4", {-0.025f, -0.02f, 0.08f}},
  };
  auto f = computeFapu(l);
  ASSERT_TRUE(f.ok()) << f.error().toString();
  EXPECT_NEAR(f->es0, 0.062f, 1e-6f);
  EXPECT_NEAR(f->irisd0, 0.011f, 1e-6f);
  EXPECT_NEAR(f->ens0, 0.03f, 1e-6f);
  EXPECT_NEAR(f->mns0, 0.016f, 1e-6f);
  EXPECT_NEAR(f->mw0, 0.05f, 1e-6f);
  EXPECT_NEAR(f->unitSize(FapUnit::kMNS), 0.016f / 1024, 1e-9f);
  EXPECT_FLOAT_EQ(f->unitSize(FapUnit::kAU), 1e-5f);
  EXPECT_NEAR(f->amount(3, 1024), 0.016f, 1e-7f);
  l.erase(l.begin() + 6);  // no nose bottom
  EXPECT_EQ(computeFapu(l).code(), ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace ph::rig
