// photohead animate HEAD.glb STREAM.fap -o ANIMATED.glb [--name fap]
// photohead animate HEAD.glb --text "你好，<joy=50>欢迎您！" -o ANIMATED.glb [--write-stream
// OUT.fap] photohead animate --template STREAM.fap -o ANIMATED.glb Plays an MPEG-4 .fap stream (or
// a talking-head stream made from tagged text) on a photohead head: morph weights and node
// rotations at the stream's frame rate, as a glTF animation.
// --template rigs the generic template head first.

#include <iostream>

#include "api/args.h"
#include "api/command.h"
#include "gltf/gltf_scene.h"
#include "head/template_head.h"
#include "rig/face_rig.h"
#include "rig/fap_stream.h"
#include "rig/rig_gltf.h"
#include "rig/talking_head.h"

namespace ph::cli {
namespace {

constexpr const char* kUsage =
    "usage: photohead animate HEAD.glb STREAM.fap -o ANIMATED.glb [--name fap]\n"
    "       photohead animate HEAD.glb --text TEXT -o ANIMATED.glb [--write-stream OUT.fap]\n"
    "       photohead animate --template STREAM.fap -o ANIMATED.glb\n"
    "  HEAD.glb is a photohead head (its scene extras carry the FAP rig). STREAM.fap is an\n"
    "  MPEG-4 FAP text stream ('2.1 NAME FPS FRAMES', then per frame a 68-value mask line and a\n"
    "  line 'FRAME values...'). The animation plays at the stream's frame rate.\n"
    "  --text TEXT    make the stream from tagged Chinese text or pinyin (paper §5: visemes at\n"
    "                 25 fps, <joy=50>-style expression tags, blinks); synthetic timing and a\n"
    "                 built-in table of ~250 common characters (write others in pinyin)\n"
    "  --write-stream OUT.fap  also save the stream that was played\n"
    "  --template     rig the generic template head instead of reading HEAD.glb\n";

Expected<GltfScene> templateRigScene() {
  auto head = loadTemplateHead();
  if (!head) return head.error();
  auto rig = rig::buildRig(*head, head->mesh);
  if (!rig) return rig.error();
  return rig::rigToGltf(head->mesh, *rig, &head->skin_texture, &head->eye_texture);
}

int runAnimate(const Args& args) {
  auto parsed = ParsedArgs::parse(args, {"--help", "--template"});
  if (!parsed) return reportError(parsed.error());
  const bool from_template = parsed->has("--template");
  const bool from_text = parsed->get("--text").has_value();
  const size_t want = (from_template ? 0 : 1) + (from_text ? 0 : 1);
  if (parsed->has("--help") || parsed->positionals().size() != want || !parsed->get("-o")) {
    std::cerr << kUsage;
    return parsed->has("--help") ? 0 : 2;
  }
  Expected<rig::FapStream> stream = rig::FapStream{};
  if (from_text) {
    auto th = rig::talkingHead(*parsed->get("--text"));
    if (!th) return reportError(th.error());
    stream = std::move(th->stream);
  } else {
    stream = rig::readFapStream(parsed->positionals().back());
  }
  if (!stream) return reportError(stream.error());
  if (auto out = parsed->get("--write-stream"))
    if (Status s = rig::writeFapStream(*stream, *out); !s) return reportError(s.error());
  auto scene = from_template ? templateRigScene() : readGlbFile(parsed->positionals()[0]);
  if (!scene) return reportError(scene.error());
  if (Status s = rig::addFapAnimation(*scene, *stream, parsed->getOr("--name", "fap")); !s)
    return reportError(s.error());
  if (Status s = writeGlbFile(*scene, *parsed->get("-o")); !s) return reportError(s.error());
  std::cout << "animated " << stream->frames.size() << " frames at " << stream->fps << " fps ("
            << stream->duration() << " s) -> " << *parsed->get("-o") << "\n";
  return 0;
}

}  // namespace
PHOTOHEAD_COMMAND("animate", "play an MPEG-4 .fap stream on a rigged head GLB (glTF animation)",
                  runAnimate);
}  // namespace ph::cli
