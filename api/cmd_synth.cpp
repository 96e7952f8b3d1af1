// photohead synth: writes a synthetic front/profile photo pair with ground truth (for tests,
// benchmarks and demos).
#include <filesystem>
#include <iostream>

#include "api/args.h"
#include "api/command.h"
#include "head/template_head.h"
#include "synth/synth.h"

namespace {

constexpr const char* kUsage = R"(usage: photohead synth --out DIR [options]

Writes DIR/front.<fmt>, DIR/profile.<fmt>, their *_mask.png and *.json ground truth
(camera, landmarks in iBUG/FDP/profile ids, head height).

options:
  --source template|ict    head source (default template)
  --ict-dir DIR            ICT-FaceKit folder (required for --source ict)
  --seed N                 deformation/identity, background and strand seed (default 1)
  --width W --height H     image size (default 480 x 600)
  --background plain|cluttered   (default plain)
  --hair N                 number of hair-like strands (default 0)
  --pinhole                pinhole camera (85 mm equivalent) instead of orthographic
  --profile-yaw DEG        yaw of the profile photo (default 90)
  --views LIST             comma-separated subset of front,profile (default both)
  --head-fraction F        head height / image height (default 0.55)
  --offset-x F --offset-y F  head centre offset, fraction of the image (default 0, -0.04)
  --empty                  write the background alone as DIR/empty.<fmt> (no head)
  --format png|jpg         (default png)
)";

int runSynth(const ph::cli::Args& args) {
  using namespace ph;
  auto parsed = cli::ParsedArgs::parse(args, {"--pinhole", "--help", "--empty"});
  if (!parsed) return cli::reportError(parsed.error());
  if (parsed->has("--help")) {
    std::cout << kUsage;
    return 0;
  }
  const auto out_dir = parsed->get("--out");
  if (!out_dir)
    return cli::reportError(makeError(ErrorCode::kInvalidArgument, "--out DIR is required"));
  auto seed = parsed->getInt("--seed", 1);
  auto width = parsed->getInt("--width", 480);
  auto height = parsed->getInt("--height", 600);
  auto hair = parsed->getInt("--hair", 0);
  auto yaw = parsed->getDouble("--profile-yaw", 90.0);
  auto fraction = parsed->getDouble("--head-fraction", 0.55);
  auto off_x = parsed->getDouble("--offset-x", 0.0);
  auto off_y = parsed->getDouble("--offset-y", -0.04);
  for (const Error* e : {seed ? nullptr : &seed.error(), width ? nullptr : &width.error(),
                         height ? nullptr : &height.error(), hair ? nullptr : &hair.error(),
                         yaw ? nullptr : &yaw.error(), fraction ? nullptr : &fraction.error(),
                         off_x ? nullptr : &off_x.error(), off_y ? nullptr : &off_y.error()})
    if (e) return cli::reportError(*e);
  const std::string views = parsed->getOr("--views", "front,profile");
  const std::string source = parsed->getOr("--source", "template");
  const std::string format = parsed->getOr("--format", "png");
  const std::string background = parsed->getOr("--background", "plain");
  if (background != "plain" && background != "cluttered")
    return cli::reportError(
        makeError(ErrorCode::kInvalidArgument, "--background must be plain or cluttered"));

  synth::PhotoOptions po;
  po.width = *width;
  po.height = *height;
  po.seed = uint64_t(*seed);
  po.hair_strands = *hair;
  po.head_fraction = float(*fraction);
  po.head_offset = Vec2f(float(*off_x), float(*off_y));
  po.background =
      background == "cluttered" ? synth::Background::kCluttered : synth::Background::kPlain;
  if (parsed->has("--pinhole")) po.projection = Projection::kPinhole;
  if (parsed->has("--empty")) {
    auto bg = synth::renderBackground(po);
    if (!bg) return cli::reportError(bg.error());
    std::filesystem::create_directories(*out_dir);
    if (Status s = writeImage(*bg, std::filesystem::path(*out_dir) / ("empty." + format)); !s)
      return cli::reportError(s.error());
    return 0;
  }

  Expected<synth::SynthHead> head =
      makeError(ErrorCode::kInvalidArgument, "--source must be template or ict");
  if (source == "template") {
    auto tmpl = loadTemplateHead();
    if (!tmpl) return cli::reportError(tmpl.error());
    synth::DeformOptions deform;
    deform.seed = uint64_t(*seed);
    head = synth::makeTemplateHead(*tmpl, deform);
  } else if (source == "ict") {
    const auto dir = parsed->get("--ict-dir");
    if (!dir)
      return cli::reportError(
          makeError(ErrorCode::kInvalidArgument, "--source ict needs --ict-dir DIR"));
    auto model = synth::loadIctModel(*dir);
    if (!model) return cli::reportError(model.error());
    synth::IctOptions io;
    io.seed = uint64_t(*seed);
    head = synth::makeIctHead(*model, io);
  }
  if (!head) return cli::reportError(head.error());

  for (const auto& [stem, view_yaw] :
       {std::pair<std::string, float>{"front", 0.0f}, {"profile", float(*yaw)}}) {
    if (views.find(stem) == std::string::npos) continue;
    po.yaw_deg = view_yaw;
    auto photo = synth::renderPhoto(*head, po);
    if (!photo) return cli::reportError(photo.error());
    if (Status s = synth::writePhoto(*photo, *out_dir, stem, format, head->source); !s)
      return cli::reportError(s.error());
  }
  std::cout << "wrote " << views << " photos to " << *out_dir << " with masks and ground truth\n";
  return 0;
}

}  // namespace

PHOTOHEAD_COMMAND("synth", "write a synthetic front/profile photo pair with ground truth",
                  runSynth);
