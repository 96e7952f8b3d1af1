// photohead build --front FRONT --profile PROFILE -o head.glb [--report report.json]
//                 [--texture-size 2048] [--threads N] [--thumbnails DIR] [--largest-face]
//                 [--landmarks corrections.json]
#include <iostream>

#include "api/args.h"
#include "api/pipeline_args.h"
#include "services/pipeline.h"

namespace ph::cli {
namespace {

int runBuild(const Args& args) {
  auto parsed =
      ParsedArgs::parse(args, {"--largest-face", "--help", "--no-thumbnails", "--require-profile"});
  if (!parsed) return reportError(parsed.error());
  if (parsed->has("--help") || !parsed->get("--front") || !parsed->get("--profile") ||
      !parsed->get("-o")) {
    std::cerr
        << "usage: photohead build --front FRONT --profile PROFILE -o head.glb [--report "
           "report.json]\n"
           "       [--texture-size 1024|2048|4096] [--threads N] [--thumbnails DIR] "
           "[--largest-face]\n"
           "       [--require-profile]   fail when the profile photo cannot be read (default:\n"
           "                             a warning, and a head from the front photo alone)\n"
           "       [--landmarks corrections.json]   reviewer's landmarks over the detected ones\n"
           "                                         (format: docs/report.md, \"Landmark "
           "corrections\")\n";
    return parsed->has("--help") ? 0 : 2;
  }
  auto options = pipelineOptionsFrom(*parsed);
  if (!options) return reportError(options.error());
  auto pipeline = Pipeline::create(*options);
  if (!pipeline) return reportError(pipeline.error());
  PipelineOutputs out;
  out.glb = *parsed->get("-o");
  out.report = parsed->getOr("--report", "");
  out.thumbnail_dir = parsed->getOr("--thumbnails", "");
  LandmarkCorrections corrections;
  if (auto path = parsed->get("--landmarks")) {
    auto c = readLandmarkCorrections(*path);
    if (!c) return reportError(c.error());
    corrections = std::move(*c);
  }
  auto result = pipeline->build(*parsed->get("--front"), *parsed->get("--profile"), out, nullptr,
                                nullptr, &corrections);
  if (!result) return reportError(result.error());
  if (!result->profile_fallback.empty())
    std::cerr << "photohead: warning: the profile photo could not be read ("
              << result->profile_fallback << "); the head was built from the front photo alone\n";
  std::cout << "wrote " << out.glb.string() << " (" << result->glb_bytes / 1024 << " KiB) in "
            << int(result->wall_ms) << " ms, quality " << result->quality << "\n";
  return 0;
}

}  // namespace
PHOTOHEAD_COMMAND("build", "build a rigged, textured GLB head from a front and a profile photo",
                  runBuild);
}  // namespace ph::cli
