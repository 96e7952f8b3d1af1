// Reviewer corrections: the file format's checks and the replace-or-add rule.
#include "services/landmark_corrections.h"

#include <gtest/gtest.h>

namespace ph {
namespace {

ErrorCode parseCode(const std::string& text) {
  auto r = parseLandmarkCorrections(text);
  return r.ok() ? ErrorCode::kOk : r.error().code;
}

TEST(LandmarkCorrections, ParsesBothViewsWithDefaultConfidence) {
  auto c = parseLandmarkCorrections(R"({"schema": "photohead.landmarks/1",
      "front": [{"id": "ibug.8", "x": 10.5, "y": 20}, {"id": "fdp.3.5", "x": 1, "y": 2,
                 "confidence": 0.25}],
      "profile": [{"id": "fdp.9.3", "x": 300, "y": 400}, {"id": "profile.nasion", "x": 5,
                   "y": 6}]})");
  ASSERT_TRUE(c.ok()) << c.error().toString();
  ASSERT_EQ(c->front.size(), 2u);
  EXPECT_EQ(c->front[0].id, "ibug.8");
  EXPECT_FLOAT_EQ(c->front[0].position.x(), 10.5f);
  EXPECT_FLOAT_EQ(c->front[0].confidence, 1.0f);
  EXPECT_FLOAT_EQ(c->front[1].confidence, 0.25f);
  ASSERT_EQ(c->profile.size(), 2u);
  EXPECT_EQ(c->profile[1].id, "profile.nasion");
  EXPECT_FALSE(c->empty());
  EXPECT_TRUE(parseLandmarkCorrections("{}")->empty());
}

TEST(LandmarkCorrections, RejectsMalformedFilesWithParseError) {
  EXPECT_EQ(parseCode("not json"), ErrorCode::kParseError);
  EXPECT_EQ(parseCode("[]"), ErrorCode::kParseError);
  EXPECT_EQ(parseCode(R"({"schema": "other/1"})"), ErrorCode::kParseError);
  EXPECT_EQ(parseCode(R"({"fronts": []})"), ErrorCode::kParseError);
  EXPECT_EQ(parseCode(R"({"front": {}})"), ErrorCode::kParseError);
  EXPECT_EQ(parseCode(R"({"front": [{"id": "ibug.8", "x": 1}]})"), ErrorCode::kParseError);
  EXPECT_EQ(parseCode(R"({"front": [{"id": "ibug.68", "x": 1, "y": 1}]})"), ErrorCode::kParseError);
  EXPECT_EQ(parseCode(R"({"front": [{"id": "ibug.08", "x": 1, "y": 1}]})"), ErrorCode::kParseError);
  EXPECT_EQ(parseCode(R"({"front": [{"id": "nose", "x": 1, "y": 1}]})"), ErrorCode::kParseError);
  EXPECT_EQ(parseCode(R"({"front": [{"id": "fdp.1.1", "x": 1, "y": 1}]})"), ErrorCode::kParseError);
  EXPECT_EQ(parseCode(R"({"front": [{"id": "profile.nasion", "x": 1, "y": 1}]})"),
            ErrorCode::kParseError);
  EXPECT_EQ(parseCode(R"({"profile": [{"id": "ibug.30", "x": 1, "y": 1}]})"),
            ErrorCode::kParseError);
  EXPECT_EQ(parseCode(R"({"front": [{"id": "ibug.1", "x": 1, "y": 1},
                                    {"id": "ibug.1", "x": 2, "y": 2}]})"),
            ErrorCode::kParseError);
  EXPECT_EQ(parseCode(R"({"front": [{"id": "ibug.1", "x": -1, "y": 1}]})"), ErrorCode::kParseError);
  EXPECT_EQ(parseCode(R"({"front": [{"id": "ibug.1", "x": 1, "y": 1, "confidence": 2}]})"),
            ErrorCode::kParseError);
  EXPECT_EQ(readLandmarkCorrections("/nonexistent/corrections.json").error().code,
            ErrorCode::kIoError);
}

TEST(LandmarkCorrections, ReplaceByIdOrAddScaled) {
  Landmarks2D detected = {{"ibug.0", Vec2f(1, 1), 0.5f}, {"ibug.1", Vec2f(2, 2), 0.5f}};
  const Landmarks2D fix = {{"ibug.1", Vec2f(100, 200), 1.0f}, {"fdp.9.3", Vec2f(10, 20), 0.9f}};
  EXPECT_EQ(applyCorrections(fix, 0.5f, detected), 2);
  ASSERT_EQ(detected.size(), 3u);
  EXPECT_EQ(detected[0].position, Vec2f(1, 1));  // untouched
  EXPECT_EQ(detected[1].id, "ibug.1");           // replaced in place, order kept
  EXPECT_EQ(detected[1].position, Vec2f(50, 100));
  EXPECT_FLOAT_EQ(detected[1].confidence, 1.0f);
  EXPECT_EQ(detected[2].id, "fdp.9.3");  // added
  EXPECT_EQ(detected[2].position, Vec2f(5, 10));
}

}  // namespace
}  // namespace ph
