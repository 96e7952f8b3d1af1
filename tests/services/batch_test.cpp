#include "services/batch.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <fstream>
#include <nlohmann/json.hpp>

namespace ph {
namespace {

namespace fs = std::filesystem;

class BatchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ph_batch_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "in");
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path writeFile(const std::string& name, const std::string& content) {
    const fs::path p = dir_ / "in" / name;
    std::ofstream(p) << content;
    return p;
  }
  fs::path dir_;
};

TEST_F(BatchTest, ManifestParsesAndResolvesRelativePaths) {
  std::ofstream(dir_ / "m.csv")
      << "front,id,profile\nin/a.jpg,alice,\"in/a side.jpg\"\n\n/abs/b.jpg,bob,/abs/b2.jpg\n";
  auto jobs = readManifest(dir_ / "m.csv");
  ASSERT_TRUE(jobs.ok()) << jobs.error().toString();
  ASSERT_EQ(jobs->size(), 2u);
  EXPECT_EQ((*jobs)[0].id, "alice");
  EXPECT_EQ((*jobs)[0].front, dir_ / "in/a.jpg");
  EXPECT_EQ((*jobs)[0].profile, dir_ / "in/a side.jpg");
  EXPECT_EQ((*jobs)[1].front, fs::path("/abs/b.jpg"));
}

TEST_F(BatchTest, ManifestTakesAnOptionalCorrectionsColumn) {
  std::ofstream(dir_ / "m.csv")
      << "id,front,profile,landmarks\na,a.jpg,a2.jpg,fix/a.json\nb,b.jpg,b2.jpg,\n";
  auto jobs = readManifest(dir_ / "m.csv");
  ASSERT_TRUE(jobs.ok()) << jobs.error().toString();
  ASSERT_EQ(jobs->size(), 2u);
  EXPECT_EQ((*jobs)[0].landmarks, dir_ / "fix/a.json");
  EXPECT_TRUE((*jobs)[1].landmarks.empty());
}

TEST_F(BatchTest, ManifestErrorsAreSpecific) {
  std::ofstream(dir_ / "nohdr.csv") << "name,front,profile\nx,a,b\n";
  EXPECT_EQ(readManifest(dir_ / "nohdr.csv").code(), ErrorCode::kParseError);
  std::ofstream(dir_ / "dup.csv") << "id,front,profile\nx,a,b\nx,c,d\n";
  EXPECT_EQ(readManifest(dir_ / "dup.csv").code(), ErrorCode::kParseError);
  std::ofstream(dir_ / "unsafe.csv") << "id,front,profile\n../etc,a,b\n";
  EXPECT_EQ(readManifest(dir_ / "unsafe.csv").code(), ErrorCode::kParseError);
  std::ofstream(dir_ / "short.csv") << "id,front,profile\nx,a\n";
  EXPECT_EQ(readManifest(dir_ / "short.csv").code(), ErrorCode::kParseError);
  EXPECT_EQ(readManifest(dir_ / "missing.csv").code(), ErrorCode::kIoError);
}

// A builder whose behaviour is chosen by the front file's content.
Expected<BatchHeadOutcome> scriptedBuilder(const BatchJob& job, const fs::path& out) {
  std::ifstream f(job.front);
  std::string what;
  f >> what;
  if (what == "noface") return makeError(ErrorCode::kNoFace, "no face in " + job.front.string());
  if (what == "crash") std::raise(SIGSEGV);
  if (what == "throw") throw std::runtime_error("boom");
  std::ofstream(out / "head.glb") << "glb";
  // "meh": a head built from the front photo alone.
  return BatchHeadOutcome{what == "good" ? 0.95 : 0.35, what == "meh"};
}

