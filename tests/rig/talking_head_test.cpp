#include "rig/talking_head.h"

#include <gtest/gtest.h>

namespace ph::rig {
namespace {

std::vector<int> vis(const char* s) {
  auto v = syllableVisemes(s);
  EXPECT_TRUE(v.ok()) << s;
  return v.ok() ? *v : std::vector<int>{};
}

TEST(TalkingHead, SyllablesSplitIntoPaperVisemes) {
  // Paper §5.3: "iang" -> i, a, -ng.
  EXPECT_EQ(vis("iang"), (std::vector<int>{4, 1, 15}));
  EXPECT_EQ(vis("hao3"), (std::vector<int>{10, 1, 2}));
  EXPECT_EQ(vis("ni"), (std::vector<int>{9, 4}));
  EXPECT_EQ(vis("huan"), (std::vector<int>{10, 5, 1, 14}));
  EXPECT_EQ(vis("ying"), (std::vector<int>{4, 15}));
  EXPECT_EQ(vis("you"), (std::vector<int>{4, 2, 5}));  // y + ou = iou
  EXPECT_EQ(vis("zhi"), (std::vector<int>{12}));       // apical vowel
  EXPECT_EQ(vis("lv"), (std::vector<int>{9, 6}));
  EXPECT_EQ(vis("nü"), (std::vector<int>{9, 6}));
  EXPECT_EQ(vis("xue"), (std::vector<int>{11, 6, 3}));  // u after x is ü
  EXPECT_EQ(vis("fa"), (std::vector<int>{8, 1}));
  EXPECT_EQ(vis("ba"), (std::vector<int>{7, 1}));
  EXPECT_EQ(vis("si"), (std::vector<int>{13}));
  EXPECT_EQ(vis("gui"), (std::vector<int>{10, 5, 3, 4}));  // ui = uei
  EXPECT_EQ(syllableVisemes("q7!").code(), ErrorCode::kParseError);
}

TEST(TalkingHead, PaperExampleSentence) {
  TalkingHeadOptions o;
  auto th = talkingHead("你好，<joy=50>欢迎您！", o);
  ASSERT_TRUE(th.ok()) << th.error().toString();
  EXPECT_EQ(th->syllables, (std::vector<std::string>{"ni", "hao", "huan", "ying", "nin"}));
  const FapStream& s = th->stream;
  EXPECT_FLOAT_EQ(s.fps, 25);
  // 5 syllables, two pauses, lead-in and lead-out at 25 fps.
  const float total = 5 * o.syllable_seconds + 2 * o.pause_seconds + 2 * o.lead_seconds;
  EXPECT_EQ(int(s.frames.size()), int(std::ceil(total * 25)) + 1);
  // Starts and ends closed, opens in between.
  EXPECT_EQ(s.frames.front().value(3), 0);
  EXPECT_NEAR(s.frames.back().lowLevel()[3], 0.5f * basicExpressions()[1].faps[3], 1.0f);  // joy
  float max_jaw = 0;
  for (const FapFrame& f : s.frames) max_jaw = std::max(max_jaw, f.value(3));
  EXPECT_GT(max_jaw, 0.5f * chineseVisemes()[1].faps[3]);  // "hao"/"huan" open towards a
  // Joy at 50 % after the comma: lip corners up by half of joy's value at the end.
  const float corner = s.frames.back().value(12);
  EXPECT_NEAR(corner, 0.5f * basicExpressions()[1].faps[12], 1.0f);
  EXPECT_EQ(s.frames[2].value(12), 0);
  // A blink closes both top lids around 0.9 s (0.8 .. 1.0 s); none before.
  float lid = 0;
  for (const FapFrame& f : s.frames) {
    const float t = float(f.number) / s.fps;
    if (t < 0.79f) EXPECT_EQ(f.value(19), 0) << t;
    if (t > 0.8f && t < 1.0f) lid = std::max(lid, std::min(f.value(19), f.value(20)));
  }
  EXPECT_GT(lid, 0.75f * 1024);
  // The stream survives the text format.
  auto back = parseFapStream(formatFapStream(s));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->frames.size(), s.frames.size());
}

TEST(TalkingHead, PinyinInputAndErrors) {
  auto th = talkingHead("ni3 hao3 <surprise=100>");
  ASSERT_TRUE(th.ok());
  EXPECT_EQ(th->syllables.size(), 2u);
  EXPECT_EQ(talkingHead("你好<joy=500>").code(), ErrorCode::kParseError);
  EXPECT_EQ(talkingHead("<happy=5>").code(), ErrorCode::kParseError);
  auto missing = talkingHead("龘");
  ASSERT_EQ(missing.code(), ErrorCode::kParseError);
  EXPECT_NE(missing.error().message.find("pinyin"), std::string::npos);
  TalkingHeadOptions bad;
  bad.fps = 0;
  EXPECT_EQ(talkingHead("ni", bad).code(), ErrorCode::kInvalidArgument);
  EXPECT_GT(kBuiltinPinyinCount, 150);
}

}  // namespace
}  // namespace ph::rig
