// Equivalence of photohead's FaceLandmark68Net with @vladmandic/face-api run in Node.
#include "landmarks/landmark68_net.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "core/assets.h"
#include "core/image.h"

namespace ph {
namespace {

namespace fs = std::filesystem;

// Runs the reference script on the crops; empty json when node or the npm packages are absent.
nlohmann::json runReference(const std::vector<std::vector<uint8_t>>& crops, std::string* why) {
  const fs::path npm = fs::path(PHOTOHEAD_NPM_DIR) / "node_modules";
  if (!fs::exists(npm / "@tensorflow/tfjs") || !fs::exists(npm / "@vladmandic/face-api")) {
    *why = "npm packages @tensorflow/tfjs / @vladmandic/face-api missing (run deploy/setup.sh)";
    return {};
  }
  if (std::system("node --version > /dev/null 2>&1") != 0) {
    *why = "node not installed";
    return {};
  }
  const fs::path dir = fs::temp_directory_path() / ("ph_lmk_ref_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::string cmd = "node " + std::string(PHOTOHEAD_SOURCE_DIR) +
                    "/tests/landmarks/reference/face_api_landmarks.mjs " + npm.string() + " " +
                    (assetDir() / "models/face-api").string();
  for (size_t i = 0; i < crops.size(); ++i) {
    const fs::path f = dir / ("crop" + std::to_string(i) + ".rgb");
    std::ofstream(f, std::ios::binary)
        .write(reinterpret_cast<const char*>(crops[i].data()), crops[i].size());
    cmd += " " + f.string();
  }
  cmd += " 2>/dev/null";
  std::string out;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    pclose(p);
  }
  fs::remove_all(dir);
  const auto brace = out.rfind("\n{");
  auto j = nlohmann::json::parse(brace == std::string::npos ? out : out.substr(brace + 1), nullptr,
                                 false);
  if (j.is_discarded()) *why = "reference script failed: " + out.substr(0, 200);
  return j;
}

TEST(Landmark68Net, MatchesFaceApiInNodeOnRandomCrops) {
  auto net = Landmark68Net::load();
  ASSERT_TRUE(net.ok()) << net.error().toString();
  std::mt19937 rng(7);
  std::vector<std::vector<uint8_t>> crops(3, std::vector<uint8_t>(112 * 112 * 3));
  for (auto& c : crops)
    for (auto& b : c) b = uint8_t(rng() & 0xff);
  std::string why;
  auto ref = runReference(crops, &why);
  if (ref.is_null()) GTEST_SKIP() << why;
  ASSERT_TRUE(ref.is_object()) << why;
  for (size_t i = 0; i < crops.size(); ++i) {
    const auto pts = net->predict(crops[i].data());
    double err = 0;
    for (int k = 0; k < 68; ++k)
      err += (pts[k] -
              Vec2f(ref["crops"][i][2 * k].get<float>(), ref["crops"][i][2 * k + 1].get<float>()))
                 .norm();
    std::printf("crop %zu: mean |C++ - face-api| = %.5f px\n", i, err / 68);
    EXPECT_LT(err / 68, 0.05) << "crop " << i;
  }
}

}  // namespace
}  // namespace ph
