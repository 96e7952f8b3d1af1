#pragma once
// Locates installed assets: the npm model files and the derived template head that
// deploy/setup.sh puts into the asset cache. Never reads the test-only reference data.

#include <filesystem>
#include <string_view>

#include "core/error.h"

namespace ph {

// $PHOTOHEAD_ASSET_DIR if set, else the cache path configured at build time.
std::filesystem::path assetDir();

// assetDir()/relative, or ASSET_MISSING naming the file and the setup command.
Expected<std::filesystem::path> findAsset(std::string_view relative);

}  // namespace ph
