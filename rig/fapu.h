#pragma once
// Facial animation parameter units (FAPU) of one head, measured on its neutral FDP points.

#include "core/error.h"
#include "core/landmarks.h"
#include "rig/fap_table.h"

namespace ph::rig {

// The neutral reference distances, in model units (metres). A FAP value v in unit U moves
// its point by v * U0 / 1024; angles are v * 1e-5 rad.
struct Fapu {
  float es0 = 0;     // eye separation: pupil 3.5 to pupil 3.6
  float irisd0 = 0;  // iris diameter = upper to lower eyelid (3.1-3.3, 3.2-3.4), mean of both eyes
  float ens0 = 0;    // eye-nose separation: pupil line to nose bottom 9.15, vertical
  float mns0 = 0;    // mouth-nose separation: nose bottom 9.15 to the mouth line 2.2, vertical
  float mw0 = 0;     // mouth width: outer lip corners 8.3 to 8.4 (inner 2.4-2.5 if absent)

  // Size of one FAP step in `unit`: a length in model units, or radians for AU; 0 for kNone.
  float unitSize(FapUnit unit) const;
  // The displacement (or angle) of a FAP value: value * unitSize(fapInfo(fap).unit).
  float amount(int fap, float value) const { return value * unitSize(fapInfo(fap).unit); }
};

inline constexpr float kAngleUnit = 1e-5f;  // AU in radians

// Measures the FAPU from FDP landmarks ("fdp.G.I"). Errors: INVALID_ARGUMENT naming a missing
// FDP point or a degenerate distance.
Expected<Fapu> computeFapu(const Landmarks3D& fdp);

}  // namespace ph::rig
