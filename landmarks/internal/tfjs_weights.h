#pragma once
// Loader for TF.js "layers/graph" weight manifests: a JSON list of groups, each naming binary
// shard files and the tensors packed into them (float32, or uint8/uint16 quantised with a
// per-tensor scale and min). Internal to photohead_landmarks.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/error.h"

namespace ph::internal {

struct TfjsTensor {
  std::vector<int> shape;     // TF.js order, e.g. conv filters are [kh, kw, cin, cout]
  std::vector<float> values;  // prod(shape), row-major in that order
};

using TfjsWeights = std::map<std::string, TfjsTensor>;

// Reads the manifest and its shards (paths relative to the manifest's folder) and dequantises
// every tensor: value = q * scale + min. Errors: IO_ERROR, PARSE_ERROR (bad JSON, unknown
// dtype, shard too short).
Expected<TfjsWeights> loadTfjsWeights(const std::filesystem::path& manifest);

}  // namespace ph::internal
