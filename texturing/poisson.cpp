#include "texturing/poisson.h"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <algorithm>

namespace ph {

void GridGraph::buildLinkIndex() {
  link_start.assign(size_t(size()) + 1, 0);
  for (const auto& [a, b] : links) {
    if (a == b || label[a] < 0 || label[b] < 0) continue;
    ++link_start[a + 1];
    ++link_start[b + 1];
  }
  for (int c = 0; c < size(); ++c) link_start[c + 1] += link_start[c];
  link_target.assign(link_start.back(), 0);
  std::vector<int32_t> fill(link_start.begin(), link_start.end() - 1);
  for (const auto& [a, b] : links) {
    if (a == b || label[a] < 0 || label[b] < 0) continue;
    link_target[fill[a]++] = b;
    link_target[fill[b]++] = a;
  }
}

Status PoissonOptions::check() const {
  if (max_iterations < 1)
    return makeError(ErrorCode::kInvalidArgument, "max_iterations must be >= 1");
  if (!(tolerance > 0.0)) return makeError(ErrorCode::kInvalidArgument, "tolerance must be > 0");
  return {};
}

Expected<PoissonStats> solvePoisson(const GridGraph& graph, std::span<const uint8_t> fixed,
                                    int channels, std::span<float> values,
                                    std::span<const float> divergence,
                                    const PoissonOptions& options) {
  PH_RETURN_IF_ERROR(options.check());
  const size_t n = size_t(graph.size());
  if (channels < 1 || graph.label.size() != n || fixed.size() != n ||
      values.size() != n * size_t(channels) ||
      (!divergence.empty() && divergence.size() != n * size_t(channels)))
    return makeError(ErrorCode::kInvalidArgument,
                     "solvePoisson: array sizes do not match the grid");
  if (!graph.links.empty() && graph.link_start.size() != n + 1)
    return makeError(ErrorCode::kInvalidArgument, "solvePoisson: call GridGraph::buildLinkIndex()");

  // Free nodes in components that touch a fixed node; others have no unique solution.
  std::vector<int32_t> index(n, -1);
  std::vector<uint8_t> seen(n, 0);
  std::vector<int32_t> component, queue;
  std::vector<int32_t> unknowns;
  PoissonStats stats;
  for (size_t s = 0; s < n; ++s) {
    if (seen[s] || graph.label[s] < 0 || fixed[s]) continue;
    component.clear();
    queue.assign(1, int32_t(s));
    seen[s] = 1;
    bool anchored = false;
    while (!queue.empty()) {
      const int c = queue.back();
      queue.pop_back();
      component.push_back(c);
      graph.forEachNeighbor(c, [&](int nb) {
        if (fixed[nb]) {
          anchored = true;
        } else if (!seen[nb]) {
          seen[nb] = 1;
          queue.push_back(nb);
        }
      });
    }
    if (!anchored) {
      stats.unanchored += int(component.size());
      continue;
    }
    for (int c : component) {
      index[c] = int32_t(unknowns.size());
      unknowns.push_back(c);
    }
  }
  stats.unknowns = int(unknowns.size());
  if (unknowns.empty()) return stats;

  const int m = int(unknowns.size());
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(size_t(m) * 5);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(m, channels);
  for (int i = 0; i < m; ++i) {
    const int c = unknowns[i];
    int degree = 0;
    graph.forEachNeighbor(c, [&](int nb) {
      ++degree;
      if (index[nb] >= 0) {
        triplets.emplace_back(i, index[nb], -1.0);
      } else {  // fixed neighbour: moves to the right-hand side
        for (int k = 0; k < channels; ++k) rhs(i, k) += values[size_t(nb) * channels + k];
      }
    });
    triplets.emplace_back(i, i, double(degree));
    if (!divergence.empty())
      for (int k = 0; k < channels; ++k) rhs(i, k) += divergence[size_t(c) * channels + k];
  }
  Eigen::SparseMatrix<double> a(m, m);
  a.setFromTriplets(triplets.begin(), triplets.end());

  Eigen::MatrixXd x(m, channels);
  if (options.solver == PoissonOptions::Solver::kLdlt) {
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(a);
    if (ldlt.info() != Eigen::Success)
      return makeError(ErrorCode::kInternal, "solvePoisson: LDLT factorisation failed");
    x = ldlt.solve(rhs);
  } else {
    Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg(a);
    cg.setMaxIterations(options.max_iterations);
    cg.setTolerance(options.tolerance);
    for (int k = 0; k < channels; ++k) {
      Eigen::VectorXd guess(m);
      for (int i = 0; i < m; ++i) guess[i] = values[size_t(unknowns[i]) * channels + k];
      x.col(k) = cg.solveWithGuess(rhs.col(k), guess);
      stats.iterations = std::max(stats.iterations, int(cg.iterations()));
    }
  }
  for (int i = 0; i < m; ++i)
    for (int k = 0; k < channels; ++k) values[size_t(unknowns[i]) * channels + k] = float(x(i, k));
  return stats;
}

}  // namespace ph
