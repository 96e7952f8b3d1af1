// Stage 2 of the fit: non-rigid ICP (ARAP rounds, then soft rounds) from the global shape.
#include "fitting/internal/nonrigid_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <optional>
#include <set>

#include "fitting/arap_deformer.h"
#include "fitting/internal/rigid_groups.h"
#include "fitting/soft_deformer.h"

namespace ph::fitting_internal {
namespace {

// Keeps the per-vertex normal matrices positive definite where an observation's is singular.
constexpr float kTinyRegularization = 1e-20f;
// The sliding penalty is scaled like one of the two directions a 2D observation sees: half the
// trace of its normal matrix.
constexpr float kPerObservedDirection = 0.5f;

using NormalSystems = std::map<int, std::pair<Mat3f, Vec3f>>;  // vertex -> (A, b)
using Cameras = std::array<Camera, 2>;

// One round's observations: landmarks, silhouettes and their mirrored copies.
struct RoundObservations {
  std::vector<Obs> obs;      // everything the round fits
  std::vector<Obs> contour;  // the silhouette correspondences among them
};

// The vertices the soft stage moves: ROI vertices within soft_region_radius face heights of a
// matched landmark; the rest (back of the head, neck) keeps the ARAP result.
std::vector<int> softRegion(const FitContext& ctx, const std::vector<int>& roi,
                            std::span<const Vec3f> global, float face_h) {
  if (!(ctx.opt.soft_region_radius > 0)) return roi;
  std::vector<Vec3f> anchors;
  for (const FeatureMatch& m : ctx.matches)
    anchors.push_back(evalPoint(ctx.tmpl.features[size_t(m.feature)].point, global));
  const float r2 = std::pow(ctx.opt.soft_region_radius * face_h, 2.0f);
  std::vector<int> soft_roi;
  for (int v : roi)
    for (const Vec3f& a : anchors)
      if ((global[size_t(v)] - a).squaredNorm() < r2) {
        soft_roi.push_back(v);
        break;
      }
  return soft_roi;
}

RoundObservations roundObservations(const FitContext& ctx, const std::vector<Vec3f>& x,
                                    const Cameras& cams, const std::vector<char>& follow,
                                    bool soft_round) {
  const FitOptions& opt = ctx.opt;
  RoundObservations out;
  out.obs = landmarkObservations(ctx, x, cams.data());
  std::erase_if(out.obs, [&](const Obs& o) { return ctx.matches[size_t(o.landmark)].global_only; });
  for (int view = 0; view < 2; ++view) {
    if (!ctx.views[view].present) continue;
    if (!(view == kFront ? opt.nonrigid_front_contour : opt.nonrigid_profile_contour)) continue;
    std::vector<Obs> c = contourObservations(ctx, x, cams[size_t(view)], view);
    for (Obs& o : c) {
      o.weight = (soft_round ? std::sqrt(opt.soft_contour_weight) : 1.0f) /
                 pixelsPerUnit(cams[size_t(view)]);
      const Vec2f p = cams[size_t(view)].project(x[size_t(o.vertex)]).head<2>();
      if (opt.contour_step < 1) o.pixel = p + opt.contour_step * (o.pixel - p);
    }
    out.contour.insert(out.contour.end(), c.begin(), c.end());
  }
  out.obs.insert(out.obs.end(), out.contour.begin(), out.contour.end());
  const float sym_w = ctx.tmpl.symmetry.empty() ? 0.0f : opt.symmetry_weight;
  if (sym_w > 0) {
    const int nv = int(x.size());
    for (size_t i = 0, n = out.obs.size(); i < n; ++i) {
      Obs m = out.obs[i];
      const int mv = ctx.tmpl.symmetry[size_t(m.vertex)];
      if (mv < 0 || mv >= nv || follow[size_t(mv)]) continue;
      m.vertex = mv;
      m.mirrored = true;
      m.weight *= sym_w;
      out.obs.push_back(m);
    }
  }
  return out;
}

// The tangent-plane term of a landmark observation (see FitOptions::landmark_slide_weight), or in
// soft rounds, where it does not slide, the term that keeps the unseen coordinate.
Mat3f slideTerm(const FitOptions& opt, const Obs& o, const Mat3f& M,
                const Eigen::Matrix<float, 2, 3>& J, const Camera& cam,
                const std::vector<Vec3f>& vn, bool soft_round) {
  const float w2 = o.weight * o.weight;
  const float scale = kPerObservedDirection * w2 * (J.transpose() * J).trace();
  if (!vn.empty()) {
    // Motion along the vertex normal is penalised, scaled like one observed direction. Sliding
    // keeps n . d = 0, so the unseen depth moves by (image move) * tan(angle to the view ray):
    // near the silhouette a pixel of correction would become a long spike.
    const Vec3f& n = vn[size_t(o.vertex)];
    if (std::abs((M * n).dot(cam.viewDirection())) >= opt.landmark_slide_min_cos)
      return opt.landmark_slide_weight * scale * (n * n.transpose());
  }
  if (soft_round) {
    // Not sliding: the unseen coordinate stays, as a hard ARAP target keeps it (a free one would
    // follow the smoothness prior into a spike near the silhouette).
    const Vec3f d = Vec3f(J.row(0).transpose()).cross(Vec3f(J.row(1).transpose()));
    if (d.squaredNorm() > 0) return scale * (d * d.transpose()) / d.squaredNorm();
  }
  return Mat3f::Zero();
}

// Per vertex, the Gauss-Newton normal equations (A, b) of its own observations, with the
// sliding terms of vertices whose landmarks one view sees (or all, landmark_slide_both_views).
NormalSystems normalSystems(const FitContext& ctx, const std::vector<Vec3f>& x, const Cameras& cams,
                            const std::vector<Obs>& obs, bool soft_round) {
  const FitOptions& opt = ctx.opt;
  NormalSystems normal;
  std::map<int, std::pair<Mat3f, int>> slide;  // vertex -> (tangent term, view bits)
  std::vector<Vec3f> vn;
  if (opt.landmark_slide_weight > 0) vn = vertexNormals(x, ctx.tris);
  for (const Obs& o : obs) {
    const Vec3f x0 = x[size_t(o.vertex)];
    const Mat3f M = o.mirrored ? kMirror : Mat3f::Identity();
    const Vec3f p0 = M * x0 + o.offset;
    const Camera& cam = cams[size_t(o.view)];
    const Eigen::Matrix<float, 2, 3> J = projectionJacobian(cam, p0) * M;
    const Vec2f r = o.pixel - cam.project(p0).head<2>();
    auto& [A, b] = normal.try_emplace(o.vertex, Mat3f::Zero(), Vec3f::Zero()).first->second;
    const float w2 = o.weight * o.weight;
    A += w2 * J.transpose() * J;
    b += w2 * J.transpose() * r;
    if (o.landmark >= 0 && (!vn.empty() || soft_round)) {
      auto& [S, views] = slide.try_emplace(o.vertex, Mat3f::Zero(), 0).first->second;
      views |= 1 << o.view;
      S += slideTerm(opt, o, M, J, cam, vn, soft_round);
    }
  }
  for (const auto& [v, sv] : slide)
    if (sv.second != 3 || opt.landmark_slide_both_views) normal[v].first += sv.first;
  return normal;
}

// Regularised solve of A d = b, with a weak pull to the current place so unobserved directions
// stay.
Vec3f regularisedSolve(const FitOptions& opt, Mat3f A, const Vec3f& b) {
  const float reg = opt.target_regularization * A.trace() + kTinyRegularization;
  A += reg * Mat3f::Identity();
  return A.ldlt().solve(b);
}

// Per-vertex targets: one Gauss-Newton step of each vertex's own observations.
std::map<int, Vec3f> vertexTargets(const FitOptions& opt, const NormalSystems& normal,
                                   const std::vector<Vec3f>& x) {
  std::map<int, Vec3f> targets;
  for (const auto& [v, ab] : normal)
    targets[v] = x[size_t(v)] + regularisedSolve(opt, ab.first, ab.second);
  return targets;
}

// Soft refinement: the vertex's own observations as a penalty; directions no view observes are
// left to the shape term instead of being pinned.
std::vector<SoftConstraint> softConstraints(const FitOptions& opt, const NormalSystems& normal,
                                            const std::map<int, Vec3f>& targets,
                                            const FeaturePatches& patches,
                                            const std::vector<Vec3f>& x) {
  std::vector<SoftConstraint> cons;
  for (const auto& [v, ab] : normal) cons.push_back({v, opt.soft_weight * ab.first, targets.at(v)});
  if (!opt.soft_patches) return cons;
  // Graded patches: a neighbour takes w times the handle's displacement, measured with the
  // handle's own observation matrix (unseen directions stay free here too).
  NormalSystems acc;  // vertex -> (sum w A, sum w A t)
  for (const auto& [h, patch] : patches) {
    auto it = normal.find(h);
    if (it == normal.end()) continue;
    const Mat3f& Ah = it->second.first;
    const Vec3f d = targets.at(h) - x[size_t(h)];
    for (const auto& [u, w] : patch) {
      if (normal.count(u)) continue;
      auto& [A, b] = acc.try_emplace(u, Mat3f::Zero(), Vec3f::Zero()).first->second;
      A += w * Ah;
      b += w * Ah * (x[size_t(u)] + d);
    }
  }
  for (const auto& [u, ab] : acc)
    cons.push_back({u, opt.soft_weight * opt.soft_patch_weight * ab.first,
                    regularisedSolve(opt, ab.first, ab.second)});
  return cons;
}

// Hard ARAP handles: the vertex targets, and patch neighbours taking w times their handle's
// displacement (Shepard blend).
void addPatchTargets(const FeaturePatches& patches, const std::vector<Vec3f>& x,
                     std::map<int, Vec3f>* targets) {
  std::map<int, std::pair<Vec3f, float>> patch_acc;
  for (const auto& [h, patch] : patches) {
    auto it = targets->find(h);
    if (it == targets->end()) continue;
    const Vec3f d = it->second - x[size_t(h)];
    for (const auto& [u, w] : patch) {
      auto& [sum, ws] = patch_acc.try_emplace(u, Vec3f::Zero(), 0.0f).first->second;
      sum += w * d;
      ws += w;
    }
  }
  for (const auto& [u, acc] : patch_acc) {
    if (targets->count(u)) continue;
    (*targets)[u] = x[size_t(u)] + acc.first / std::max(1.0f, acc.second);
  }
}

// The non-rigid stage's solvers and fixed data.
struct NonrigidSolvers {
  DeformableSplit split;
  std::vector<RigidGroup> followers;
  FeaturePatches patches;
  std::optional<ArapDeformer> arap;
  std::optional<SoftArapSolver> soft;
};

Expected<NonrigidSolvers> makeSolvers(FitContext& ctx, const std::vector<Vec3f>& global) {
  const FitOptions& opt = ctx.opt;
  NonrigidSolvers s;
  // Parts of the deformable set without any feature handle cannot be solved; they follow rigidly
  // like the rigid parts.
  std::vector<int> handles;
  for (const FeatureMatch& m : ctx.matches)
    handles.push_back(dominantVertex(ctx.tmpl.features[size_t(m.feature)].point));
  s.split = splitDeformable(ctx.rigid, ctx.tris, handles);
  s.followers = buildRigidGroups(s.split.follow, global, ctx.tris, opt.rigid_anchor_count);
  for (size_t v = 0; v < s.split.follow.size(); ++v)
    if (s.split.follow[v]) ctx.contour_ok[v] = 0;

  Mesh rest = ctx.tmpl.mesh;
  rest.setPositions(global);
  auto deformer = ArapDeformer::create(rest, s.split.roi, opt.arap);
  if (!deformer) return deformer.error();
  s.arap.emplace(std::move(*deformer));
  const float face_h = faceHeight(ctx, global);
  if (opt.soft_rounds > 0) {
    auto soft =
        SoftArapSolver::create(rest, softRegion(ctx, s.split.roi, global, face_h), opt.soft);
    if (!soft) return soft.error();
    s.soft.emplace(std::move(*soft));
  }
  s.patches = featurePatches(ctx, global, s.split.follow, opt.feature_patch_radius * face_h);
  return s;
}

}  // namespace

FeaturePatches featurePatches(const FitContext& ctx, std::span<const Vec3f> pos,
                              const std::vector<char>& follow, float radius) {
  FeaturePatches patches;
  if (!(radius > 0)) return patches;
  const std::vector<std::vector<int>> rings = ctx.tmpl.mesh.vertexNeighbors();
  for (const FeatureMatch& m : ctx.matches) {
    const int h = dominantVertex(ctx.tmpl.features[size_t(m.feature)].point);
    if (patches.count(h)) continue;
    std::vector<std::pair<int, float>>& patch = patches[h];
    std::vector<int> stack = {h};
    std::set<int> seen = {h};
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (int u : rings[size_t(v)]) {
        if (seen.count(u) || follow[size_t(u)]) continue;
        seen.insert(u);
        const float d = (pos[size_t(u)] - pos[size_t(h)]).norm();
        if (d >= radius) continue;
        const float q = 1 - (d / radius) * (d / radius);
        const float w = q * q;
        if (w >= ctx.opt.feature_patch_min_weight) patch.emplace_back(u, w);
        stack.push_back(u);
      }
    }
    std::sort(patch.begin(), patch.end());
  }
  return patches;
}

