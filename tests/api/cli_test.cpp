// Runs the `photohead` binary itself: every subcommand's --help, the exit codes of bad
// arguments and of each input error (docs/errors.md), and one small build end to end.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/image.h"

namespace fs = std::filesystem;

namespace {

struct CliRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

CliRun photohead(const std::vector<std::string>& args) {
  std::string cmd = quote(PHOTOHEAD_CLI_PATH);
  for (const std::string& a : args) cmd += " " + quote(a);
  cmd += " 2>&1";
  CliRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("photohead_cli_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));  // two checkouts may run the same test at once
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& bytes) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
  fs::path writeImage(const std::string& name, const ph::Image& img) {
    const fs::path p = dir_ / name;
    EXPECT_TRUE(ph::writeImage(img, p).ok());
    return p;
  }
  // A synthetic front/profile pair of the template head (photohead synth).
  void synthPair(const fs::path& out, int seed = 3) {
    const CliRun r = photohead({"synth", "--out", out.string(), "--seed", std::to_string(seed)});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    ASSERT_TRUE(fs::exists(out / "front.png")) << r.output;
    ASSERT_TRUE(fs::exists(out / "profile.png")) << r.output;
  }
  CliRun build(const fs::path& front, const fs::path& profile) {
    return photohead({"build", "--front", front.string(), "--profile", profile.string(), "-o",
                      (dir_ / "head.glb").string(), "--texture-size", "1024", "--no-thumbnails"});
  }

  fs::path dir_;
};

TEST_F(CliTest, HelpListsEveryCommandAndEachCommandHasHelp) {
  const CliRun top = photohead({"--help"});
  ASSERT_EQ(top.exit_code, 0) << top.output;
  const std::vector<std::string> commands = {"animate",         "batch",     "build",  "demo",
                                             "export-template", "landmarks", "render", "synth"};
  for (const std::string& c : commands) {
    EXPECT_NE(top.output.find("  " + c + " "), std::string::npos) << c << " missing from --help";
    const CliRun help = photohead({c, "--help"});
    EXPECT_EQ(help.exit_code, 0) << c << ": " << help.output;
    EXPECT_NE(help.output.find("usage: photohead " + c), std::string::npos) << help.output;
  }
}

TEST_F(CliTest, UsageErrorsExitWithTwo) {
  EXPECT_EQ(photohead({}).exit_code, 2);
  EXPECT_EQ(photohead({"no-such-command"}).exit_code, 2);
  EXPECT_EQ(photohead({"build"}).exit_code, 2);                      // no --front/--profile/-o
  EXPECT_EQ(photohead({"build", "--front", "a.jpg"}).exit_code, 2);  // no --profile, -o
  EXPECT_EQ(photohead({"batch"}).exit_code, 2);                      // no manifest
  EXPECT_EQ(photohead({"render"}).exit_code, 2);
  EXPECT_EQ(photohead({"animate"}).exit_code, 2);
}

TEST_F(CliTest, OutOfRangeOptionIsInvalidArgument) {
  const CliRun r = photohead({"build", "--front", "f.jpg", "--profile", "p.jpg", "-o",
                              (dir_ / "h.glb").string(), "--texture-size", "3000"});
  EXPECT_EQ(r.exit_code, 11) << r.output;
  EXPECT_NE(r.output.find("INVALID_ARGUMENT"), std::string::npos) << r.output;
  const CliRun t = photohead({"build", "--front", "f.jpg", "--profile", "p.jpg", "-o",
                              (dir_ / "h.glb").string(), "--threads", "many"});
  EXPECT_EQ(t.exit_code, 11) << t.output;
}

TEST_F(CliTest, EachInputErrorHasItsExitCode) {
  synthPair(dir_ / "pair");
  const fs::path front = dir_ / "pair" / "front.png";
  const fs::path profile = dir_ / "pair" / "profile.png";

  struct Case {
    std::string what;
    fs::path front, profile;
    int exit_code;
    std::string name;
  };
  std::string png;
  {
    std::ifstream in(front, std::ios::binary);
    png.assign(std::istreambuf_iterator<char>(in), {});
  }
  const fs::path text = write("notes.jpg", "these are not the pixels you are looking for\n");
  const fs::path truncated = write("truncated.png", png.substr(0, png.size() / 3));
  const fs::path tiny = writeImage("tiny.png", ph::Image(20, 20, 3, 128));
  const fs::path blank = writeImage("blank.png", ph::Image(480, 600, 3, 200));
  // Two people: the front photo twice, side by side.
  auto one = ph::readImage(front);
  ASSERT_TRUE(one.ok());
  ph::Image two(one->width * 2, one->height, 3);
  for (int y = 0; y < one->height; ++y)
    for (int x = 0; x < two.width; ++x)
      std::copy_n(one->pixel(x % one->width, y), 3, two.pixel(x, y));
  const fs::path pair_of_faces = writeImage("two.png", two);
  const std::vector<Case> cases = {
      {"missing file", dir_ / "nope.jpg", profile, 12, "IO_ERROR"},
      {"not an image", text, profile, 13, "NOT_AN_IMAGE"},
      {"truncated", truncated, profile, 14, "TRUNCATED_IMAGE"},
      {"too small", tiny, profile, 16, "IMAGE_TOO_SMALL"},
      {"no face", blank, profile, 20, "NO_FACE"},
      {"two faces", pair_of_faces, profile, 21, "MULTIPLE_FACES"},
      {"views swapped", profile, front, 23, "WRONG_VIEW"},
  };
  for (const Case& c : cases) {
    const CliRun r = build(c.front, c.profile);
    EXPECT_EQ(r.exit_code, c.exit_code) << c.what << ": " << r.output;
    EXPECT_NE(r.output.find(c.name), std::string::npos) << c.what << ": " << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "head.glb")) << c.what << " left a GLB behind";
  }
}

