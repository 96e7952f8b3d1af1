#pragma once
// Rasterising a mesh in UV space: which triangle, and where in it, every texel centre lies.

#include <cstdint>
#include <span>
#include <vector>

#include "core/types.h"

namespace ph {

// UV convention (OBJ / glTF-after-flip): u to the right, v up; texel row 0 is at v = 1.
// Texel (x, y) has its centre at uv = ((x + 0.5) / width, 1 - (y + 0.5) / height).
inline Vec2f uvToTexel(const Vec2f& uv, int width, int height) {
  return Vec2f(uv.x() * width, (1.0f - uv.y()) * height);
}
inline Vec2f texelToUv(const Vec2f& texel, int width, int height) {
  return Vec2f(texel.x() / width, 1.0f - texel.y() / height);
}

struct TexelMap {
  int width = 0;
  int height = 0;
  Raster<int32_t> face;    // triangle per texel; -1 where no triangle (not even by dilation)
  Raster<uint8_t> inside;  // 1: centre inside its triangle; 0: filled by gutter dilation
  std::vector<Vec2f> corner_texels;  // #F*3 triangle corners in texel units

  // Weights of face(x, y)'s corners at the texel centre, clamped into the triangle. Computed
  // on demand: a stored #texels by 3 float raster (48 MB at 2048^2) cost more to allocate
  // and fill than recomputing it where it is read.
  Vec3f barycentric(int x, int y) const;
};

// corner_uvs: #F*3. Texels whose centres fall in several triangles keep the last one.
// dilate_px > 0 extends every island outwards by that many texels (each new texel takes the
// nearest triangle of an already covered 4-neighbour), so bilinear and mip sampling at island
// borders reads surface colour, not background.
TexelMap rasterizeUv(std::span<const Vec2f> corner_uvs, int width, int height, int dilate_px);

}  // namespace ph