Expected<NonrigidFit> runNonrigidFit(FitContext& ctx, const GlobalFit& global_fit,
                                     const std::vector<Vec3f>& global) {
  const FitOptions& opt = ctx.opt;
  auto solvers = makeSolvers(ctx, global);
  if (!solvers) return solvers.error();
  NonrigidSolvers& s = *solvers;
  const Cameras& cams = global_fit.cameras;
  NonrigidFit out;
  out.positions = global;
  std::vector<Vec3f>& x = out.positions;
  for (int round = 0; round < opt.icp_rounds + opt.soft_rounds; ++round) {
    const bool soft_round = round >= opt.icp_rounds;
    RoundObservations ro = roundObservations(ctx, x, cams, s.split.follow, soft_round);
    out.last_contour = std::move(ro.contour);
    const NormalSystems normal = normalSystems(ctx, x, cams, ro.obs, soft_round);
    std::map<int, Vec3f> targets = vertexTargets(opt, normal, x);
    if (soft_round) {
      PH_RETURN_IF_ERROR(
          s.soft->setConstraints(softConstraints(opt, normal, targets, s.patches, x)));
      auto solved = s.soft->solve(x);
      if (!solved) return solved.error();
      x = std::move(*solved);
    } else {
      addPatchTargets(s.patches, x, &targets);
      std::vector<int> controls;
      std::vector<Vec3f> target_pos;
      for (const auto& [v, t] : targets) controls.push_back(v), target_pos.push_back(t);
      PH_RETURN_IF_ERROR(s.arap->setControls(controls));
      auto solved = s.arap->solve(target_pos);
      if (!solved) return solved.error();
      x = std::move(*solved);
    }
    placeRigid(s.followers, global, x, opt.rigid_min_anchors);
  }
  out.arap_factorizations = s.arap->numFactorizations();
  return out;
}

}  // namespace ph::fitting_internal
