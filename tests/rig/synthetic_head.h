#pragma once
// A procedural head with the TemplateHead structure, for rig tests that must not depend on the
// derived template: an ellipsoid skin with a cut mouth (separate upper/lower lip vertices),
// spherical eyeballs, a tongue and lower teeth, named regions, FDP points and an exact
// left/right symmetry map. Units are metres, +X is the person's left, the face looks along +Z.

#include "head/template_head.h"

namespace ph::rig::testing {

TemplateHead syntheticHead();

}  // namespace ph::rig::testing
