#include "rig/library.h"

#include <tuple>

namespace ph::rig {

bool FapVector::isZero() const {
  for (float x : v)
    if (x != 0.0f) return false;
  return true;
}

FapVector FapVector::operator+(const FapVector& o) const {
  FapVector r;
  for (size_t i = 0; i < v.size(); ++i) r.v[i] = v[i] + o.v[i];
  return r;
}

FapVector FapVector::operator*(float s) const {
  FapVector r;
  for (size_t i = 0; i < v.size(); ++i) r.v[i] = v[i] * s;
  return r;
}

FapVector blendVisemes(const FapVector& v1, const FapVector& v2, float b) {
  return (v1 * b + v2 * (100.0f - b)) * 0.01f;
}

FapVector blendExpressions(const FapVector& e1, float s1, const FapVector& e2, float s2) {
  return (e1 * s1 + e2 * s2) * 0.01f;
}

namespace {

// A mouth posture from articulation, in FAPU. Reference head for the numbers in the comments:
// MNS0 16 mm (1 MNS = 0.016 mm), MW0 50 mm (1 MW = 0.05 mm).
struct Mouth {
  float jaw = 0;             // open_jaw: chin drop (MNS)
  float upper = 0;           // upper lip raise relative to neutral (MNS, > 0 lifts the upper lip)
  float lower = 0;           // lower lip lowering relative to the jaw (MNS, > 0 lowers it further)
  float width = 0;           // each corner outwards (MW, < 0 rounds the lips)
  float protrude = 0;        // both lips forward (MNS, < 0 pulls them in)
  float corners = 0;         // corners up (MNS)
  float tongue_tip = 0;      // raise_tongue_tip (MNS)
  float tongue_thrust = 0;   // thrust_tongue_tip (MW)
  float tongue_body = 0;     // raise_tongue (MNS)
  float lower_protrude = 0;  // extra for the lower lip only (MNS), e.g. f tucks it in
};

FapVector mouth(const Mouth& m) {
  FapVector f;
  f[3] = m.jaw;
  // Inner and outer contours move together; the lip midpoints (lm/rm) follow the middle
  // at 80 %, because the lips curve towards the corners.
  for (auto [mid, lm, rm] : {std::tuple{4, 8, 9}, {51, 55, 56}}) {
    f[mid] = -m.upper;
    f[lm] = f[rm] = -0.8f * m.upper;
  }
  for (auto [mid, lm, rm] : {std::tuple{5, 10, 11}, {52, 57, 58}}) {
    f[mid] = -m.lower;
    f[lm] = f[rm] = -0.8f * m.lower;
  }
  for (int c : {6, 7, 53, 54}) f[c] = m.width;
  for (int c : {12, 13, 59, 60}) f[c] = m.corners;
  f[16] = m.protrude + m.lower_protrude;
  f[17] = m.protrude;
  f[44] = m.tongue_tip;
  f[45] = m.tongue_thrust;
  f[46] = m.tongue_body;
  return f;
}

FapVector compress(FapVector f, float press) {  // lips pressed together (b p m)
  for (int t : {4, 8, 9, 51, 55, 56}) f[t] += press;
  for (int b : {5, 10, 11, 52, 57, 58}) f[b] += press;
  return f;
}

FapVector lowerLipUnderTeeth() {  // f: lower lip up and back against the upper teeth
  FapVector f = mouth({.jaw = 60, .upper = 50, .lower = 0, .width = 20, .lower_protrude = -220});
  for (int b : {5, 10, 11, 52, 57, 58}) f[b] = 180;
  return f;
}

}  // namespace

const std::array<NamedFapVector, kNumChineseVisemes>& chineseVisemes() {
  static const std::array<NamedFapVector, kNumChineseVisemes> k = {{
      {"sil", "silence: mouth closed, neutral", FapVector{}},
      {"a", "open unrounded: wide jaw opening, lips relaxed and slightly spread",
       mouth({.jaw = 560, .upper = 60, .lower = 40, .width = 40, .tongue_body = -60})},
      {"o", "mid rounded: medium opening, lips rounded and protruded",
       mouth({.jaw = 320, .upper = 40, .lower = 30, .width = -160, .protrude = 240})},
      {"e", "mid unrounded [ɤ]: medium opening, lips neutral to slightly spread",
       mouth({.jaw = 280, .upper = 30, .lower = 20, .width = 60, .tongue_body = 80})},
      {"i", "close front unrounded: small opening, lips spread, corners slightly up",
       mouth(
           {.jaw = 90, .upper = 20, .lower = 10, .width = 140, .corners = 40, .tongue_body = 200})},
      {"u", "close back rounded: small opening, lips tightly rounded and protruded",
       mouth({.jaw = 100,
              .upper = 10,
              .lower = 10,
              .width = -260,
              .protrude = 420,
              .tongue_body = 150})},
      {"v", "ü, close front rounded: small opening, lips rounded, less protruded than u",
       mouth({.jaw = 80,
              .upper = 10,
              .lower = 10,
              .width = -230,
              .protrude = 300,
              .tongue_body = 200})},
      {"b_p_m", "bilabial: lips closed and pressed, jaw nearly closed",
       compress(mouth({.jaw = 20}), 60)},
      {"f", "labiodental: lower lip raised and tucked under the upper teeth", lowerLipUnderTeeth()},
      {"d_t_n_l", "alveolar: slight opening, tongue tip up at the alveolar ridge",
       mouth({.jaw = 150, .upper = 20, .width = 30, .tongue_tip = 320, .tongue_thrust = 60})},
      {"g_k_h", "velar: medium-small opening, tongue body raised to the velum",
       mouth({.jaw = 200, .upper = 20, .width = 20, .tongue_tip = -100, .tongue_body = 280})},
      {"j_q_x", "alveolo-palatal: teeth nearly together, lips spread, tongue front raised",
       mouth({.jaw = 70, .upper = 30, .lower = 20, .width = 140, .tongue_body = 220})},
      {"zh_ch_sh_r",
       "retroflex: slight opening, lips slightly rounded and protruded, tip curled up",
       mouth({.jaw = 110,
              .upper = 40,
              .width = -80,
              .protrude = 200,
              .tongue_tip = 360,
              .tongue_thrust = -100})},
      {"z_c_s", "dental sibilant: teeth close, lips spread showing the teeth",
       mouth({.jaw = 50, .upper = 30, .lower = 30, .width = 110, .tongue_thrust = 80})},
      {"n_final", "-n: small opening, tongue tip at the alveolar ridge",
       mouth({.jaw = 120, .upper = 10, .width = 10, .tongue_tip = 300})},
      {"ng_final", "-ng: medium-small opening, tongue body raised, tip low",
       mouth({.jaw = 180, .upper = 10, .tongue_tip = -60, .tongue_body = 300})},
  }};
  return k;
}

const std::array<NamedFapVector, kNumMpeg4Visemes>& mpeg4Visemes() {
  const auto& c = chineseVisemes();
  static const std::array<NamedFapVector, kNumMpeg4Visemes> k = {{
      {"none", "no viseme", FapVector{}},
      {"p_b_m", "bilabial closure", c[7].faps},
      {"f_v", "labiodental", c[8].faps},
      {"T_D", "dental: tongue tip between the teeth",
       mouth({.jaw = 100, .upper = 30, .lower = 30, .width = 40, .tongue_thrust = 400})},
      {"t_d", "alveolar stop", c[9].faps},
      {"k_g", "velar stop", c[10].faps},
      {"tS_dZ_S", "postalveolar: lips protruded and rounded",
       mouth({.jaw = 100,
              .upper = 40,
              .lower = 20,
              .width = -120,
              .protrude = 280,
              .tongue_tip = 250})},
      {"s_z", "alveolar fricative", c[13].faps},
      {"n_l", "alveolar nasal/lateral", c[14].faps},
      {"r", "approximant: lips slightly rounded",
       mouth({.jaw = 100, .upper = 20, .width = -100, .protrude = 220, .tongue_tip = 200})},
      {"A:", "open back vowel", c[1].faps},
      {"e", "open-mid front vowel: medium opening, lips spread",
       mouth({.jaw = 250, .upper = 30, .lower = 20, .width = 100, .tongue_body = 120})},
      {"I", "near-close front vowel",
       mouth({.jaw = 120, .upper = 20, .lower = 10, .width = 120, .tongue_body = 180})},
      {"Q", "open back rounded vowel",
       mouth({.jaw = 420, .upper = 40, .lower = 30, .width = -100, .protrude = 120})},
      {"U", "near-close back rounded vowel",
       mouth({.jaw = 120, .upper = 10, .lower = 10, .width = -200, .protrude = 300})},
  }};
  return k;
}

namespace {

FapVector expr(std::initializer_list<std::pair<int, float>> values) {
  FapVector f;
  for (auto [fap, v] : values) f[fap] = v;
  return f;
}

}  // namespace

// Expressions from their facial actions (FACS); reference FAPU: ENS0 30 mm (1 ENS = 0.03 mm),
// IRISD0 11 mm (1 IRISD = 0.011 mm), ES0 62 mm (1 ES = 0.06 mm).
const std::array<NamedFapVector, kNumExpressions>& basicExpressions() {
  static const std::array<NamedFapVector, kNumExpressions> k = {{
      {"neutral", "E0: no expression", FapVector{}},
      {"joy", "cheeks raised, lip corners pulled up and out, lower lids pushed up (AU6+12)",
       expr({{3, 80},
             {4, -40},
             {51, -40},
             {6, 120},
             {7, 120},
             {53, 120},
             {54, 120},
             {12, 260},
             {13, 260},
             {59, 260},
             {60, 260},
             {41, 160},
             {42, 160},
             {21, 160},
             {22, 160},
             {33, 30},
             {34, 30}})},
      {"sadness", "inner brows raised and drawn together, lids drooping, corners down (AU1+4+15)",
       expr({{31, 150},
             {32, 150},
             {35, -40},
             {36, -40},
             {37, 40},
             {38, 40},
             {19, 180},
             {20, 180},
             {12, -180},
             {13, -180},
             {59, -180},
             {60, -180},
             {18, 80},
             {5, 40},
             {52, 40}})},
      {"anger", "brows lowered and drawn together, lids tensed, lips pressed (AU4+5+7+23+24)",
       expr({{31, -180}, {32, -180}, {33, -140}, {34, -140}, {35, -60}, {36, -60},
             {37, 80},   {38, 80},   {19, -120}, {20, -120}, {21, 160}, {22, 160},
             {4, 60},    {51, 60},   {5, 60},    {52, 60},   {6, -40},  {7, -40},
             {53, -40},  {54, -40},  {61, 60},   {62, 60}})},
      {"fear", "brows raised and drawn together, eyes wide, lips stretched, jaw dropped",
       expr({{31, 220}, {32, 220},  {33, 160},  {34, 160}, {35, 80},  {36, 80},  {37, 40},
             {38, 40},  {19, -220}, {20, -220}, {21, -60}, {22, -60}, {3, 200},  {6, 160},
             {7, 160},  {53, 160},  {54, 160},  {12, -60}, {13, -60}, {59, -60}, {60, -60}})},
      {"disgust", "nose wrinkled, upper lip raised, corners down, chin raised (AU9+10+15+17)",
       expr({{63, 120},
             {61, 60},
             {62, 60},
             {4, -160},
             {51, -160},
             {8, -180},
             {9, -180},
             {55, -180},
             {56, -180},
             {12, -100},
             {13, -100},
             {59, -100},
             {60, -100},
             {31, -100},
             {32, -100},
             {21, 150},
             {22, 150},
             {18, 80}})},
      {"surprise", "brows raised high, eyes wide, jaw dropped, lips relaxed (AU1+2+5+26)",
       expr({{31, 260},
             {32, 260},
             {33, 300},
             {34, 300},
             {35, 250},
             {36, 250},
             {19, -260},
             {20, -260},
             {3, 420},
             {6, -40},
             {7, -40},
             {53, -40},
             {54, -40}})},
  }};
  return k;
}

const std::vector<ArkitShape>& arkitShapes() {
  // 25 degrees of gaze = 43633 AU.
  constexpr float kGaze = 43633.0f;
  static const std::vector<ArkitShape> k = {
      {"eyeBlinkLeft", {{19, 1024}}},
      {"eyeLookDownLeft", {{25, kGaze}, {19, 150}}},
      {"eyeLookInLeft", {{23, -kGaze}}},
      {"eyeLookOutLeft", {{23, kGaze}}},
      {"eyeLookUpLeft", {{25, -kGaze}, {19, -120}}},
      {"eyeSquintLeft", {{21, 300}, {19, 100}}},
      {"eyeWideLeft", {{19, -300}}},
      {"eyeBlinkRight", {{20, 1024}}},
      {"eyeLookDownRight", {{26, kGaze}, {20, 150}}},
      {"eyeLookInRight", {{24, kGaze}}},
      {"eyeLookOutRight", {{24, -kGaze}}},
      {"eyeLookUpRight", {{26, -kGaze}, {20, -120}}},
      {"eyeSquintRight", {{22, 300}, {20, 100}}},
      {"eyeWideRight", {{20, -300}}},
      {"jawForward", {{14, 300}}},
      {"jawLeft", {{15, -300}}},
      {"jawRight", {{15, 300}}},
      {"jawOpen", {{3, 1200}}},
      {"mouthClose", {{4, 300}, {51, 300}, {5, 300}, {52, 300}}},
      {"mouthFunnel",
       {{16, 300},
        {17, 300},
        {6, -150},
        {7, -150},
        {53, -150},
        {54, -150},
        {4, -100},
        {51, -100},
        {5, -100},
        {52, -100}}},
      {"mouthPucker", {{16, 400}, {17, 400}, {6, -300}, {7, -300}, {53, -300}, {54, -300}}},
      {"mouthLeft", {{6, 200}, {53, 200}, {7, -200}, {54, -200}}},
      {"mouthRight", {{6, -200}, {53, -200}, {7, 200}, {54, 200}}},
      {"mouthSmileLeft", {{12, 250}, {59, 250}, {6, 120}, {53, 120}}},
      {"mouthSmileRight", {{13, 250}, {60, 250}, {7, 120}, {54, 120}}},
      {"mouthFrownLeft", {{12, -250}, {59, -250}}},
      {"mouthFrownRight", {{13, -250}, {60, -250}}},
      {"mouthDimpleLeft", {{6, 100}, {53, 100}, {12, 50}, {59, 50}}},
      {"mouthDimpleRight", {{7, 100}, {54, 100}, {13, 50}, {60, 50}}},
      {"mouthStretchLeft", {{6, 200}, {53, 200}, {12, -80}, {59, -80}}},
      {"mouthStretchRight", {{7, 200}, {54, 200}, {13, -80}, {60, -80}}},
      {"mouthRollLower", {{16, -200}, {5, 100}, {52, 100}}},
      {"mouthRollUpper", {{17, -200}, {4, 100}, {51, 100}}},
      {"mouthShrugLower", {{5, 200}, {52, 200}, {18, 150}}},
      {"mouthShrugUpper", {{4, -150}, {51, -150}}},
      {"mouthPressLeft", {{8, 100}, {55, 100}, {10, 100}, {57, 100}}},
      {"mouthPressRight", {{9, 100}, {56, 100}, {11, 100}, {58, 100}}},
      {"mouthLowerDownLeft", {{10, -300}, {57, -300}}},
      {"mouthLowerDownRight", {{11, -300}, {58, -300}}},
      {"mouthUpperUpLeft", {{8, -300}, {55, -300}}},
      {"mouthUpperUpRight", {{9, -300}, {56, -300}}},
      {"browDownLeft", {{31, -200}, {33, -200}, {35, -150}, {37, 100}}},
      {"browDownRight", {{32, -200}, {34, -200}, {36, -150}, {38, 100}}},
      {"browInnerUp", {{31, 300}, {32, 300}}},
      {"browOuterUpLeft", {{35, 300}, {33, 150}}},
      {"browOuterUpRight", {{36, 300}, {34, 150}}},
      {"cheekPuff", {{39, 300}, {40, 300}}},
      {"cheekSquintLeft", {{41, 250}, {21, 100}}},
      {"cheekSquintRight", {{42, 250}, {22, 100}}},
      {"noseSneerLeft", {{61, 150}, {63, 80}, {8, -100}, {55, -100}}},
      {"noseSneerRight", {{62, 150}, {63, 80}, {9, -100}, {56, -100}}},
      {"tongueOut", {{45, 600}, {44, -100}}},
  };
  return k;
}

FapVector toFapVector(const ArkitShape& shape) {
  FapVector f;
  for (auto [fap, v] : shape.faps)
    if (fap >= kFirstLowLevelFap) f[fap] += v;
  return f;
}

}  // namespace ph::rig
