#pragma once
// Soft-constrained ARAP refinement (on top of the CGAL ARAP stage of the fitter). CGAL's
// Surface_mesh_deformation only takes hard control vertices: a control is pinned in all three
// coordinates, so a 2D photo measurement also pins the unseen depth and a handle next to free
// vertices makes a bulge. Here every constraint is a quadratic penalty (x - t)^T A (x - t) with a
// symmetric positive semi-definite 3x3 A (rank 2 for one view's image-plane measurement), and
// the shape term is the ARAP energy (cotangent-weighted edges against the rest edges rotated by
// per-vertex rotations, Sorkine and Alexa 2007), minimised by local/global iterations:
//   sum_ij w_ij |(x_i - x_j) - (R_i + R_j)/2 (r_i - r_j)|^2 + sum_c (x_c - t_c)^T A_c (x_c - t_c)
//   + eps sum_i |x_i - s_i|^2   (s: the start shape; eps keeps unobserved components solvable).
// Solver/one-shot pairing: the solver analyses the sparsity once per mesh and ROI, factorises
// once per constraint set (numerically), and then re-solves with new rotations (or new targets
// under the same A's) by back substitution only.

#include <memory>
#include <span>
#include <vector>

#include "core/error.h"
#include "core/mesh.h"
#include "core/types.h"

namespace ph {

struct SoftArapOptions {
  int iterations = 3;  // local/global iterations per solve, >= 1
  // Weight of the pull to the start shape, relative to the mean Laplacian diagonal, >= 0 (1e-6:
  // only fixes otherwise free motions, e.g. depth of a part seen in one view only).
  double regularization = 1e-6;
  // Edge weights: cotangent (clamped below at `min_weight`) or uniform (1 per edge).
  bool cotangent = true;
  double min_weight = 0.05;  // > 0; a lower cotangent weight (obtuse triangles) is raised to this
  // Shape term: false, the ARAP edge energy above; true, Laplacian detail preservation
  // sum_i |L(x)_i - R_i L(r)_i|^2 with the normalised (weights / their sum) Laplacian, whose
  // squared operator interpolates between constraints smoothly instead of in tents.
  bool laplacian_detail = false;
  // Laplacian detail rows weighted by (vertex area / mean area)^p: 0 weighs every row alike (the
  // densely meshed eyes and lips then dominate), 1 is the area-weighted integral. -2..2
  double area_weight_power = 0.0;
  // Anisotropic penalties: conjugate gradients stop at this relative residual or iteration count.
  double cg_tolerance = 1e-6;   // (0, 1)
  int cg_max_iterations = 200;  // 1..10000
  Status check() const;
};

// Penalty (x_vertex - target)^T A (x_vertex - target); A symmetric positive semi-definite.
struct SoftConstraint {
  int vertex = -1;
  Mat3f A = Mat3f::Identity();
  Vec3f target = Vec3f::Zero();
};

class SoftArapSolver {
 public:
  // rest: the ARAP reference shape. roi: the vertices that move (empty: all); the others stay at
  // the positions of the start shape given to solve(). Errors: INVALID_MESH (empty mesh),
  // INVALID_ARGUMENT (bad options or ROI index).
  static Expected<SoftArapSolver> create(const Mesh& rest, std::span<const int> roi,
                                         const SoftArapOptions& options = {});
  ~SoftArapSolver();
  SoftArapSolver(SoftArapSolver&&) noexcept;
  SoftArapSolver& operator=(SoftArapSolver&&) noexcept;

  // Factorises the system for these penalties (at most one per ROI vertex is needed; repeated
  // vertices add up; vertices outside the ROI are ignored). Errors: INVALID_ARGUMENT (index out
  // of range, non-finite values), FIT_FAILED (factorisation failed).
  Status setConstraints(std::span<const SoftConstraint> constraints);
  // Starts from `start` (#V; its rotations against the rest shape start the iterations; non-ROI
  // vertices keep these positions) and returns #V positions.
  Expected<std::vector<Vec3f>> solve(std::span<const Vec3f> start);

  int numFactorizations() const;
  int numCgIterations() const;  // total conjugate-gradient iterations (anisotropic penalties)

 private:
  struct Impl;
  explicit SoftArapSolver(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// One-shot: create, setConstraints, solve.
Expected<std::vector<Vec3f>> deformSoftArap(const Mesh& rest, std::span<const int> roi,
                                            std::span<const SoftConstraint> constraints,
                                            std::span<const Vec3f> start,
                                            const SoftArapOptions& options = {});

}  // namespace ph
