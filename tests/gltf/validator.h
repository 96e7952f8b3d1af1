#pragma once
// Runs the Khronos glTF validator (npm gltf-validator under .cache/npm, via node) on GLB bytes.

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ph::testing {

inline std::filesystem::path npmModulesDir() {
  return std::filesystem::path(PHOTOHEAD_SOURCE_DIR) / ".cache" / "npm" / "node_modules";
}

// Empty string when the validator can run, else why not (for GTEST_SKIP).
inline std::string validatorUnavailable() {
  if (std::system("command -v node >/dev/null 2>&1") != 0)
    return "node is not installed (deploy/setup.sh)";
  if (!std::filesystem::exists(npmModulesDir() / "gltf-validator" / "package.json"))
    return "npm gltf-validator missing under " + npmModulesDir().string() + " (deploy/setup.sh)";
  return {};
}

// The validator's summary: {"errors", "warnings", "infos", "hints", "messages", "info_codes"}.
inline nlohmann::json validateGlb(const std::vector<uint8_t>& glb, const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("photohead_gltf_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto file = dir / (name + ".glb");
  {
    std::ofstream f(file, std::ios::binary);
    f.write(reinterpret_cast<const char*>(glb.data()), std::streamsize(glb.size()));
  }
  const std::string script = std::string(PHOTOHEAD_SOURCE_DIR) + "/tests/gltf/validate_glb.js";
  const std::string cmd =
      "node '" + script + "' '" + npmModulesDir().string() + "' '" + file.string() + "'";
  std::string out;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    pclose(p);
  }
  std::filesystem::remove_all(dir);
  return nlohmann::json::parse(out, nullptr, false);
}

}  // namespace ph::testing
