#pragma once
// photohead's own implementation of face-api.js's FaceLandmark68Net: four dense blocks of
// depthwise-separable convolutions, a 7x7 average pool and a fully connected layer giving 68
// (x, y) points on a 112x112 RGB crop. Weights are face-api's TF.js manifest + uint8 shards.

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>

#include "core/error.h"
#include "core/types.h"

namespace ph {

class Landmark68Net {
 public:
  static constexpr int kInputSize = 112;
  static constexpr int kPoints = 68;
  using Points = std::array<Vec2f, kPoints>;  // iBUG order, crop pixels in [0, 112]

  // Loads models/face-api/face_landmark_68_model-weights_manifest.json from the asset cache.
  // Errors: ASSET_MISSING, ASSET_CORRUPT.
  static Expected<Landmark68Net> load();
  static Expected<Landmark68Net> loadFrom(const std::filesystem::path& manifest);

  // rgb: 112*112*3 bytes, row-major, top row first. Thread-safe (const, no shared scratch).
  Points predict(const uint8_t* rgb) const;

 private:
  struct Weights;
  std::shared_ptr<const Weights> weights_;
};

}  // namespace ph
