#include "rig/fap_table.h"

#include <cassert>
#include <string>

namespace ph::rig {
namespace {

using U = FapUnit;
using D = FapDirection;
using R = FapRealisation;

constexpr bool B = true;  // bidirectional
constexpr bool Uni = false;

// Facts from ISO/IEC 14496-2 Annex C (FAP definitions, units, directions, FDP points).
const std::array<FapInfo, kNumFaps> kTable = {{
    {1, "viseme", U::kNone, Uni, D::kNone, 1, "", R::kHighLevel, "blend of two visemes"},
    {2, "expression", U::kNone, Uni, D::kNone, 1, "", R::kHighLevel, "blend of two expressions"},
    {3, "open_jaw", U::kMNS, Uni, D::kDown, 2, "2.1", R::kJawRotation, "vertical jaw displacement"},
    {4, "lower_t_midlip", U::kMNS, B, D::kDown, 2, "2.2", R::kMorph,
     "top middle inner lip, vertical"},
    {5, "raise_b_midlip", U::kMNS, B, D::kUp, 2, "2.3", R::kMorph,
     "bottom middle inner lip, vertical"},
    {6, "stretch_l_cornerlip", U::kMW, B, D::kLeft, 2, "2.4", R::kMorph,
     "left inner lip corner, horizontal"},
    {7, "stretch_r_cornerlip", U::kMW, B, D::kRight, 2, "2.5", R::kMorph,
     "right inner lip corner, horizontal"},
    {8, "lower_t_lip_lm", U::kMNS, B, D::kDown, 2, "2.6", R::kMorph,
     "top inner lip, left midpoint, vertical"},
    {9, "lower_t_lip_rm", U::kMNS, B, D::kDown, 2, "2.7", R::kMorph,
     "top inner lip, right midpoint, vertical"},
    {10, "raise_b_lip_lm", U::kMNS, B, D::kUp, 2, "2.8", R::kMorph,
     "bottom inner lip, left midpoint, vertical"},
    {11, "raise_b_lip_rm", U::kMNS, B, D::kUp, 2, "2.9", R::kMorph,
     "bottom inner lip, right midpoint, vertical"},
    {12, "raise_l_cornerlip", U::kMNS, B, D::kUp, 2, "2.4", R::kMorph,
     "left inner lip corner, vertical"},
    {13, "raise_r_cornerlip", U::kMNS, B, D::kUp, 2, "2.5", R::kMorph,
     "right inner lip corner, vertical"},
    {14, "thrust_jaw", U::kMNS, Uni, D::kForward, 2, "2.1", R::kMorph, "jaw depth displacement"},
    {15, "shift_jaw", U::kMW, B, D::kRight, 2, "2.1", R::kMorph, "jaw side displacement"},
    {16, "push_b_lip", U::kMNS, B, D::kForward, 2, "2.3", R::kMorph, "bottom middle lip, depth"},
    {17, "push_t_lip", U::kMNS, B, D::kForward, 2, "2.2", R::kMorph, "top middle lip, depth"},
    {18, "depress_chin", U::kMNS, B, D::kUp, 2, "2.10", R::kMorph,
     "upward and compressing movement of the chin"},
    {19, "close_t_l_eyelid", U::kIRISD, B, D::kDown, 3, "3.1", R::kLidRotation,
     "top left eyelid, vertical"},
    {20, "close_t_r_eyelid", U::kIRISD, B, D::kDown, 3, "3.2", R::kLidRotation,
     "top right eyelid, vertical"},
    {21, "close_b_l_eyelid", U::kIRISD, B, D::kUp, 3, "3.3", R::kLidRotation,
     "bottom left eyelid, vertical"},
    {22, "close_b_r_eyelid", U::kIRISD, B, D::kUp, 3, "3.4", R::kLidRotation,
     "bottom right eyelid, vertical"},
    {23, "yaw_l_eyeball", U::kAU, B, D::kLeft, 3, "", R::kNodeRotation, "left eyeball yaw"},
    {24, "yaw_r_eyeball", U::kAU, B, D::kLeft, 3, "", R::kNodeRotation, "right eyeball yaw"},
    {25, "pitch_l_eyeball", U::kAU, B, D::kDown, 3, "", R::kNodeRotation, "left eyeball pitch"},
    {26, "pitch_r_eyeball", U::kAU, B, D::kDown, 3, "", R::kNodeRotation, "right eyeball pitch"},
    {27, "thrust_l_eyeball", U::kES, B, D::kForward, 3, "", R::kNodeTranslation,
     "left eyeball depth"},
    {28, "thrust_r_eyeball", U::kES, B, D::kForward, 3, "", R::kNodeTranslation,
     "right eyeball depth"},
    {29, "dilate_l_pupil", U::kIRISD, B, D::kGrowing, 3, "3.5", R::kMorph, "left pupil diameter"},
    {30, "dilate_r_pupil", U::kIRISD, B, D::kGrowing, 3, "3.6", R::kMorph, "right pupil diameter"},
    {31, "raise_l_i_eyebrow", U::kENS, B, D::kUp, 4, "4.1", R::kMorph,
     "left inner eyebrow, vertical"},
    {32, "raise_r_i_eyebrow", U::kENS, B, D::kUp, 4, "4.2", R::kMorph,
     "right inner eyebrow, vertical"},
    {33, "raise_l_m_eyebrow", U::kENS, B, D::kUp, 4, "4.3", R::kMorph,
     "left middle eyebrow, vertical"},
    {34, "raise_r_m_eyebrow", U::kENS, B, D::kUp, 4, "4.4", R::kMorph,
     "right middle eyebrow, vertical"},
    {35, "raise_l_o_eyebrow", U::kENS, B, D::kUp, 4, "4.5", R::kMorph,
     "left outer eyebrow, vertical"},
    {36, "raise_r_o_eyebrow", U::kENS, B, D::kUp, 4, "4.6", R::kMorph,
     "right outer eyebrow, vertical"},
    {37, "squeeze_l_eyebrow", U::kES, B, D::kRight, 4, "4.1", R::kMorph,
     "left eyebrow, horizontal (towards the midline)"},
    {38, "squeeze_r_eyebrow", U::kES, B, D::kLeft, 4, "4.2", R::kMorph,
     "right eyebrow, horizontal (towards the midline)"},
    {39, "puff_l_cheek", U::kES, B, D::kLeft, 5, "5.1", R::kMorph, "left cheek, horizontal"},
    {40, "puff_r_cheek", U::kES, B, D::kRight, 5, "5.2", R::kMorph, "right cheek, horizontal"},
    {41, "lift_l_cheek", U::kENS, Uni, D::kUp, 5, "5.3", R::kMorph, "left cheek, vertical"},
    {42, "lift_r_cheek", U::kENS, Uni, D::kUp, 5, "5.4", R::kMorph, "right cheek, vertical"},
    {43, "shift_tongue_tip", U::kMW, B, D::kRight, 6, "6.1", R::kMorph, "tongue tip, horizontal"},
    {44, "raise_tongue_tip", U::kMNS, B, D::kUp, 6, "6.1", R::kMorph, "tongue tip, vertical"},
    {45, "thrust_tongue_tip", U::kMW, B, D::kForward, 6, "6.1", R::kMorph, "tongue tip, depth"},
    {46, "raise_tongue", U::kMNS, B, D::kUp, 6, "6.2", R::kMorph, "tongue body, vertical"},
    {47, "tongue_roll", U::kAU, Uni, D::kConcaveUp, 6, "6.3", R::kMorph,
     "rolling of the tongue into a U"},
    {48, "head_pitch", U::kAU, B, D::kDown, 7, "7.1", R::kNodeRotation,
     "head pitch from the top of the spine"},
    {49, "head_yaw", U::kAU, B, D::kLeft, 7, "7.1", R::kNodeRotation,
     "head yaw from the top of the spine"},
    {50, "head_roll", U::kAU, B, D::kRight, 7, "7.1", R::kNodeRotation,
     "head roll from the top of the spine"},
    {51, "lower_t_midlip_o", U::kMNS, B, D::kDown, 8, "8.1", R::kMorph,
     "top middle outer lip, vertical"},
    {52, "raise_b_midlip_o", U::kMNS, B, D::kUp, 8, "8.2", R::kMorph,
     "bottom middle outer lip, vertical"},
    {53, "stretch_l_cornerlip_o", U::kMW, B, D::kLeft, 8, "8.3", R::kMorph,
     "left outer lip corner, horizontal"},
    {54, "stretch_r_cornerlip_o", U::kMW, B, D::kRight, 8, "8.4", R::kMorph,
     "right outer lip corner, horizontal"},
    {55, "lower_t_lip_lm_o", U::kMNS, B, D::kDown, 8, "8.5", R::kMorph,
     "top outer lip, left midpoint, vertical"},
    {56, "lower_t_lip_rm_o", U::kMNS, B, D::kDown, 8, "8.6", R::kMorph,
     "top outer lip, right midpoint, vertical"},
    {57, "raise_b_lip_lm_o", U::kMNS, B, D::kUp, 8, "8.7", R::kMorph,
     "bottom outer lip, left midpoint, vertical"},
    {58, "raise_b_lip_rm_o", U::kMNS, B, D::kUp, 8, "8.8", R::kMorph,
     "bottom outer lip, right midpoint, vertical"},
    {59, "raise_l_cornerlip_o", U::kMNS, B, D::kUp, 8, "8.3", R::kMorph,
     "left outer lip corner, vertical"},
    {60, "raise_r_cornerlip_o", U::kMNS, B, D::kUp, 8, "8.4", R::kMorph,
     "right outer lip corner, vertical"},
    {61, "stretch_l_nose", U::kENS, B, D::kLeft, 9, "9.1", R::kMorph,
     "left side of the nose, horizontal"},
    {62, "stretch_r_nose", U::kENS, B, D::kRight, 9, "9.2", R::kMorph,
     "right side of the nose, horizontal"},
    {63, "raise_nose", U::kENS, B, D::kUp, 9, "9.3", R::kMorph, "nose tip, vertical"},
    {64, "bend_nose", U::kENS, B, D::kRight, 9, "9.3", R::kMorph, "nose tip, horizontal"},
    {65, "raise_l_ear", U::kENS, B, D::kUp, 10, "10.1", R::kMorph, "left ear, vertical"},
    {66, "raise_r_ear", U::kENS, B, D::kUp, 10, "10.2", R::kMorph, "right ear, vertical"},
    {67, "pull_l_ear", U::kENS, B, D::kLeft, 10, "10.3", R::kMorph, "left ear, horizontal"},
    {68, "pull_r_ear", U::kENS, B, D::kRight, 10, "10.4", R::kMorph, "right ear, horizontal"},
}};

}  // namespace

const std::array<FapInfo, kNumFaps>& fapTable() { return kTable; }

const FapInfo& fapInfo(int number) {
  assert(number >= 1 && number <= kNumFaps);
  return kTable[size_t(number - 1)];
}

std::optional<int> fapNumber(std::string_view name) {
  for (const FapInfo& f : kTable)
    if (f.name == name) return f.number;
  return std::nullopt;
}

std::string_view fapUnitName(FapUnit unit) {
  switch (unit) {
    case FapUnit::kNone:
      return "none";
    case FapUnit::kMNS:
      return "MNS";
    case FapUnit::kMW:
      return "MW";
    case FapUnit::kES:
      return "ES";
    case FapUnit::kENS:
      return "ENS";
    case FapUnit::kIRISD:
      return "IRISD";
    case FapUnit::kAU:
      return "AU";
  }
  return "none";
}

std::string_view fapDirectionName(FapDirection dir) {
  switch (dir) {
    case FapDirection::kNone:
      return "none";
    case FapDirection::kUp:
      return "up";
    case FapDirection::kDown:
      return "down";
    case FapDirection::kLeft:
      return "left";
    case FapDirection::kRight:
      return "right";
    case FapDirection::kForward:
      return "forward";
    case FapDirection::kGrowing:
      return "growing";
    case FapDirection::kConcaveUp:
      return "concave_upward";
  }
  return "none";
}

std::string_view fapRealisationName(FapRealisation r) {
  switch (r) {
    case FapRealisation::kHighLevel:
      return "high_level";
    case FapRealisation::kMorph:
      return "morph";
    case FapRealisation::kJawRotation:
      return "morph_jaw_rotation";
    case FapRealisation::kLidRotation:
      return "morph_lid_rotation";
    case FapRealisation::kNodeRotation:
      return "node_rotation";
    case FapRealisation::kNodeTranslation:
      return "node_translation";
  }
  return "morph";
}

Vec3f directionVector(FapDirection dir) {
  switch (dir) {
    case FapDirection::kUp:
      return Vec3f(0, 1, 0);
    case FapDirection::kDown:
      return Vec3f(0, -1, 0);
    case FapDirection::kLeft:
      return Vec3f(1, 0, 0);
    case FapDirection::kRight:
      return Vec3f(-1, 0, 0);
    case FapDirection::kForward:
      return Vec3f(0, 0, 1);
    default:
      return Vec3f::Zero();
  }
}

std::string fdpLandmarkId(const FapInfo& info) {
  if (info.fdp.empty()) return {};
  return "fdp." + std::string(info.fdp);
}

}  // namespace ph::rig
