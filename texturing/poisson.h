#pragma once
// Poisson / Laplace solves on image domains with arbitrary connectivity: the texture-space
// workhorse for seam levelling, hole filling and false-ear inpainting.

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "core/error.h"

namespace ph {

// Graph on a width x height grid. Cells with label >= 0 are nodes; 4-neighbours with the same
// label are connected (different labels = different UV charts, so colour does not leak through
// the gutter); `links` add edges between any two cells (UV seams: texels that touch in 3D).
struct GridGraph {
  int width = 0;
  int height = 0;
  std::vector<int32_t> label;                      // width * height, -1 outside the domain
  std::vector<std::pair<int32_t, int32_t>> links;  // pairs of cell indices y * width + x

  int size() const { return width * height; }
  // Calls f(neighbour) for every graph neighbour of cell c (4-neighbours of equal label, links).
  // Links are looked up through an index built by buildLinkIndex().
  void buildLinkIndex();
  template <typename F>
  void forEachNeighbor(int c, F&& f) const;

  std::vector<int32_t> link_start;  // size()+1 offsets into link_target (after buildLinkIndex)
  std::vector<int32_t> link_target;
};

struct PoissonOptions {
  enum class Solver { kLdlt, kConjugateGradient };
  Solver solver = Solver::kLdlt;  // direct solve; CG for very large domains
  int max_iterations = 2000;      // CG only, >= 1
  double tolerance = 1e-6;        // CG relative residual, > 0

  Status check() const;
};

struct PoissonStats {
  int unknowns = 0;    // free nodes solved for
  int unanchored = 0;  // free nodes in components without a fixed node (left unchanged)
  int iterations = 0;  // CG iterations (0 for LDLT)
};

// Solves, for every free node i with neighbours N(i):  sum_j (u_i - u_j) = divergence_i,
// with u fixed (Dirichlet) on cells where fixed[c] != 0. values: width*height*channels floats,
// read for fixed cells, overwritten for solved ones. divergence: empty (Laplace equation) or
// width*height*channels. Guidance gradient g gives divergence_i = sum_j (g_i - g_j).
// Errors: INVALID_ARGUMENT (sizes, options), INTERNAL (factorisation failure).
Expected<PoissonStats> solvePoisson(const GridGraph& graph, std::span<const uint8_t> fixed,
                                    int channels, std::span<float> values,
                                    std::span<const float> divergence = {},
                                    const PoissonOptions& options = {});

template <typename F>
void GridGraph::forEachNeighbor(int c, F&& f) const {
  const int32_t l = label[c];
  const int x = c % width, y = c / width;
  if (x > 0 && label[c - 1] == l) f(c - 1);
  if (x + 1 < width && label[c + 1] == l) f(c + 1);
  if (y > 0 && label[c - width] == l) f(c - width);
  if (y + 1 < height && label[c + width] == l) f(c + width);
  if (!link_start.empty())
    for (int k = link_start[c]; k < link_start[c + 1]; ++k) f(link_target[k]);
}

}  // namespace ph
