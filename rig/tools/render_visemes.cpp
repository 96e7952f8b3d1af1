// photohead_render_visemes OUT_DIR [SIZE]
// Renders the template head in the 16 Chinese visemes and the 6 basic expressions (and the
// neutral face) for review: OUT_DIR/viseme_NN_NAME.png, expression_N_NAME.png, and contact
// sheets visemes.png / expressions.png. Front view, slightly from below the eyes.

#include <cstdio>
#include <filesystem>
#include <string>

#include "core/image.h"
#include "head/template_head.h"
#include "render/renderer.h"
#include "rig/face_rig.h"
#include "rig/library.h"

namespace {

using namespace ph;

Expected<Image> renderPose(const TemplateHead& head, const rig::FaceRig& rig,
                           const rig::FapVector& f, int size) {
  Mesh posed = head.mesh;
  const auto p = rig::posePositions(rig, head.mesh.positions(), f);
  posed.setPositions(p);
  // Frame the face from brows to chin: 15 cm across, centred a little below the eyes.
  Camera cam = Camera::orbitOrthographic(0, 8, Vec3f(0, rig.eye_center_l.y() - 0.035f, 0.05f),
                                         float(size) / 0.15f, size, size);
  RenderOptions o;
  o.supersample = 2;
  o.background = Vec3f(0.93f, 0.93f, 0.93f);
  for (const std::string& part : head.mesh.partNames()) {
    PartMaterial m;
    if (part == "skin")
      m.texture = &head.skin_texture;
    else if (part == "eye_l" || part == "eye_r")
      m.texture = &head.eye_texture;
    else if (part == "mouth_cavity")
      m.color = Vec3f(0.25f, 0.05f, 0.05f);
    o.part_materials.push_back(m);
  }
  auto r = renderMesh(posed, cam, o);
  if (!r) return r.error();
  return std::move(r->color);
}

Image sheet(const std::vector<Image>& tiles, int cols) {
  const int w = tiles[0].width, h = tiles[0].height;
  const int rows = (int(tiles.size()) + cols - 1) / cols;
  Image out(w * cols, h * rows, 3, 255);
  for (size_t i = 0; i < tiles.size(); ++i)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 3; ++c)
          out.pixel(int(i % size_t(cols)) * w + x, int(i / size_t(cols)) * h + y)[c] =
              tiles[i].pixel(x, y)[c];
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: photohead_render_visemes OUT_DIR [SIZE]\n");
    return 2;
  }
  const std::filesystem::path out = argv[1];
  const int size = argc > 2 ? std::stoi(argv[2]) : 160;
  std::filesystem::create_directories(out);
  auto head = loadTemplateHead();
  if (!head) {
    std::fprintf(stderr, "%s\n", head.error().toString().c_str());
    return 1;
  }
  auto rig = rig::buildRig(*head, head->mesh);
  if (!rig) {
    std::fprintf(stderr, "%s\n", rig.error().toString().c_str());
    return 1;
  }
  std::vector<Image> vis, exprs;
  int i = 0;
  for (const auto& v : rig::chineseVisemes()) {
    auto img = renderPose(*head, *rig, v.faps, size);
    if (!img) return std::fprintf(stderr, "%s\n", img.error().toString().c_str()), 1;
    char name[128];
    std::snprintf(name, sizeof name, "viseme_%02d_%s.png", i++, std::string(v.name).c_str());
    if (Status s = writeImage(*img, out / name); !s)
      return std::fprintf(stderr, "%s\n", s.error().toString().c_str()), 1;
    vis.push_back(std::move(*img));
  }
  i = 0;
  for (const auto& e : rig::basicExpressions()) {
    auto img = renderPose(*head, *rig, e.faps, size);
    if (!img) return std::fprintf(stderr, "%s\n", img.error().toString().c_str()), 1;
    char name[128];
    std::snprintf(name, sizeof name, "expression_%d_%s.png", i++, std::string(e.name).c_str());
    if (Status s = writeImage(*img, out / name); !s)
      return std::fprintf(stderr, "%s\n", s.error().toString().c_str()), 1;
    exprs.push_back(std::move(*img));
  }
  if (Status s = writeImage(sheet(vis, 8), out / "visemes.png"); !s) return 1;
  if (Status s = writeImage(sheet(exprs, 7), out / "expressions.png"); !s) return 1;
  std::printf("wrote %zu visemes and %zu expressions to %s\n", vis.size(), exprs.size(),
              out.string().c_str());
  return 0;
}