// A profile photo the profile stage cannot read (a skin-coloured shape running into the top
// edge, no face in it) gives a head from the front photo alone and a warning that says so;
// --require-profile makes it the profile's error instead.
TEST_F(CliTest, UnreadProfileWarnsOrFailsWithRequireProfile) {
  synthPair(dir_ / "pair");
  ph::Image img(480, 600, 3, 0);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const float dx = (x - 240.0f) / 110.0f, dy = (y - 120.0f) / 190.0f;
      const bool skin = dx * dx + dy * dy <= 1.0f;
      const uint8_t rgb[3] = {uint8_t(skin ? 205 : 40), uint8_t(skin ? 150 : 70),
                              uint8_t(skin ? 125 : 160)};
      std::copy_n(rgb, 3, img.pixel(x, y));
    }
  const fs::path shape = writeImage("shape.png", img);
  const CliRun warned = build(dir_ / "pair" / "front.png", shape);
  ASSERT_EQ(warned.exit_code, 0) << warned.output;
  EXPECT_NE(warned.output.find("warning: the profile photo could not be read"), std::string::npos)
      << warned.output;
  EXPECT_TRUE(fs::exists(dir_ / "head.glb"));
  fs::remove(dir_ / "head.glb");
  const CliRun strict =
      photohead({"build", "--front", (dir_ / "pair" / "front.png").string(), "--profile",
                 shape.string(), "-o", (dir_ / "head.glb").string(), "--texture-size", "1024",
                 "--no-thumbnails", "--require-profile"});
  EXPECT_TRUE(strict.exit_code == 23 || strict.exit_code == 25) << strict.output;
  EXPECT_EQ(strict.output.find("warning"), std::string::npos) << strict.output;
  EXPECT_FALSE(fs::exists(dir_ / "head.glb"));
}

// PNG's chunk CRC (ISO 3309, as in the PNG specification's annex).
uint32_t crc32(const std::string& bytes) {
  uint32_t c = 0xffffffffu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return c ^ 0xffffffffu;
}

TEST_F(CliTest, HugeImageIsRefusedBeforeDecoding) {
  // A well-formed PNG that claims 20000 x 20000 pixels (400 MP, over the 120 MP limit) but
  // carries no pixel data: the limit must be checked from the header alone.
  std::string png = "\x89PNG\r\n\x1a\n";
  auto be32 = [](uint32_t v) {
    return std::string{char(v >> 24), char(v >> 16 & 255), char(v >> 8 & 255), char(v & 255)};
  };
  std::string ihdr = "IHDR" + be32(20000) + be32(20000) + std::string("\x08\x02\x00\x00\x00", 5);
  png += be32(13) + ihdr + be32(crc32(ihdr));
  for (const std::string chunk : {"IDAT", "IEND"}) png += be32(0) + chunk + be32(crc32(chunk));
  const fs::path huge = write("huge.png", png);
  synthPair(dir_ / "pair");
  const CliRun r = build(huge, dir_ / "pair" / "profile.png");
  EXPECT_EQ(r.exit_code, 15) << r.output;
  EXPECT_NE(r.output.find("IMAGE_TOO_LARGE"), std::string::npos) << r.output;
}

TEST_F(CliTest, BadManifestIsParseError) {
  const fs::path manifest = write("m.csv", "name,left,right\na,b,c\n");
  const CliRun r = photohead({"batch", manifest.string(), "--out", (dir_ / "out").string()});
  EXPECT_EQ(r.exit_code, 50) << r.output;
  EXPECT_NE(r.output.find("PARSE_ERROR"), std::string::npos) << r.output;
  const CliRun missing =
      photohead({"batch", (dir_ / "none.csv").string(), "--out", (dir_ / "out").string()});
  EXPECT_EQ(missing.exit_code, 12) << missing.output;
}

TEST_F(CliTest, SmallBuildWritesAValidHeadAndReport) {
  synthPair(dir_ / "pair", 5);
  const fs::path glb = dir_ / "head.glb", report = dir_ / "report.json";
  const CliRun r = photohead({"build", "--front", (dir_ / "pair" / "front.png").string(),
                              "--profile", (dir_ / "pair" / "profile.png").string(), "-o",
                              glb.string(), "--report", report.string(), "--texture-size", "1024",
                              "--thumbnails", (dir_ / "thumbs").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::exists(glb));
  std::ifstream in(glb, std::ios::binary);
  char magic[4] = {};
  in.read(magic, 4);
  EXPECT_EQ(std::string(magic, 4), "glTF");
  EXPECT_EQ(fs::file_size(glb) % 4, 0u);  // GLB chunks are 4-byte aligned
  nlohmann::json rep = nlohmann::json::parse(std::ifstream(report));
  ASSERT_TRUE(rep.contains("qa") && rep["qa"].contains("quality")) << rep.dump().substr(0, 400);
  const double quality = rep["qa"]["quality"].get<double>();
  EXPECT_GT(quality, 0.3);  // a clean synthetic pair of the template head builds well
  EXPECT_LE(quality, 1.0);
  for (const char* t : {"front.png", "45.png", "side.png"})
    EXPECT_TRUE(fs::exists(dir_ / "thumbs" / t)) << t;
  // The same build again is deterministic.
  const fs::path glb2 = dir_ / "head2.glb";
  const CliRun r2 = photohead({"build", "--front", (dir_ / "pair" / "front.png").string(),
                               "--profile", (dir_ / "pair" / "profile.png").string(), "-o",
                               glb2.string(), "--texture-size", "1024", "--no-thumbnails"});
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  EXPECT_EQ(fs::file_size(glb), fs::file_size(glb2));
}

}  // namespace