TEST_F(BatchTest, FailuresAndCrashesAreRecordedAndResumeSkipsFinishedHeads) {
  std::vector<BatchJob> jobs;
  const char* kinds[] = {"good", "noface", "good", "crash", "meh", "throw", "good", "noface"};
  for (int i = 0; i < 8; ++i)
    jobs.push_back({"h" + std::to_string(i),
                    writeFile("f" + std::to_string(i), kinds[i]),
                    writeFile("p", "x"),
                    {}});
  BatchOptions opt;
  opt.out_dir = dir_ / "out";
  opt.jobs = 2;
  opt.progress = false;
  opt.jobs_per_worker = 2;  // exercises worker replacement
  opt.options_fingerprint = "tex=1024";

  auto first = runBatch(jobs, opt, scriptedBuilder);
  ASSERT_TRUE(first.ok()) << first.error().toString();
  EXPECT_EQ(first->built, 4);
  EXPECT_EQ(first->failed, 4);
  EXPECT_EQ(first->failed_by_code.at("NO_FACE"), 2);
  EXPECT_EQ(first->failed_by_code.at("INTERNAL"), 2);  // the crash and the exception
  EXPECT_NE(first->results[3].message.find("signal"), std::string::npos);
  EXPECT_EQ(first->results[1].code, ErrorCode::kNoFace);
  EXPECT_EQ(first->quality_histogram[9], 3);
  EXPECT_EQ(first->quality_histogram[3], 1);
  EXPECT_EQ(first->front_only, 1);
  EXPECT_TRUE(first->results[4].front_only);
  EXPECT_FALSE(first->results[0].front_only);
  EXPECT_NE(first->table().find("front only 1"), std::string::npos);
  EXPECT_TRUE(fs::exists(opt.out_dir / "summary.json"));
  {
    std::ifstream f(opt.out_dir / "summary.json");
    const auto summary = nlohmann::json::parse(f);
    EXPECT_EQ(summary["front_only"], 1);
    EXPECT_TRUE(summary["heads"][4]["front_only"].get<bool>());
    EXPECT_FALSE(summary["heads"][0].contains("front_only"));
  }
  EXPECT_TRUE(fs::exists(opt.out_dir / "h0" / "head.glb"));

  // Second run: built heads are skipped, failed ones are tried again.
  auto second = runBatch(jobs, opt, scriptedBuilder);
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second->skipped, 4);
  EXPECT_EQ(second->front_only, 1);  // remembered by the skipped head's done-file
  EXPECT_EQ(second->built, 0);
  EXPECT_EQ(second->failed, 4);

  // Changed input content or options rebuild exactly the affected heads.
  writeFile("f0", "meh");
  auto third = runBatch(jobs, opt, scriptedBuilder);
  ASSERT_TRUE(third.ok());
  EXPECT_EQ(third->built, 1);
  EXPECT_EQ(third->skipped, 3);
  // A reviewer's corrections file, added or edited, rebuilds its head only.
  jobs[2].landmarks = writeFile("fix2.json", "{}");
  auto corrected = runBatch(jobs, opt, scriptedBuilder);
  ASSERT_TRUE(corrected.ok());
  EXPECT_EQ(corrected->built, 1);
  EXPECT_EQ(corrected->skipped, 3);
  writeFile("fix2.json", R"({"front": []})");
  corrected = runBatch(jobs, opt, scriptedBuilder);
  ASSERT_TRUE(corrected.ok());
  EXPECT_EQ(corrected->built, 1);
  opt.options_fingerprint = "tex=2048";
  auto fourth = runBatch(jobs, opt, scriptedBuilder);
  ASSERT_TRUE(fourth.ok());
  EXPECT_EQ(fourth->built, 4);
  EXPECT_EQ(fourth->skipped, 0);
}

TEST_F(BatchTest, OptionsAreChecked) {
  BatchOptions opt;
  EXPECT_EQ(opt.check().code(), ErrorCode::kInvalidArgument);
  opt.out_dir = dir_;
  opt.jobs = 0;
  EXPECT_EQ(opt.check().code(), ErrorCode::kInvalidArgument);
  opt.jobs = 2;
  EXPECT_TRUE(opt.check().ok());
}

}  // namespace
}  // namespace ph
