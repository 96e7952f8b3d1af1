// photohead export-template -o template.glb [--jpeg-quality Q]
// The generic template head as a GLB: one primitive per part, the skin and eye textures,
// FDP feature points in the head node's extras.

#include <iostream>
#include <map>

#include "api/args.h"
#include "api/command.h"
#include "gltf/gltf_mesh.h"
#include "gltf/gltf_scene.h"
#include "head/template_head.h"

namespace ph::cli {
namespace {

constexpr const char* kUsage =
    "usage: photohead export-template -o TEMPLATE.glb [--jpeg-quality 90]\n"
    "  Writes the template head (metres, +Y up, face along +Z) with its skin and eye textures.\n";

// Flat colours for parts the source model draws untextured (linear RGB).
Vec4f partColour(const std::string& part) {
  if (part == "mouth_cavity") return Vec4f(0.30f, 0.05f, 0.05f, 1);
  if (part.rfind("teeth", 0) == 0) return Vec4f(0.85f, 0.82f, 0.72f, 1);
  if (part == "tongue") return Vec4f(0.55f, 0.16f, 0.16f, 1);
  return Vec4f(0.8f, 0.8f, 0.8f, 1);
}

Expected<GltfScene> templateScene(const TemplateHead& head, int jpeg_quality) {
  GltfScene scene;
  scene.copyright =
      "photohead template derived from assimp-testmodels Collada/human.zae (BSD-3-Clause)";
  scene.asset_extras = {
      {"photohead", {{"kind", "template"}, {"units", "metres"}, {"up", "+Y"}, {"front", "+Z"}}}};
  int skin_image = -1, eye_image = -1;
  if (!head.skin_texture.empty()) {
    auto im = makeGltfImage(head.skin_texture, "jpg", "skin", jpeg_quality);
    if (!im.ok()) return im.error();
    skin_image = int(scene.images.size());
    scene.images.push_back(std::move(im).value());
  }
  if (!head.eye_texture.empty()) {
    auto im = makeGltfImage(head.eye_texture, "jpg", "eye", jpeg_quality);
    if (!im.ok()) return im.error();
    eye_image = int(scene.images.size());
    scene.images.push_back(std::move(im).value());
  }
  MeshToGltfOptions opt;
  for (const std::string& part : head.mesh.partNames()) {
    GltfMaterial m;
    m.name = part;
    if (part == "skin" && skin_image >= 0) {
      m.base_color_image = skin_image;
      m.roughness = 0.7f;
    } else if ((part == "eye_l" || part == "eye_r") && eye_image >= 0) {
      m.base_color_image = eye_image;
      m.roughness = 0.6f;
    } else {
      m.base_color_factor = partColour(part);
      m.roughness = 0.8f;
      // The mouth interior is seen from inside.
      m.double_sided = part == "mouth_cavity";
    }
    opt.part_materials.push_back(int(scene.materials.size()));
    scene.materials.push_back(std::move(m));
  }
  auto mesh = meshToGltf(head.mesh, "template_head", opt);
  if (!mesh.ok()) return mesh.error();
  scene.meshes.push_back(std::move(mesh).value());
  GltfNode node;
  node.name = "head";
  node.mesh = 0;
  nlohmann::json fdp = nlohmann::json::object();
  for (const FeaturePoint& f : head.fdp) {
    const Vec3f p = f.point.position(head.mesh);
    fdp[f.id] = {p.x(), p.y(), p.z()};
  }
  node.extras = {{"fdp", std::move(fdp)}};
  scene.nodes.push_back(std::move(node));
  scene.roots = {0};
  return scene;
}

int runExportTemplate(const Args& args) {
  auto parsed = ParsedArgs::parse(args, {"--help"});
  if (!parsed.ok()) return reportError(parsed.error());
  if (parsed->has("--help")) {
    std::cout << kUsage;
    return 0;
  }
  if (!parsed->has("-o") || !parsed->positionals().empty()) {
    std::cerr << kUsage;
    return reportError(
        makeError(ErrorCode::kInvalidArgument, "export-template needs -o TEMPLATE.glb"));
  }
  auto quality = parsed->getInt("--jpeg-quality", 90);
  if (!quality.ok()) return reportError(quality.error());
  if (*quality < 1 || *quality > 100)
    return reportError(makeError(ErrorCode::kInvalidArgument, "--jpeg-quality must be 1..100"));
  auto head = loadTemplateHead();
  if (!head.ok()) return reportError(head.error());
  auto scene = templateScene(*head, *quality);
  if (!scene.ok()) return reportError(scene.error());
  const Status written = writeGlbFile(*scene, *parsed->get("-o"));
  if (!written.ok()) return reportError(written.error());
  return 0;
}

}  // namespace

PHOTOHEAD_COMMAND("export-template", "write the generic template head as a GLB (-o template.glb)",
                  runExportTemplate);

}  // namespace ph::cli
