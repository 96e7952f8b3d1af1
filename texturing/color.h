#pragma once
// Colour science for texture QA: sRGB <-> CIELAB (D65) and the CIEDE2000 colour difference
// (CIE 142-2001, implemented from the formula as restated by Sharma, Wu and Dalal 2005).

#include <cstdint>

#include "core/types.h"

namespace ph {

// CIELAB under D65: L* in 0..100, a*, b* roughly -128..127.
struct Lab {
  double l = 0.0;
  double a = 0.0;
  double b = 0.0;
};

// rgb: gamma-encoded sRGB in 0..1 per channel.
Lab srgbToLab(const Vec3f& rgb);
Lab srgb8ToLab(const uint8_t* rgb);  // 3 bytes
Vec3f labToSrgb(const Lab& lab);     // gamma-encoded, not clamped

// CIEDE2000 with the parametric factors kL = kC = kH = 1. Symmetric in its arguments.
double ciede2000(const Lab& x, const Lab& y);

}  // namespace ph
