#pragma once
// A statistical head-shape model on the template's topology: the ICT-FaceKit light model's
// neutral, its first identity (PCA) modes and a few expression shapes, transferred onto the
// template head by tools/shape_model/derive_shape_model.cpp and shipped as one compact asset
// (head/assets/shape_model.bin, copied into the asset cache at build time).
// Units: metres, in the template's frame (+Y up, the face along +Z, midline at x = 0).
//
// Asset layout (little-endian):
//   char[4] "PHSM"; uint32 version (1); uint32 #V; uint32 K (identity modes); uint32 E;
//   E x char[32] expression names (NUL-padded);
//   float32 neutral[#V*3];
//   (K + E) x { float32 scale; float16 column[#V*3] }: offset = half * scale.
// A person is neutral + sum_k w_k mode_k with w_k ~ N(0, 1) (the modes carry their own
// standard deviation); an expression e at weight 1 is the full ARKit-style shape.

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/types.h"

namespace ph {

struct ShapeModel {
  std::vector<Vec3f> neutral;                 // #V
  int num_identity = 0;                       // K: the first K columns of `basis`
  std::vector<std::string> expression_names;  // E: the last E columns, e.g. "jawOpen"
  // 3#V x (K + E): column c holds the offsets of vertex v at rows 3v .. 3v+2.
  Eigen::MatrixXf basis;

  int numVertices() const { return int(neutral.size()); }
  int numExpressions() const { return int(expression_names.size()); }
  int expressionIndex(const std::string& name) const;  // -1 when absent
  // neutral + sum identity[k] mode_k + sum expression[e] expression_e. Shorter spans leave the
  // remaining coefficients at 0. Returns #V positions.
  std::vector<Vec3f> evaluate(std::span<const float> identity,
                              std::span<const float> expression = {}) const;
};

// Errors: IO_ERROR, ASSET_CORRUPT (bad magic, version or size).
Expected<ShapeModel> readShapeModel(const std::filesystem::path& path);
// Writes the asset, quantising each column to float16 with a per-column scale.
// Errors: INVALID_ARGUMENT (inconsistent sizes, a name longer than 31 characters), IO_ERROR.
Status writeShapeModel(const ShapeModel& model, const std::filesystem::path& path);

// The installed asset (assetDir()/shape_model/shape_model.bin).
// Errors: ASSET_MISSING, ASSET_CORRUPT, IO_ERROR.
Expected<ShapeModel> loadShapeModel();

}  // namespace ph
