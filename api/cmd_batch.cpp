// photohead batch MANIFEST.csv --out DIR [--jobs N] [--texture-size 1024|2048|4096]
#include <iostream>

#include "api/args.h"
#include "api/pipeline_args.h"
#include "services/batch.h"
#include "services/pipeline.h"

namespace ph::cli {
namespace {

int runBatchCommand(const Args& args) {
  auto parsed = ParsedArgs::parse(
      args, {"--largest-face", "--help", "--no-thumbnails", "--no-progress", "--require-profile"});
  if (!parsed) return reportError(parsed.error());
  if (parsed->has("--help") || parsed->positionals().size() != 1 || !parsed->get("--out")) {
    std::cerr << "usage: photohead batch MANIFEST.csv --out DIR [--jobs N] [--texture-size "
                 "1024|2048|4096]\n"
                 "       [--largest-face] [--no-thumbnails] [--no-progress] [--require-profile]\n"
                 "MANIFEST.csv has a header naming the columns id, front, profile, and optionally\n"
                 "landmarks (a reviewer's corrections file per row).\n";
    return parsed->has("--help") ? 0 : 2;
  }
  auto options = pipelineOptionsFrom(*parsed);
  if (!options) return reportError(options.error());
  auto jobs = readManifest(parsed->positionals()[0]);
  if (!jobs) return reportError(jobs.error());
  auto n_jobs = parsed->getInt("--jobs", 1);
  if (!n_jobs) return reportError(n_jobs.error());

  // The pipeline loads once here; forked workers share its memory copy-on-write.
  auto pipeline = Pipeline::create(*options);
  if (!pipeline) return reportError(pipeline.error());
  BatchOptions batch;
  batch.out_dir = *parsed->get("--out");
  batch.jobs = *n_jobs;
  batch.progress = !parsed->has("--no-progress");
  batch.options_fingerprint = options->fingerprint();
  const HeadBuilder builder = pipelineHeadBuilder(&*pipeline);
  auto summary = runBatch(*jobs, batch, builder);
  if (!summary) return reportError(summary.error());
  std::cout << summary->table();
  std::cout << "summary: " << (batch.out_dir / "summary.json").string() << "\n";
  // The batch itself succeeded; failed heads are in the summary. Exit 3 flags that some failed.
  return summary->failed > 0 ? 3 : 0;
}

}  // namespace
PHOTOHEAD_COMMAND("batch", "build many heads from a CSV manifest, resumable, with a summary",
                  runBatchCommand);
}  // namespace ph::cli
