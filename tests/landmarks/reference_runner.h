#pragma once
// Runs reference/face_api_landmarks.mjs (face-api itself, in Node) on 112x112 RGB crops.
// Shared by landmarks_test and landmarks_bench.

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/assets.h"

namespace ph::testing {

// 136 numbers per crop (x0, y0, x1, y1 ... in crop pixels), or empty with *why set when node
// or the npm packages are missing or the script failed.
inline std::vector<std::vector<float>> runFaceApiReference(
    const std::string& source_dir, const std::string& npm_dir,
    const std::vector<std::vector<uint8_t>>& crops, std::string* why) {
  namespace fs = std::filesystem;
  const fs::path npm = fs::path(npm_dir) / "node_modules";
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
  std::string cmd = "node " + source_dir + "/tests/landmarks/reference/face_api_landmarks.mjs " +
                    npm.string() + " " + (assetDir() / "models/face-api").string();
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
  const auto brace = out.rfind("{\"backend\"");
  auto j = nlohmann::json::parse(brace == std::string::npos ? std::string() : out.substr(brace),
                                 nullptr, false);
  if (j.is_discarded() || !j.contains("crops") || j["crops"].size() != crops.size()) {
    *why = "reference script failed: " + out.substr(0, 300);
    return {};
  }
  std::vector<std::vector<float>> result;
  for (const auto& c : j["crops"]) result.push_back(c.get<std::vector<float>>());
  return result;
}

}  // namespace ph::testing
