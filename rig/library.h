#pragma once
// The high-level FAPs as data: visemes and expressions are 66-vectors of low-level FAP values
// (f3..f68, in FAPU), blended by the paper's formulas. Also the MPEG-4 FAP 1 viseme set and
// ARKit-52 blendshape names expressed as FAP combinations.

#include <array>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "rig/fap_table.h"

namespace ph::rig {

// Low-level FAP values f3..f68; element i is FAP i + 3.
struct FapVector {
  std::array<float, kNumLowLevelFaps> v{};

  float& operator[](int fap) { return v[size_t(fap - kFirstLowLevelFap)]; }  // fap in 3..68
  float operator[](int fap) const { return v[size_t(fap - kFirstLowLevelFap)]; }
  bool isZero() const;
  FapVector operator+(const FapVector& o) const;
  FapVector operator*(float s) const;
};

// Paper formula (2): viseme = (v1 * b + v2 * (100 - b)) / 100, b in 0..100.
FapVector blendVisemes(const FapVector& v1, const FapVector& v2, float b);
// Paper formula (1): expression = (e1 * s1 + e2 * s2) / 100, s1 and s2 in 0..100.
FapVector blendExpressions(const FapVector& e1, float s1, const FapVector& e2, float s2);

struct NamedFapVector {
  std::string_view name;         // "a", "b_p_m", "joy" ...
  std::string_view description;  // how it is articulated
  FapVector faps;
};

inline constexpr int kNumChineseVisemes = 16;
inline constexpr int kNumMpeg4Visemes = 15;  // viseme_select 0 (none) .. 14
inline constexpr int kNumExpressions = 7;    // expression_select 0 (neutral) .. 6

// Paper Table 1: 0 silence, 1 a, 2 o, 3 e, 4 i, 5 u, 6 ü, 7 b p m, 8 f, 9 d t n l, 10 g k h,
// 11 j q x, 12 zh ch sh r, 13 z c s, 14 -n, 15 -ng. V0 is all zero.
const std::array<NamedFapVector, kNumChineseVisemes>& chineseVisemes();
// MPEG-4 FAP 1 viseme_select: 0 none, 1 p b m, 2 f v, 3 T D, 4 t d, 5 k g, 6 tS dZ S, 7 s z,
// 8 n l, 9 r, 10 A:, 11 e, 12 I, 13 Q, 14 U.
const std::array<NamedFapVector, kNumMpeg4Visemes>& mpeg4Visemes();
// MPEG-4 FAP 2 expression_select and the paper's E0..E6: 0 neutral, 1 joy, 2 sadness,
// 3 anger, 4 fear, 5 disgust, 6 surprise.
const std::array<NamedFapVector, kNumExpressions>& basicExpressions();

// One ARKit blendshape as FAP values at coefficient 1.0.
struct ArkitShape {
  std::string_view name;                    // "jawOpen", "eyeBlinkLeft" ...
  std::vector<std::pair<int, float>> faps;  // (FAP number, value at weight 1)
};
// The 52 ARKit blendshapes. "Left" is the person's left (+X), as in ARKit.
const std::vector<ArkitShape>& arkitShapes();
FapVector toFapVector(const ArkitShape& shape);  // low-level FAPs only

}  // namespace ph::rig
