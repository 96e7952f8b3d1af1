#pragma once
// As-rigid-as-possible surface deformation (CGAL Surface_mesh_deformation, spokes-and-rims
// energy) behind a CGAL-free interface. A solver object keeps the factorisation for one set of
// control vertices, so re-solving with new targets (the inner loop of a non-rigid ICP) is cheap;
// changing the control set re-factorises.

#include <memory>
#include <span>
#include <vector>

#include "core/error.h"
#include "core/mesh.h"
#include "core/types.h"

namespace ph {

struct ArapOptions {
  int iterations = 6;       // ARAP local/global iterations per solve, >= 1
  double tolerance = 1e-4;  // relative energy change that stops early; 0 runs all iterations
  // > 0: smoothed-rotation ARAP (CGAL SRE_ARAP) with this weight of the neighbouring rotations
  // (relative to the mesh area; CGAL's own default is 0.02); 0: spokes-and-rims ARAP. 0..1000
  double rotation_smoothing = 0.0;
  Status check() const;
};

class ArapDeformer {
 public:
  // rest: the rest shape (its positions are the ARAP reference). roi: vertices allowed to move;
  // empty means every vertex. Faces CGAL cannot add (non-manifold) are left out of the energy.
  // Errors: INVALID_ARGUMENT (bad options or ROI index), INVALID_MESH (empty mesh).
  static Expected<ArapDeformer> create(const Mesh& rest, std::span<const int> roi,
                                       const ArapOptions& options = {});
  ~ArapDeformer();
  ArapDeformer(ArapDeformer&&) noexcept;
  ArapDeformer& operator=(ArapDeformer&&) noexcept;

  // Handle vertices (added to the ROI when outside it). Factorises only when the set differs from
  // the previous call's. Errors: INVALID_ARGUMENT (index out of range), FIT_FAILED (singular).
  Status setControls(std::span<const int> controls);
  // targets[i] is where controls[i] goes. Starts from the previous solution (warm start).
  // Returns #V positions; vertices outside the ROI keep their rest positions.
  Expected<std::vector<Vec3f>> solve(std::span<const Vec3f> targets);
  // Forgets the warm start: the next solve starts from the rest shape.
  void resetToRest();

  int numFactorizations() const;  // for tests of the factorise-once contract

 private:
  struct Impl;
  explicit ArapDeformer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// One-shot: deform `rest` so that controls[i] reaches targets[i]. Returns #V positions.
Expected<std::vector<Vec3f>> deformArap(const Mesh& rest, std::span<const int> roi,
                                        std::span<const int> controls,
                                        std::span<const Vec3f> targets,
                                        const ArapOptions& options = {});

}  // namespace ph
