#pragma once
// ICT-FaceKit people for the landmark tests on realistic renders (../shared, or
// $PHOTOHEAD_SHARED_DIR: a worktree beside the lead's checkout has no ../shared). Tests that use
// them skip when the data is absent.

#include <cstdlib>
#include <filesystem>

#include "synth/synth.h"

namespace ph::landmarks_test {

inline const std::filesystem::path kIctDir =
    std::filesystem::path(std::getenv("PHOTOHEAD_SHARED_DIR") ? std::getenv("PHOTOHEAD_SHARED_DIR")
                                                              : PHOTOHEAD_SHARED_DIR) /
    "datasets/ict-facekit";

// The model with 30 identity modes; null without the data.
inline const synth::IctModel* ictModel() {
  static const Expected<synth::IctModel> model = [] {
    if (!std::filesystem::exists(kIctDir / "generic_neutral_mesh.obj"))
      return Expected<synth::IctModel>(makeError(ErrorCode::kNotFound, "no ICT-FaceKit"));
    return synth::loadIctModel(kIctDir, 30);
  }();
  return model.ok() ? &*model : nullptr;
}

}  // namespace ph::landmarks_test
