#pragma once
// The FAP rig of one fitted head: a morph target for every deformable low-level FAP, node
// channels for the rotations, and the FAPU and FDP points it was measured with.
//
// Morph target amplitude: weight 1.0 of FAP f's target equals the FAP value
// MorphTarget::amplitude (1024 for translations, i.e. one reference distance ES0, MNS0 ...;
// see RigOptions). A stream value v therefore drives weight v / amplitude.

#include <span>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/landmarks.h"
#include "core/mesh.h"
#include "head/template_head.h"
#include "rig/fap_table.h"
#include "rig/fapu.h"
#include "rig/library.h"

namespace ph::rig {

// How far the point-centred FAPs reach over the skin, and where the pivots sit, in multiples
// of the head's FAPU reference distances (MW0 mouth width, MNS0 mouth-nose, ES0 eye
// separation, ENS0 eye-nose). Hand-set on the template head so that each FAP moves its feature
// and fades out before the neighbouring one (no lip FAP reaches the nose, no brow FAP the lid).
struct RigShape {
  float lip_middle_radius = 0.5f;     // MW0; FAPs 4, 5, 16, 17, 51, 52
  float lip_midpoint_radius = 0.35f;  // MW0; FAPs 8..11, 55..58
  float lip_corner_radius = 0.45f;    // MW0; FAPs 6, 7, 12, 13, 53, 54, 59, 60
  float chin_radius = 0.45f;          // MW0; FAP 18 (depress_chin)
  float lip_vertical = 1.0f;          // MNS0; vertical falloff of the lip middles and midpoints
  float lip_corner_vertical = 1.2f;   // MNS0; vertical falloff of the corners
  float brow_radius = 0.3f;           // ES0; FAPs 31..38
  float brow_vertical = 0.8f;         // ENS0; keeps brow FAPs off the upper lid
  float cheek_radius = 0.4f;          // ES0; FAPs 39..42
  float nostril_radius = 0.35f;       // ENS0; FAPs 61, 62
  float nose_radius = 0.6f;           // ENS0; FAPs 63, 64
  float eye_radius = 0.19f;           // ES0; eyeball radius for lids when the head has no eyeballs
  // The head's pivot without FDP 7.1 (top of the spine): below the chin and behind the jaw hinge.
  float head_pivot_below_chin = 0.3f;  // ENS0
  float head_pivot_behind_jaw = 0.2f;  // ES0
  // The jaw hinge sits this far in front of the ear points (FDP 10.x) or, without ears, this
  // far behind the chin.
  float jaw_pivot_ahead_of_ears = 0.15f;  // ES0, along +Z from the ear points' mean depth
  float jaw_pivot_behind_chin = 1.4f;     // ES0

  Status check() const;
};

struct RigOptions {
  float translation_amplitude = 1024.0f;   // FAP value at weight 1 for translation morphs
  float tongue_roll_amplitude = 50000.0f;  // AU (0.5 rad) at weight 1 for tongue_roll
  float pupil_amplitude = 256.0f;          // IRISD at weight 1 for dilate_*_pupil
  float min_delta = 1e-6f;                 // per-vertex deltas shorter than this are dropped (m)
  RigShape shape;

  Status check() const;
};

// Which glTF mesh a morph target belongs to.
enum class RigMesh { kFace, kEyeL, kEyeR };

struct MorphTarget {
  int fap = 0;          // 3..68
  std::string name;     // MPEG-4 FAP name, e.g. "open_jaw"
  float amplitude = 0;  // FAP value represented by weight 1.0
  RigMesh mesh = RigMesh::kFace;
  std::vector<int> vertices;  // sorted global vertex indices of the fitted mesh (#K)
  std::vector<Vec3f> deltas;  // #K model-space offsets at weight 1.0
};

// A FAP realised as a node transform: rotation about `axis` by value * 1e-5 rad, or
// translation along `axis` by value * FAPU.
struct NodeChannel {
  int fap = 0;
  RigMesh node = RigMesh::kFace;  // kFace means the head node
  bool rotation = true;
  Vec3f axis = Vec3f::UnitX();
};

struct FaceRig {
  Fapu fapu;
  Landmarks3D fdp;                        // FDP points on the fitted mesh
  std::vector<FeaturePoint> fdp_surface;  // their surface points (vertex indices, weights)
  Vec3f head_pivot = Vec3f::Zero();       // FDP 7.1 (top of the spine) or its estimate
  Vec3f jaw_pivot = Vec3f::Zero();        // jaw hinge on the midline
  Vec3f eye_center_l = Vec3f::Zero(), eye_center_r = Vec3f::Zero();
  float eye_radius = 0;
  std::vector<int> eye_vertices_l, eye_vertices_r;   // parts eye_l / eye_r
  std::vector<MorphTarget> targets;                  // in FAP order
  std::vector<NodeChannel> channels;                 // FAPs 23..28 and 48..50
  std::vector<std::pair<int, std::string>> skipped;  // FAPs without geometry, and why

  const MorphTarget* target(int fap) const;
  const NodeChannel* channel(int fap) const;
};

// Builds the rig on `fitted`, a mesh with the template's topology (the template mesh itself is
// fine). Errors: INVALID_ARGUMENT (options, missing FDP points for the FAPU), INVALID_MESH
// (topology differs from the template).
Expected<FaceRig> buildRig(const TemplateHead& templ, const Mesh& fitted,
                           const RigOptions& options = {});

// The posed positions (#V) for low-level FAP values: morph targets, then eye and head node
// transforms baked in. For renders and tests; glTF viewers do the same at run time.
std::vector<Vec3f> posePositions(const FaceRig& rig, std::span<const Vec3f> neutral,
                                 const FapVector& faps);
// Node rotations of a pose: head, eye_l, eye_r (identity when the FAPs are zero).
Eigen::Quaternionf nodeRotation(const FaceRig& rig, RigMesh node, const FapVector& faps);
Vec3f nodeTranslation(const FaceRig& rig, RigMesh node, const FapVector& faps);

}  // namespace ph::rig
