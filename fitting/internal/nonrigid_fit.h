#pragma once
// Stage 2 of the fit: non-rigid ICP from the globally fitted shape, ARAP rounds with hard
// handles and then soft rounds with penalties. Internal to photohead_fitting.

#include <map>
#include <utility>
#include <vector>

#include "core/error.h"
#include "fitting/internal/fit_context.h"
#include "fitting/internal/global_fit.h"

namespace ph::fitting_internal {

// Graded feature patches: handle vertex -> (neighbour, weight in (0, 1]) sorted by neighbour.
using FeaturePatches = std::map<int, std::vector<std::pair<int, float>>>;

// Vertices within `radius` (along mesh edges from the handle, straight-line distance at `pos`) of
// each matched feature's handle vertex, weighted (1 - (d/r)^2)^2, keeping weights of at least
// FitOptions::feature_patch_min_weight; `follow` vertices are never reached. radius 0: none.
FeaturePatches featurePatches(const FitContext& ctx, std::span<const Vec3f> pos,
                              const std::vector<char>& follow, float radius);

struct NonrigidFit {
  std::vector<Vec3f> positions;   // #V
  std::vector<Obs> last_contour;  // the last round's silhouette correspondences
  int arap_factorizations = 0;
};

// Runs FitOptions::icp_rounds ARAP rounds, then soft_rounds soft rounds, from `global` (the
// global fit's shape with rigid parts placed). Narrows ctx.contour_ok to the solved vertices.
// Errors: FIT_FAILED or INVALID_ARGUMENT from the deformers.
Expected<NonrigidFit> runNonrigidFit(FitContext& ctx, const GlobalFit& global_fit,
                                     const std::vector<Vec3f>& global);

}  // namespace ph::fitting_internal
