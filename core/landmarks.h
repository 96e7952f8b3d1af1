#pragma once
// Named 2D and 3D landmarks. Ids are strings in three namespaces:
//   "ibug.N"      N = 0..67 in the iBUG / Multi-PIE 68-point order;
//   "fdp.G.I"     MPEG-4 FDP feature point G.I, e.g. "fdp.9.3" (nose tip);
//   "profile.X"   profile-only points without an FDP number, e.g. "profile.nasion".

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"

namespace ph {

struct Landmark2D {
  std::string id;
  Vec2f position = Vec2f::Zero();  // image pixels, origin at the top-left pixel's corner
  float confidence = 1.0f;         // 0 (guess) .. 1 (certain)
};

struct Landmark3D {
  std::string id;
  Vec3f position = Vec3f::Zero();  // model space
  float confidence = 1.0f;
};

using Landmarks2D = std::vector<Landmark2D>;
using Landmarks3D = std::vector<Landmark3D>;

std::string ibugId(int index);                 // "ibug.17"
std::string fdpId(int group, int index);       // "fdp.2.1"
std::string profileId(std::string_view name);  // "profile.nasion"

// Parses "ibug.N" back to N; nullopt for other ids.
std::optional<int> ibugIndex(std::string_view id);

template <typename L>
const L* findLandmark(const std::vector<L>& landmarks, std::string_view id) {
  for (const L& l : landmarks)
    if (l.id == id) return &l;
  return nullptr;
}

}  // namespace ph
