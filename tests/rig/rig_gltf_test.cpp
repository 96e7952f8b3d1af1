#include "rig/rig_gltf.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "tests/gltf/validator.h"
#include "tests/rig/synthetic_head.h"

namespace ph::rig {
namespace {

using json = nlohmann::json;

std::string run(const std::string& cmd) {
  std::string out;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    pclose(p);
  }
  return out;
}

std::filesystem::path writeTemp(const std::vector<uint8_t>& bytes, const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("photohead_rig_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto file = dir / name;
  std::ofstream f(file, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  return file;
}

// {"meshes": [{"name", "morphTargets"}], "animations": [...]} from three.js, or null.
json threeLoad(const std::filesystem::path& glb) {
  const std::string script = std::string(PHOTOHEAD_SOURCE_DIR) + "/tests/rig/three_load.mjs";
  const std::string out = run("node '" + script + "' '" + ph::testing::npmModulesDir().string() +
                              "' '" + glb.string() + "' 2>&1");
  const auto line = out.rfind("{\"meshes\"");
  return line == std::string::npos ? json() : json::parse(out.substr(line), nullptr, false);
}

std::string threeUnavailable() {
  if (std::system("command -v node >/dev/null 2>&1") != 0) return "node is not installed";
  if (!std::filesystem::exists(ph::testing::npmModulesDir() / "three" / "package.json"))
    return "npm three missing under .cache/npm (deploy/setup.sh)";
  return {};
}

// Blender's glTF importer in background mode; null when Blender is missing.
json blenderImport(const std::filesystem::path& glb) {
  const std::string script = std::string(PHOTOHEAD_SOURCE_DIR) + "/tests/rig/blender_shape_keys.py";
  const std::string out = run("blender -b --factory-startup --python-exit-code 3 -P '" + script +
                              "' -- '" + glb.string() + "' 2>&1");
  const auto at = out.find("SHAPEKEYS ");
  if (at == std::string::npos) return json();
  const auto end = out.find('\n', at);
  return json::parse(out.substr(at + 10, end - at - 10), nullptr, false);
}

// A 2048 x 2048 RGB version of the template skin (bilinear), the size the product ships.
Image resized(const Image& src, int size) {
  Image out(size, size, 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const float sx = (float(x) + 0.5f) * float(src.width) / float(size) - 0.5f;
      const float sy = (float(y) + 0.5f) * float(src.height) / float(size) - 0.5f;
      const int x0 = std::clamp(int(std::floor(sx)), 0, src.width - 1),
                y0 = std::clamp(int(std::floor(sy)), 0, src.height - 1);
      const int x1 = std::min(x0 + 1, src.width - 1), y1 = std::min(y0 + 1, src.height - 1);
      const float fx = std::clamp(sx - float(x0), 0.0f, 1.0f),
                  fy = std::clamp(sy - float(y0), 0.0f, 1.0f);
      for (int c = 0; c < 3; ++c) {
        auto at = [&](int xx, int yy) {
          return float(src.pixel(xx, yy)[std::min(c, src.channels - 1)]);
        };
        const float v = (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x1, y0)) +
                        fy * ((1 - fx) * at(x0, y1) + fx * at(x1, y1));
        out.pixel(x, y)[c] = uint8_t(std::clamp(v + 0.5f, 0.0f, 255.0f));
      }
    }
  return out;
}

FapStream blinkAndTalk(int frames) {
  FapStream s;
  s.name = "test";
  s.fps = 25;
  for (int k = 0; k < frames; ++k) {
    FapFrame f;
    f.number = k;
    f.set(3, 300.0f * float(k % 5));
    f.set(19, k == 3 ? 1024.0f : 0.0f);
    f.set(20, k == 3 ? 1024.0f : 0.0f);
    f.set(49, 5000.0f * float(k));
    f.set(23, -8000.0f);
    s.frames.push_back(f);
  }
  return s;
}

struct Built {
  std::vector<uint8_t> glb;
  GltfScene scene;
  FaceRig rig;
  size_t face_targets = 0;
};

Built build(const TemplateHead& h, const Image* skin, const Image* eye) {
  Built b;
  auto rig = buildRig(h, h.mesh);
  EXPECT_TRUE(rig.ok()) << rig.error().toString();
  b.rig = std::move(*rig);
  auto scene = rigToGltf(h.mesh, b.rig, skin, eye);
  EXPECT_TRUE(scene.ok()) << scene.error().toString();
  b.scene = std::move(*scene);
  b.face_targets = b.scene.meshes[0].target_names.size();
  auto glb = writeGlb(b.scene);
  EXPECT_TRUE(glb.ok()) << glb.error().toString();
  b.glb = std::move(*glb);
  return b;
}

void expectValid(const std::vector<uint8_t>& glb, const std::string& name) {
  if (const std::string why = ph::testing::validatorUnavailable(); !why.empty()) {
    std::printf("skipping the validator: %s\n", why.c_str());
    return;
  }
  const json report = ph::testing::validateGlb(glb, name);
  ASSERT_TRUE(report.is_object()) << "validator produced no report";
  EXPECT_EQ(report["errors"], 0) << report.dump(2);
  EXPECT_EQ(report["warnings"], 0) << report.dump(2);
  std::printf("validator (%s): %d errors, %d warnings\n", name.c_str(), report["errors"].get<int>(),
              report["warnings"].get<int>());
}

TEST(RigGltf, SceneLayoutAndExtras) {
  const TemplateHead h = testing::syntheticHead();
  const Built b = build(h, nullptr, nullptr);
  ASSERT_EQ(b.scene.meshes.size(), 3u);
  EXPECT_EQ(b.scene.meshes[0].name, "face");
  std::set<std::string> names(b.scene.meshes[0].target_names.begin(),
                              b.scene.meshes[0].target_names.end());
  for (const char* n : {"open_jaw", "close_t_l_eyelid", "stretch_l_cornerlip", "raise_b_midlip_o",
                        "jawOpen", "eyeBlinkLeft", "mouthSmileLeft"})
    EXPECT_TRUE(names.count(n)) << n;
  EXPECT_FALSE(names.count("head_yaw"));  // a node rotation, not a morph
  const json& x = b.scene.scene_extras["photohead_rig"];
  EXPECT_EQ(x["fap_table"].size(), 68u);
  EXPECT_EQ(x["visemes"].size(), 16u);
  EXPECT_EQ(x["fap1_visemes"].size(), 15u);
  EXPECT_EQ(x["expressions"].size(), 7u);
  EXPECT_EQ(x["visemes"][1]["f3_f68"].size(), 66u);
  EXPECT_EQ(x["arkit"].size(), 52u);
  EXPECT_NEAR(x["fapu"]["MNS0"].get<float>(), b.rig.fapu.mns0, 1e-7f);
  EXPECT_FALSE(x["fdp"].empty());
  // Eyes hang at their centres so node rotations turn them in place.
  const GltfNode* eye = nullptr;
  for (const GltfNode& n : b.scene.nodes)
    if (n.name == "eye_l") eye = &n;
  ASSERT_TRUE(eye);
  EXPECT_TRUE((eye->translation + b.rig.head_pivot).isApprox(b.rig.eye_center_l, 1e-5f));
}

TEST(RigGltf, SyntheticHeadValidatesAndLoadsInThree) {
  const TemplateHead h = testing::syntheticHead();
  Built b = build(h, nullptr, nullptr);
  expectValid(b.glb, "synthetic_rig");
  ASSERT_TRUE(addFapAnimation(b.scene, blinkAndTalk(10)).ok());
  auto anim = writeGlb(b.scene);
  ASSERT_TRUE(anim.ok());
  expectValid(*anim, "synthetic_animated");
  if (const std::string why = threeUnavailable(); !why.empty()) GTEST_SKIP() << why;
  const json t = threeLoad(writeTemp(*anim, "synthetic_animated.glb"));
  ASSERT_TRUE(t.is_object()) << "three.js could not load the GLB";
  bool face = false;
  for (const auto& m : t["meshes"]) {
    if (m["parent"] != "face" && m["name"] != "face") continue;
    face = true;
    std::set<std::string> keys;
    for (const auto& k : m["morphTargets"]) keys.insert(k.get<std::string>());
    EXPECT_TRUE(keys.count("open_jaw"));
    EXPECT_TRUE(keys.count("close_t_r_eyelid"));
    EXPECT_EQ(keys.size(), b.face_targets);
  }
  EXPECT_TRUE(face) << t.dump();
  ASSERT_EQ(t["animations"].size(), 1u);
  EXPECT_NEAR(t["animations"][0]["duration"].get<double>(), 9.0 / 25.0, 1e-4);
}

TEST(RigGltf, AnimationChannelsFollowTheStream) {
  const TemplateHead h = testing::syntheticHead();
  Built b = build(h, nullptr, nullptr);
  auto back = readGlb(b.glb);  // what `photohead animate` starts from
  ASSERT_TRUE(back.ok()) << back.error().toString();
  const FapStream s = blinkAndTalk(6);
  ASSERT_TRUE(addFapAnimation(*back, s).ok());
  ASSERT_EQ(back->animations.size(), 1u);
  const GltfAnimation& a = back->animations[0];
  const GltfChannel* weights = nullptr;
  const GltfChannel* head = nullptr;
  for (const GltfChannel& c : a.channels) {
    if (c.path == GltfPath::kWeights && back->nodes[size_t(c.node)].name == "face") weights = &c;
    if (c.path == GltfPath::kRotation && back->nodes[size_t(c.node)].name == "head") head = &c;
  }
  ASSERT_TRUE(weights && head);
  ASSERT_EQ(weights->times.size(), 6u);
  EXPECT_NEAR(weights->times[5], 5.0f / 25.0f, 1e-6f);
  const auto& tn = back->meshes[size_t(back->nodes[size_t(weights->node)].mesh)].target_names;
  const size_t jaw = size_t(std::find(tn.begin(), tn.end(), "open_jaw") - tn.begin());
  const size_t lid = size_t(std::find(tn.begin(), tn.end(), "close_t_l_eyelid") - tn.begin());
  ASSERT_LT(jaw, tn.size());
  EXPECT_NEAR(weights->values[2 * tn.size() + jaw], 600.0f / 1024.0f, 1e-5f);  // frame 2: 600 MNS
  EXPECT_NEAR(weights->values[3 * tn.size() + lid], 1.0f, 1e-5f);              // frame 3: blink
  // Frame 4: head yaw 20000 AU = 0.2 rad about +Y.
  const Eigen::Quaternionf q(head->values[4 * 4 + 3], head->values[4 * 4], head->values[4 * 4 + 1],
                             head->values[4 * 4 + 2]);
  EXPECT_NEAR(Eigen::AngleAxisf(q).angle(), 0.2f, 1e-4f);
  EXPECT_GT(Eigen::AngleAxisf(q).axis().y(), 0.99f);
  EXPECT_EQ(addFapAnimation(*back, FapStream{}).code(), ErrorCode::kInvalidArgument);
  GltfScene plain;
  EXPECT_EQ(addFapAnimation(plain, s).code(), ErrorCode::kInvalidArgument);
}

// The shipped configuration: the derived template, a 2048^2 JPEG skin, the full rig.
TEST(RigGltf, TemplateHeadBudgetValidatorThreeAndBlender) {
  auto h = loadTemplateHead();
  if (!h.ok()) GTEST_SKIP() << "template head not installed: " << h.error().toString();
  const Image skin = resized(h->skin_texture, 2048);
  Built b = build(*h, &skin, &h->eye_texture);
  std::printf(
      "template GLB: %zu bytes, %zu face morph targets (%zu FAP + ARKit), %zu rig targets\n",
      b.glb.size(), b.face_targets, b.rig.targets.size(), b.rig.targets.size());
  for (const auto& [fap, why] : b.rig.skipped)
    std::printf("  skipped FAP %d %s: %s\n", fap, std::string(fapInfo(fap).name).c_str(),
                why.c_str());
  EXPECT_LE(b.glb.size(), 4u * 1024u * 1024u);
  expectValid(b.glb, "template_rig");
  const auto file = writeTemp(b.glb, "template_rig.glb");
  if (threeUnavailable().empty()) {
    const json t = threeLoad(file);
    ASSERT_TRUE(t.is_object()) << "three.js could not load the GLB";
    bool found = false;
    for (const auto& m : t["meshes"])
      for (const auto& k : m["morphTargets"]) found |= k == "open_jaw";
    EXPECT_TRUE(found) << t.dump();
  }
  if (std::system("command -v blender >/dev/null 2>&1") != 0) {
    std::printf("skipping Blender: blender is not installed (apt-get install blender)\n");
    return;
  }
  const json bl = blenderImport(file);
  ASSERT_TRUE(bl.is_object()) << "Blender did not import the GLB";
  size_t face_keys = 0;
  for (const auto& o : bl["objects"])
    if (o["name"].get<std::string>().rfind("face", 0) == 0) face_keys = o["shape_keys"].size();
  EXPECT_EQ(face_keys, b.face_targets + 1) << bl.dump();  // + the Basis key
  std::printf("blender: face mesh has %zu shape keys\n", face_keys);
}

}  // namespace
}  // namespace ph::rig
