#pragma once
// The 68 MPEG-4 facial animation parameters (ISO/IEC 14496-2 Annex C), written from the
// standard's facts. Numbering follows MPEG-4: FAP 1 is the viseme, FAP 2 the expression
// (Lai, Sun and Wang 2004 number them the other way round). Low-level FAPs are 3..68.
//
// Axes are photohead's model space: +X is the person's left, +Y up, +Z forward (out of the
// face). "left"/"right" below always mean the person's left/right.

#include <array>
#include <optional>
#include <string_view>

#include "core/types.h"

namespace ph::rig {

inline constexpr int kNumFaps = 68;
inline constexpr int kNumLowLevelFaps = 66;  // FAPs 3..68
inline constexpr int kFirstLowLevelFap = 3;

// The unit a FAP value is measured in. Distances are the neutral face's reference lengths
// divided by 1024; AU is 1e-5 rad.
enum class FapUnit { kNone, kMNS, kMW, kES, kENS, kIRISD, kAU };

// The direction in which a positive value moves the FDP point (or turns the part).
enum class FapDirection {
  kNone,       // high-level FAPs
  kUp,         // +Y
  kDown,       // -Y
  kLeft,       // +X (towards the person's left)
  kRight,      // -X
  kForward,    // +Z
  kGrowing,    // pupil dilation
  kConcaveUp,  // tongue roll into a U
};

// How photohead realises a FAP in the glTF.
enum class FapRealisation {
  kHighLevel,        // FAP 1/2: blends of low-level vectors (library.h), no geometry
  kMorph,            // a morph target (translation of the FDP point with falloff)
  kJawRotation,      // a morph target from rotating the jaw region about the jaw hinge
  kLidRotation,      // a morph target from rotating the eyelid about the eyeball centre
  kNodeRotation,     // a node rotation (eyeballs, head)
  kNodeTranslation,  // a node translation (eyeball thrust)
};

struct FapInfo {
  int number = 0;         // 1..68
  std::string_view name;  // MPEG-4 name, e.g. "open_jaw"
  FapUnit unit = FapUnit::kNone;
  bool bidirectional = false;  // false: only values >= 0 are meaningful
  FapDirection direction = FapDirection::kNone;
  int group = 0;         // FDP group (2 = lips/jaw, 3 = eyes ... 10 = ears)
  std::string_view fdp;  // the FDP point it moves, e.g. "2.1"; empty for none
  FapRealisation realisation = FapRealisation::kMorph;
  std::string_view description;
};

// All 68 FAPs, index = number - 1.
const std::array<FapInfo, kNumFaps>& fapTable();
// Asserts 1 <= number <= 68.
const FapInfo& fapInfo(int number);
std::optional<int> fapNumber(std::string_view name);

std::string_view fapUnitName(FapUnit unit);             // "MNS", "AU" ...
std::string_view fapDirectionName(FapDirection dir);    // "down", "left" ...
std::string_view fapRealisationName(FapRealisation r);  // "morph", "node_rotation" ...
// Unit vector of a translation direction in model space; zero for non-translations.
Vec3f directionVector(FapDirection dir);

// "fdp.2.1" for FAP 3; empty when the FAP moves no single FDP point.
std::string fdpLandmarkId(const FapInfo& info);

}  // namespace ph::rig
