#include "core/assets.h"

#include <cstdlib>

namespace ph {

std::filesystem::path assetDir() {
  if (const char* env = std::getenv("PHOTOHEAD_ASSET_DIR"); env && *env) return env;
  return PHOTOHEAD_DEFAULT_ASSET_DIR;
}

Expected<std::filesystem::path> findAsset(std::string_view relative) {
  const std::filesystem::path path = assetDir() / std::filesystem::path(relative);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    return makeError(ErrorCode::kAssetMissing,
                     "asset " + path.string() + " is not installed; run deploy/setup.sh");
  return path;
}

}  // namespace ph
