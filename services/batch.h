#pragma once
// Building thousands of heads: a manifest of photo pairs, worker processes that survive each
// other's crashes, resumption of finished work, and a summary by error code and quality.

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"

namespace ph {

struct BatchJob {
  std::string id;               // unique, also the output sub-folder name
  std::filesystem::path front;  // absolute, or relative to the manifest's folder
  std::filesystem::path profile;
  std::filesystem::path landmarks;  // optional reviewer corrections (landmark_corrections.h)
  // Set by the service's worker, not read from a manifest: the builder reports each stage's
  // name here as it starts (PipelineOutputs::on_stage). May be empty.
  std::function<void(std::string_view stage)> on_stage;
};

// CSV with a header row naming at least the columns id, front and profile (any order), and
// optionally landmarks (a corrections file per row, may be empty).
// Errors: IO_ERROR, PARSE_ERROR (missing column, empty or duplicate id, unsafe id).
Expected<std::vector<BatchJob>> readManifest(const std::filesystem::path& manifest);

// What one built head reports back to the batch.
struct BatchHeadOutcome {
  double quality = 0.0;     // 0..1 overall QA score
  bool front_only = false;  // built from the front photo alone (the profile could not be read)
};

// Builds one head into `job_dir` (created by the caller). Runs inside a worker process.
using HeadBuilder = std::function<Expected<BatchHeadOutcome>(const BatchJob& job,
                                                             const std::filesystem::path& job_dir)>;

struct BatchOptions {
  std::filesystem::path out_dir;  // one sub-folder per job id, plus summary.json
  int jobs = 1;                   // worker processes, 1..64
  // Identifies the build options; a head is rebuilt when it or the input files change.
  std::string options_fingerprint;
  bool progress = true;       // progress bar with ETA on stderr
  int jobs_per_worker = 200;  // a worker is replaced after this many heads (flat memory)

  Status check() const;
};

struct BatchJobResult {
  std::string id;
  ErrorCode code = ErrorCode::kOk;
  std::string message;
  double seconds = 0.0;
  double quality = 0.0;
  bool skipped = false;     // already built with the same inputs and options
  bool front_only = false;  // BatchHeadOutcome::front_only
};

struct BatchSummary {
  int total = 0;
  int built = 0;
  int skipped = 0;
  int failed = 0;
  int front_only = 0;  // built or skipped heads whose profile photo could not be read
  std::map<std::string, int> failed_by_code;  // error name -> count
  std::vector<int> quality_histogram;         // 10 bins over [0,1], built and skipped heads
  double wall_seconds = 0.0;
  std::vector<BatchJobResult> results;  // in manifest order

  std::string table() const;  // human-readable summary for the terminal
};

// Runs every job; a failing or crashing head is recorded, never fatal. Writes
// out_dir/summary.json and, per finished head, out_dir/<id>/.photohead-done (the fingerprint
// of inputs and options, for resumption). Errors only for unusable options or out_dir.
Expected<BatchSummary> runBatch(const std::vector<BatchJob>& jobs, const BatchOptions& options,
                                const HeadBuilder& builder);

}  // namespace ph
