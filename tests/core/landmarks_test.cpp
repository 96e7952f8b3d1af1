#include "core/landmarks.h"

#include <gtest/gtest.h>

namespace ph {
namespace {

TEST(Landmarks, Ids) {
  EXPECT_EQ(ibugId(30), "ibug.30");
  EXPECT_EQ(fdpId(9, 3), "fdp.9.3");
  EXPECT_EQ(profileId("nasion"), "profile.nasion");
  EXPECT_EQ(ibugIndex("ibug.67"), 67);
  EXPECT_FALSE(ibugIndex("ibug.68").has_value());
  EXPECT_FALSE(ibugIndex("fdp.2.1").has_value());
  EXPECT_FALSE(ibugIndex("ibug.3x").has_value());
}

TEST(Landmarks, Find) {
  Landmarks2D l = {{"ibug.0", {1, 2}, 0.5f}, {"fdp.2.1", {3, 4}, 1.0f}};
  ASSERT_NE(findLandmark(l, "fdp.2.1"), nullptr);
  EXPECT_EQ(findLandmark(l, "fdp.2.1")->position, Vec2f(3, 4));
  EXPECT_EQ(findLandmark(l, "fdp.9.3"), nullptr);
}

}  // namespace
}  // namespace ph
