#pragma once
// Packing of atlas islands into the square, internal to photohead_texturing (atlas_pack.cpp):
// rectangle packing of the islands' boxes and bitmap packing of their occupancy masks, each
// searched for the largest scale at which everything fits.

#include <vector>

#include "core/types.h"
#include "texturing/atlas.h"

namespace ph::internal {

// Cells per side of the occupancy masks: the width of their bit rows (std::bitset<256>).
constexpr int kMaxMaskCells = 256;
// Slack of the skyline packer's float comparisons, in texels.
constexpr float kFitSlack = 1e-4f;
constexpr float kSameHeight = 1e-6f;

float cross2(const Vec2f& a, const Vec2f& b);
// Andrew's monotone chain; returns the hull counter-clockwise.
std::vector<Vec2f> convexHull(std::vector<Vec2f> p);
// Rotation angle that minimises the bounding-box area: one hull edge lies on the box.
float minAreaAngle(const std::vector<Vec2f>& hull);
// Turns island-local points (box [0,w] x [0,h]) by `quarter` quarter turns, keeping them in
// the turned box's positive quadrant.
Vec2f turn(const Vec2f& p, const Vec2f& e, int quarter);

// One island shaped for packing: local 2D coordinates in metres (#faces*3, the island's
// faces in order), turned to a minimal box whose lower-left corner is the origin.
struct IslandShape {
  std::vector<Vec2f> pts;
  Vec2f extent = Vec2f::Zero();  // box size, metres (> 0)
};

// Where the islands go: scale in texels per metre, per island the lower-left corner of its
// turned box in texels and its quarter turns.
struct Packing {
  float scale = 0.0f;
  std::vector<Vec2f> origin;
  std::vector<int> quarter;
};

// Skyline bottom-left packing of the islands' boxes (plus gutter), bisecting the scale.
// Empty origins when nothing fits.
Packing packBoxes(const std::vector<IslandShape>& shapes, const AtlasOptions& options);
// Occupancy-mask packing on a grid of gutter-sized cells, bisecting from
// mask_search_start * box_scale. scale 0 when it found nothing.
Packing packMasks(const std::vector<IslandShape>& shapes, float box_scale,
                  const AtlasOptions& options);

}  // namespace ph::internal
