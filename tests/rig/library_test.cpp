#include "rig/library.h"

#include <gtest/gtest.h>

#include <set>

namespace ph::rig {
namespace {

FapVector ramp(float scale) {
  FapVector f;
  for (int i = kFirstLowLevelFap; i <= kNumFaps; ++i) f[i] = scale * float(i);
  return f;
}

TEST(Blend, VisemeFormula) {
  const FapVector v1 = ramp(1), v2 = ramp(-2);
  const FapVector r = blendVisemes(v1, v2, 75);
  for (int i = kFirstLowLevelFap; i <= kNumFaps; ++i)
    EXPECT_FLOAT_EQ(r[i], (v1[i] * 75 + v2[i] * 25) / 100) << i;
  EXPECT_EQ(blendVisemes(v1, v2, 100).v, v1.v);
  EXPECT_EQ(blendVisemes(v1, v2, 0).v, v2.v);
}

TEST(Blend, ExpressionFormula) {
  const auto& e = basicExpressions();
  const FapVector half = blendExpressions(e[1].faps, 50, e[6].faps, 50);  // joy + surprise
  for (int i = kFirstLowLevelFap; i <= kNumFaps; ++i)
    EXPECT_FLOAT_EQ(half[i], (e[1].faps[i] * 50 + e[6].faps[i] * 50) / 100);
  // Paper example: e1 = E3 (anger), e2 = E0, s1 = 100 is pure anger.
  EXPECT_EQ(blendExpressions(e[3].faps, 100, e[0].faps, 0).v, e[3].faps.v);
}

TEST(Library, SilenceAndNeutralAreZero) {
  EXPECT_TRUE(chineseVisemes()[0].faps.isZero());
  EXPECT_TRUE(mpeg4Visemes()[0].faps.isZero());
  EXPECT_TRUE(basicExpressions()[0].faps.isZero());
  for (int i = 1; i < kNumChineseVisemes; ++i)
    EXPECT_FALSE(chineseVisemes()[size_t(i)].faps.isZero());
  for (int i = 1; i < kNumExpressions; ++i)
    EXPECT_FALSE(basicExpressions()[size_t(i)].faps.isZero());
}

TEST(Library, VisemesFollowArticulation) {
  const auto& v = chineseVisemes();
  const int a = 1, o = 2, i = 4, u = 5, bpm = 7, f = 8;
  // Opening: a opens widest; u, i and b p m are nearly closed.
  for (int k = 2; k < kNumChineseVisemes; ++k) EXPECT_GT(v[a].faps[3], v[size_t(k)].faps[3]) << k;
  EXPECT_LT(v[bpm].faps[3], v[i].faps[3]);
  // Width: i spreads the corners, o and u round them; u rounds more than o.
  EXPECT_GT(v[i].faps[6], 0);
  EXPECT_LT(v[o].faps[6], 0);
  EXPECT_LT(v[u].faps[6], v[o].faps[6]);
  // Protrusion: u protrudes most.
  EXPECT_GT(v[u].faps[17], v[o].faps[17]);
  EXPECT_GT(v[o].faps[17], v[a].faps[17]);
  // b p m presses the lips: the upper lip moves down and the lower lip up.
  EXPECT_GT(v[bpm].faps[4], 0);
  EXPECT_GT(v[bpm].faps[5], 0);
  // f raises the lower lip and pulls it back under the teeth.
  EXPECT_GT(v[f].faps[5], 0);
  EXPECT_LT(v[f].faps[16], 0);
  // Every viseme is left/right symmetric.
  for (const auto& vis : v) {
    EXPECT_EQ(vis.faps[6], vis.faps[7]) << vis.name;
    EXPECT_EQ(vis.faps[8], vis.faps[9]) << vis.name;
    EXPECT_EQ(vis.faps[59], vis.faps[60]) << vis.name;
  }
}

TEST(Library, ExpressionsFollowFacs) {
  const auto& e = basicExpressions();
  EXPECT_GT(e[1].faps[12], 0);  // joy raises the lip corners
  EXPECT_LT(e[2].faps[12], 0);  // sadness lowers them
  EXPECT_LT(e[3].faps[31], 0);  // anger lowers the inner brows
  EXPECT_GT(e[4].faps[31], 0);  // fear raises them
  EXPECT_GT(e[5].faps[63], 0);  // disgust wrinkles the nose
  EXPECT_GT(e[6].faps[3], 0);   // surprise drops the jaw
  EXPECT_LT(e[6].faps[19], 0);  // ... and widens the eyes
}

TEST(Library, Arkit52) {
  const auto& a = arkitShapes();
  EXPECT_EQ(a.size(), 52u);
  std::set<std::string_view> names;
  for (const auto& s : a) {
    names.insert(s.name);
    EXPECT_FALSE(s.faps.empty()) << s.name;
    for (auto [fap, v] : s.faps) {
      EXPECT_GE(fap, 3);
      EXPECT_LE(fap, 68);
    }
  }
  EXPECT_EQ(names.size(), 52u);
  for (const char* n : {"eyeBlinkLeft", "jawOpen", "mouthSmileRight", "browInnerUp", "tongueOut",
                        "cheekPuff", "noseSneerLeft", "mouthRollUpper"})
    EXPECT_TRUE(names.count(n)) << n;
  // Left shapes drive left FAPs: eyeBlinkLeft closes the top left eyelid.
  EXPECT_GT(toFapVector(a[0])[19], 0);
  EXPECT_EQ(toFapVector(a[0])[20], 0);
}

}  // namespace
}  // namespace ph::rig
