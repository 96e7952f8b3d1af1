// `photohead export-template` end to end: the template GLB passes the Khronos validator and
// reads back as the template mesh with its parts and textures.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/assets.h"
#include "gltf/gltf_mesh.h"
#include "gltf/gltf_scene.h"
#include "head/template_head.h"
#include "tests/gltf/validator.h"
#include "tests/render/test_meshes.h"

namespace ph {
namespace {

TEST(TemplateGlb, ExportsValidGlbThatReadsBackAsTheTemplate) {
  auto head = loadTemplateHead();
  if (!head.ok() && head.code() == ErrorCode::kAssetMissing)
    GTEST_SKIP() << "template asset not installed: " << head.error().toString();
  ASSERT_TRUE(head.ok()) << head.error().toString();
  const auto out = std::filesystem::temp_directory_path() /
                   ("photohead_template_" + std::to_string(::getpid()) + ".glb");
  const std::string cmd =
      std::string("'") + PHOTOHEAD_CLI + "' export-template -o '" + out.string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream f(out, std::ios::binary);
  const std::vector<uint8_t> glb((std::istreambuf_iterator<char>(f)),
                                 std::istreambuf_iterator<char>());
  std::filesystem::remove(out);
  ASSERT_GT(glb.size(), 1000u);

  auto scene = readGlb(glb);
  ASSERT_TRUE(scene.ok()) << scene.error().toString();
  ASSERT_EQ(scene->meshes.size(), 1u);
  auto mesh = meshFromGltf(scene->meshes[0], scene->materials);
  ASSERT_TRUE(mesh.ok()) << mesh.error().toString();
  const Mesh& t = head->mesh;
  ASSERT_EQ(mesh->mesh.numVertices(), t.numVertices());
  ASSERT_EQ(mesh->mesh.numFaces(), t.numFaces());
  for (int v = 0; v < t.numVertices(); ++v) ASSERT_EQ(mesh->mesh.positions()[v], t.positions()[v]);
  // Every template part with faces is a primitive, eyes included.
  for (const std::string& part : t.partNames())
    if (!t.partFaces(part).empty()) EXPECT_GE(mesh->mesh.partIndex(part), 0) << part;
  EXPECT_GE(mesh->mesh.partIndex("eye_l"), 0);
  EXPECT_GE(mesh->mesh.partIndex("eye_r"), 0);
  // The skin material carries the skin texture.
  const int skin = mesh->part_materials[mesh->mesh.partIndex("skin")];
  ASSERT_GE(skin, 0);
  const int img = scene->materials[skin].base_color_image;
  ASSERT_GE(img, 0);
  ImageReadOptions read;
  read.min_dimension = 1;
  auto decoded = decodeImage(scene->images[img].bytes, read);
  ASSERT_TRUE(decoded.ok());
  EXPECT_EQ(decoded->width, head->skin_texture.width);
  EXPECT_EQ(decoded->height, head->skin_texture.height);

  if (const std::string why = testing::validatorUnavailable(); !why.empty()) GTEST_SKIP() << why;
  const nlohmann::json report = testing::validateGlb(glb, "template");
  ASSERT_TRUE(report.is_object()) << "validator produced no report";
  EXPECT_EQ(report["errors"], 0) << report.dump(2);
  EXPECT_EQ(report["warnings"], 0) << report.dump(2);
  std::printf("template GLB: %zu bytes; validator: %s\n", glb.size(), report.dump().c_str());
}

// `photohead render` frames the mesh: a sphere's silhouette is a centred disc of 90% of the image.
TEST(RenderCommand, FramesASphereAsACentredDisc) {
  const Mesh sphere = testing::makeSphere(0.3f, 48, 96, Vec3f(1.0f, 2.0f, -0.5f));
  GltfScene s;
  GltfMaterial red;
  red.base_color_factor = Vec4f(0.9f, 0.1f, 0.1f, 1);
  s.materials.push_back(red);
  MeshToGltfOptions opt;
  opt.part_materials = {0};
  s.meshes.push_back(std::move(meshToGltf(sphere, "sphere", opt)).value());
  GltfNode n;
  n.mesh = 0;
  s.nodes.push_back(n);
  s.roots = {0};
  const auto dir = std::filesystem::temp_directory_path() /
                   ("photohead_render_cmd_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(writeGlbFile(s, dir / "sphere.glb").ok());
  for (int yaw : {0, 90}) {
    const std::string png = (dir / ("view" + std::to_string(yaw) + ".png")).string();
    const std::string cmd = std::string("'") + PHOTOHEAD_CLI + "' render '" +
                            (dir / "sphere.glb").string() + "' --yaw " + std::to_string(yaw) +
                            " --size 200 --supersample 1 -o '" + png + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    auto im = readImage(png);
    ASSERT_TRUE(im.ok()) << im.error().toString();
    ASSERT_EQ(im->width, 200);
    int covered = 0;
    double cx = 0, cy = 0;
    for (int y = 0; y < 200; ++y)
      for (int x = 0; x < 200; ++x) {
        const uint8_t* p = im->pixel(x, y);
        if (p[1] < 200) {  // white background, red sphere
          ++covered;
          cx += x + 0.5;
          cy += y + 0.5;
          EXPECT_GT(p[0], p[1]);
        }
      }
    // The sphere's outline is a 96-gon at most, slightly inside the circle.
    const double disc = 3.14159265 * 90.0 * 90.0;
    EXPECT_NEAR(covered, disc, 0.02 * disc) << "yaw " << yaw;
    EXPECT_NEAR(cx / covered, 100.0, 0.5);
    EXPECT_NEAR(cy / covered, 100.0, 0.5);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ph
