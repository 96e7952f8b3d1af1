#include "rig/fap_stream.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace ph::rig {
namespace {

std::string maskLine(std::initializer_list<int> faps) {
  std::string s;
  for (int i = 1; i <= 68; ++i) {
    bool on = false;
    for (int f : faps) on |= f == i;
    s += on ? "1" : "0";
    s += i < 68 ? " " : "\n";
  }
  return s;
}

TEST(FapStream, ParsesMpegTextFormat) {
  const std::string text = "# a comment\n2.1 test 25 2\n" + maskLine({3, 19, 48}) +
                           "0 100 -512 1500\n" + maskLine({1, 2, 5}) +
                           "1 7 10 63 0 1 40 0 0 0 0 -30\n";
  auto s = parseFapStream(text);
  ASSERT_TRUE(s.ok()) << s.error().toString();
  EXPECT_EQ(s->version, "2.1");
  EXPECT_EQ(s->name, "test");
  EXPECT_FLOAT_EQ(s->fps, 25);
  ASSERT_EQ(s->frames.size(), 2u);
  const FapFrame& f0 = s->frames[0];
  EXPECT_TRUE(f0.has(3));
  EXPECT_FALSE(f0.has(4));
  EXPECT_FLOAT_EQ(f0.value(3), 100);
  EXPECT_FLOAT_EQ(f0.value(19), -512);
  EXPECT_FLOAT_EQ(f0.value(48), 1500);
  const FapFrame& f1 = s->frames[1];
  EXPECT_EQ(f1.number, 1);
  EXPECT_EQ(f1.viseme.select1, 7);
  EXPECT_EQ(f1.viseme.select2, 10);
  EXPECT_EQ(f1.viseme.blend, 63);
  EXPECT_EQ(f1.expression.select1, 1);
  EXPECT_EQ(f1.expression.intensity1, 40);
  EXPECT_FLOAT_EQ(f1.value(5), -30);
  // FAP 1 at blend 63 is viseme 7 (s z) only; the explicit FAP 5 overrides it.
  const FapVector low = f1.lowLevel();
  EXPECT_FLOAT_EQ(low[5], -30);
  const FapVector sz = mpeg4Visemes()[7].faps;
  const FapVector joy = basicExpressions()[1].faps;
  EXPECT_NEAR(low[6], sz[6] + joy[6] * 40.0f / 63.0f, 1e-3f);
}

TEST(FapStream, RoundTrip) {
  FapStream s;
  s.name = "round trip";
  s.fps = 30;
  for (int k = 0; k < 5; ++k) {
    FapFrame f;
    f.number = k;
    f.set(3, 10.0f * float(k));
    f.set(20, -3.5f * float(k));
    f.set(68, 7);
    if (k == 2) {
      f.mask[0] = true;
      f.viseme = {1, 4, 20, 0};
      f.mask[1] = true;
      f.expression = {6, 63, 2, 10, 0, 0};
    }
    s.frames.push_back(f);
  }
  const std::string text = formatFapStream(s);
  auto back = parseFapStream(text);
  ASSERT_TRUE(back.ok()) << back.error().toString();
  EXPECT_EQ(back->name, "round_trip");  // names are one token
  EXPECT_FLOAT_EQ(back->fps, 30);
  ASSERT_EQ(back->frames.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(back->frames[size_t(k)].mask, s.frames[size_t(k)].mask);
    EXPECT_EQ(back->frames[size_t(k)].values, s.frames[size_t(k)].values);
  }
  EXPECT_EQ(back->frames[2].viseme.select2, 4);
  EXPECT_EQ(back->frames[2].expression.intensity2, 10);
  EXPECT_EQ(formatFapStream(*back), text);

  const auto path = std::filesystem::temp_directory_path() / "rig_round_trip.fap";
  ASSERT_TRUE(writeFapStream(s, path).ok());
  auto file = readFapStream(path);
  ASSERT_TRUE(file.ok());
  EXPECT_EQ(formatFapStream(*file), text);
  std::filesystem::remove(path);
}

TEST(FapStream, Errors) {
  EXPECT_EQ(parseFapStream("").code(), ErrorCode::kParseError);
  EXPECT_EQ(parseFapStream("2.1 x 0 0\n").code(), ErrorCode::kParseError);  // fps 0
  EXPECT_EQ(parseFapStream("2.1 x 25 1\n" + maskLine({3})).code(), ErrorCode::kParseError);
  EXPECT_EQ(parseFapStream("2.1 x 25 1\n" + maskLine({3}) + "0\n").code(), ErrorCode::kParseError);
  EXPECT_EQ(parseFapStream("2.1 x 25 1\n" + maskLine({3}) + "0 abc\n").code(),
            ErrorCode::kParseError);
  EXPECT_EQ(parseFapStream("2.1 x 25 1\n0 1\n0 5\n").code(), ErrorCode::kParseError);
  EXPECT_EQ(readFapStream("/nonexistent/x.fap").code(), ErrorCode::kIoError);
  auto e = parseFapStream("2.1 x 25 1\n" + maskLine({3, 4}) + "0 5\n");
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("line 3"), std::string::npos) << e.error().message;
}

}  // namespace
}  // namespace ph::rig
