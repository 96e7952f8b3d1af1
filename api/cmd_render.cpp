// photohead render HEAD.glb --yaw DEG [--pitch DEG] [--size N] [--supersample K] -o view.png
// An orthographic view of a GLB, framed on the mesh's projected bounds, default light.

#include <chrono>
#include <cmath>
#include <iostream>

#include "api/args.h"
#include "api/command.h"
#include "core/camera.h"
#include "core/image.h"
#include "gltf/gltf_mesh.h"
#include "gltf/gltf_scene.h"
#include "render/renderer.h"

namespace ph::cli {
namespace {

constexpr const char* kUsage =
    "usage: photohead render HEAD.glb --yaw DEG [--pitch DEG] [--size N] [--supersample K]\n"
    "                        [--background R,G,B] [--time] -o VIEW.png\n"
    "  Renders the GLB orthographically from yaw DEG about +Y (0: the face, 90: from the\n"
    "  person's left, +X) and pitch DEG (> 0: from above), framed on its bounds.\n"
    "  --size 512  --supersample 2 (1..4)  --background 1,1,1 (linear 0..1)\n";

// Orthographic camera looking at the mesh from (yaw, pitch), the projected bounds filling
// `fill` of the square image.
Camera frameMesh(const Mesh& mesh, float yaw, float pitch, int size, float fill) {
  const Vec3f centre = mesh.bounds().center();
  Camera unit = Camera::orbitOrthographic(yaw, pitch, centre, 1.0f, size, size);
  float x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const Vec3f& p : mesh.positions()) {
    const Vec3f c = unit.toCamera(p);
    x0 = std::min(x0, c.x());
    x1 = std::max(x1, c.x());
    y0 = std::min(y0, c.y());
    y1 = std::max(y1, c.y());
  }
  const float extent = std::max({x1 - x0, y1 - y0, 1e-6f});
  Camera cam = Camera::orbitOrthographic(yaw, pitch, centre, fill * size / extent, size, size);
  // Centre the projected box, not the 3D box centre.
  cam.cx -= cam.fx * 0.5f * (x0 + x1);
  cam.cy -= cam.fy * 0.5f * (y0 + y1);
  return cam;
}

int runRender(const Args& args) {
  auto parsed = ParsedArgs::parse(args, {"--help", "--time"});
  if (!parsed.ok()) return reportError(parsed.error());
  if (parsed->has("--help")) {
    std::cout << kUsage;
    return 0;
  }
  if (parsed->positionals().size() != 1 || !parsed->has("-o")) {
    std::cerr << kUsage;  // missing arguments are a usage error, as for every subcommand
    return 2;
  }
  auto yaw = parsed->getDouble("--yaw", 0.0);
  auto pitch = parsed->getDouble("--pitch", 0.0);
  auto size = parsed->getInt("--size", 512);
  auto ss = parsed->getInt("--supersample", 2);
  for (const Error* e : {yaw.ok() ? nullptr : &yaw.error(), pitch.ok() ? nullptr : &pitch.error(),
                         size.ok() ? nullptr : &size.error(), ss.ok() ? nullptr : &ss.error()})
    if (e) return reportError(*e);
  if (*size < 16 || *size > 8192)
    return reportError(makeError(ErrorCode::kInvalidArgument, "--size must be 16..8192"));
  RenderOptions options;
  options.supersample = *ss;
  options.background = Vec3f(1, 1, 1);
  if (auto bg = parsed->get("--background")) {
    float r, g, b;
    if (std::sscanf(bg->c_str(), "%f,%f,%f", &r, &g, &b) != 3)
      return reportError(makeError(ErrorCode::kInvalidArgument, "--background expects R,G,B"));
    options.background = Vec3f(r, g, b);
  }

  auto scene = readGlbFile(parsed->positionals()[0]);
  if (!scene.ok()) return reportError(scene.error());
  auto flat = flattenScene(*scene);
  if (!flat.ok()) return reportError(flat.error());
  for (size_t p = 0; p < flat->part_image.size(); ++p) {
    PartMaterial m;
    m.color = flat->part_color[p].cwiseMax(0.0f).cwiseMin(1.0f);
    if (flat->part_image[p] >= 0 && flat->part_image[p] < int(flat->images.size()))
      m.texture = &flat->images[flat->part_image[p]];
    options.part_materials.push_back(m);
  }
  const Camera cam = frameMesh(flat->mesh, float(*yaw), float(*pitch), *size, 0.9f);
  const auto t0 = std::chrono::steady_clock::now();
  auto result = renderMesh(flat->mesh, cam, options);
  const auto t1 = std::chrono::steady_clock::now();
  if (!result.ok()) return reportError(result.error());
  if (parsed->has("--time"))
    std::cerr << "render: " << flat->mesh.numFaces() << " triangles, " << *size << "x" << *size
              << " x" << *ss * *ss << " samples, "
              << std::chrono::duration<double, std::milli>(t1 - t0).count() << " ms\n";
  const Status written = writeImage(result->color, *parsed->get("-o"));
  if (!written.ok()) return reportError(written.error());
  return 0;
}

}  // namespace

PHOTOHEAD_COMMAND("render", "render a GLB head orthographically to a PNG (--yaw, --pitch, --size)",
                  runRender);

}  // namespace ph::cli
