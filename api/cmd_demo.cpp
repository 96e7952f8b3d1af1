// photohead demo -o DIR: the main job on embedded defaults. Makes a sample front/profile pair
// with the synthetic generator (a deformed template head, JPEG photos with EXIF-free
// orthographic framing), then builds it end to end like `photohead build`.
#include <iostream>

#include "api/args.h"
#include "api/pipeline_args.h"
#include "head/template_head.h"
#include "services/pipeline.h"
#include "synth/synth.h"

namespace ph::cli {
namespace {

int runDemo(const Args& args) {
  auto parsed = ParsedArgs::parse(args, {"--help", "--largest-face", "--no-thumbnails"});
  if (!parsed) return reportError(parsed.error());
  if (parsed->has("--help")) {
    std::cout
        << "usage: photohead demo [-o DIR] [--seed N] [--texture-size 1024|2048|4096]\n"
           "Writes DIR/front.jpg, DIR/profile.jpg (a sample pair), DIR/head.glb, DIR/report.json\n"
           "and front/45/side thumbnails.\n";
    return 0;
  }
  const std::filesystem::path dir = parsed->getOr("-o", "out");
  auto seed = parsed->getInt("--seed", 7);
  if (!seed) return reportError(seed.error());
  auto options = pipelineOptionsFrom(*parsed);
  if (!options) return reportError(options.error());

  auto tmpl = loadTemplateHead();
  if (!tmpl) return reportError(tmpl.error());
  synth::DeformOptions deform;
  deform.seed = uint64_t(*seed);
  auto head = synth::makeTemplateHead(*tmpl, deform);
  if (!head) return reportError(head.error());
  for (const auto& [yaw, stem] : {std::pair{0.0f, "front"}, std::pair{90.0f, "profile"}}) {
    synth::PhotoOptions po;
    po.width = 960;
    po.height = 1200;
    po.yaw_deg = yaw;
    po.seed = uint64_t(*seed);
    auto photo = synth::renderPhoto(*head, po);
    if (!photo) return reportError(photo.error());
    if (auto st = synth::writePhoto(*photo, dir, stem, "jpg", "template"); !st)
      return reportError(st.error());
  }
  std::cout << "sample pair: " << (dir / "front.jpg").string() << ", "
            << (dir / "profile.jpg").string() << "\n";

  auto pipeline = Pipeline::create(*options);
  if (!pipeline) return reportError(pipeline.error());
  PipelineOutputs out{dir / "head.glb", dir / "report.json", dir};
  auto result = pipeline->build(dir / "front.jpg", dir / "profile.jpg", out);
  if (!result) return reportError(result.error());
  std::cout << "wrote " << out.glb.string() << " (" << result->glb_bytes / 1024 << " KiB) in "
            << int(result->wall_ms) << " ms, quality " << result->quality << "; report "
            << out.report.string() << "\n";
  return 0;
}

}  // namespace
PHOTOHEAD_COMMAND("demo", "the main job: build a head end to end from a generated sample pair",
                  runDemo);
}  // namespace ph::cli
