#pragma once
// The rigged head as a glTF scene, and FAP streams as glTF animations.
//
// Node tree (names are stable):
//   photohead                    root, identity
//   └ head                       translation = head pivot (FDP 7.1); rotation = FAPs 48..50
//     ├ face                     translation = -head pivot; mesh "face": every part but the
//     │                          eyes, with one morph target per deformable FAP (named by the
//     │                          MPEG-4 FAP name) followed by the ARKit-52 shapes (ARKit names)
//     ├ eye_l                    translation = eyeball centre - head pivot; rotation = FAPs
//     │                          23/25, translation offset = FAP 27; mesh "eye_l" (pupil morph)
//     └ eye_r                    likewise for FAPs 24/26/28
// Morph weight = FAP value / amplitude (extras list each target's FAP and amplitude).
// scenes[0].extras.photohead_rig holds the FAP table, FAPU, FDP points (welded vertex ids as
// in the _VERTEX_ID attribute, and positions), node channels, the 16 Chinese visemes, the
// MPEG-4 FAP 1 visemes, the 6 expressions (66-vectors f3..f68), the ARKit mapping and the
// blend formulas.

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/image.h"
#include "core/mesh.h"
#include "gltf/gltf_scene.h"
#include "rig/face_rig.h"
#include "rig/fap_stream.h"

namespace ph::rig {

struct RigGltfOptions {
  int jpeg_quality = 90;      // 1..100, for the skin texture
  bool arkit_targets = true;  // add the ARKit-52 shapes as extra morph targets
  bool vertex_ids = true;     // _VERTEX_ID attribute so FDP vertex ids resolve in the file
  Status check() const;
};

// Textures are optional: nullptr (or an empty image) gives a flat-coloured part.
// Errors: INVALID_ARGUMENT, INVALID_MESH (mesh does not match the rig).
Expected<GltfScene> rigToGltf(const Mesh& mesh, const FaceRig& rig, const Image* skin_texture,
                              const Image* eye_texture, const RigGltfOptions& options = {});

// The JSON stored in scenes[0].extras.photohead_rig.
nlohmann::json rigExtras(const FaceRig& rig, const std::vector<std::string>& face_target_names);

// Adds (replaces) an animation "fap" playing `stream` at its frame rate on a scene written by
// rigToGltf (read back with readGlb): morph weights of face and eyes, head and eye rotations,
// eye thrust. Errors: INVALID_ARGUMENT (not a photohead rig, empty stream).
Status addFapAnimation(GltfScene& scene, const FapStream& stream, std::string name = "fap");

}  // namespace ph::rig
