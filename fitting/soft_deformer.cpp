#include "fitting/soft_deformer.h"

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <string>

namespace ph {
namespace {

using Mat3d = Eigen::Matrix3d;
using Vec3d = Eigen::Vector3d;
using SpMat = Eigen::SparseMatrix<double>;

struct Edge {
  int a = 0, b = 0;
  double w = 1;
};

}  // namespace

Status SoftArapOptions::check() const {
  if (iterations < 1 || iterations > 1000)
    return makeError(ErrorCode::kInvalidArgument, "SoftArapOptions.iterations must be in 1..1000");
  if (!(regularization >= 0 && regularization <= 1))
    return makeError(ErrorCode::kInvalidArgument,
                     "SoftArapOptions.regularization must be in [0, 1]");
  if (!(min_weight > 0 && min_weight <= 1))
    return makeError(ErrorCode::kInvalidArgument, "SoftArapOptions.min_weight must be in (0, 1]");
  if (!(area_weight_power >= -2 && area_weight_power <= 2))
    return makeError(ErrorCode::kInvalidArgument,
                     "SoftArapOptions.area_weight_power must be in [-2, 2]");
  if (!(cg_tolerance > 0 && cg_tolerance < 1))
    return makeError(ErrorCode::kInvalidArgument, "SoftArapOptions.cg_tolerance must be in (0, 1)");
  if (cg_max_iterations < 1 || cg_max_iterations > 10000)
    return makeError(ErrorCode::kInvalidArgument,
                     "SoftArapOptions.cg_max_iterations must be in 1..10000");
  return Status::success();
}

struct SoftArapSolver::Impl {
  SoftArapOptions options;
  std::vector<Vec3d> rest;                 // #V
  std::vector<int> index;                  // #V: unknown block of a ROI vertex, or -1
  std::vector<int> roi;                    // block -> vertex
  std::vector<Edge> edges;                 // unique, with at least one ROI end
  std::vector<std::vector<int>> incident;  // #V: edges at the vertex
  double eps = 0;                          // absolute pull to the start shape
  SpMat shape;                             // n x n: shape term of one coordinate, + eps
  // Fill-reducing ordering of the shape pattern, found once; every factor below uses it.
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> perm, perm_inv;
  bool analysed = false;
  // Single precision: the factors only precondition (or, for isotropic penalties, solve a
  // well-conditioned system to well below a micrometre); about half the cost of double.
  using SpMatF = Eigen::SparseMatrix<float>;
  using Factor = Eigen::SimplicialLDLT<SpMatF, Eigen::Lower, Eigen::NaturalOrdering<int>>;
  Factor factor[3];
  bool pattern_done[3] = {
      false, false, false};  // per coordinate; isotropic penalties use factor[0] for all three
  bool isotropic = true;
  // Solves the per-coordinate systems (column k with factor[k], or factor[0]).
  Eigen::MatrixXd solveCoordinates(const Eigen::MatrixXd& B) const {
    const Eigen::MatrixXf Bp = (perm * B).cast<float>();
    Eigen::MatrixXf Xp(Bp.rows(), 3);
    if (isotropic) {
      Xp = factor[0].solve(Bp);
    } else {
      for (int k = 0; k < 3; ++k) Xp.col(k) = factor[k].solve(Bp.col(k));
    }
    return perm_inv * Xp.cast<double>();
  }
  std::vector<Mat3d> blocks;  // per ROI vertex: sum of the penalty matrices
  int cg_iterations = 0;
  std::vector<Vec3d> data_rhs;  // per block: sum of A t
  // Laplacian detail: rows (vertex, its normalised Laplacian as (vertex, coefficient) pairs).
  std::vector<int> rows;
  std::vector<double> row_scale;  // square root of the row's weight
  SpMat lap;                      // rows x ROI
  std::vector<std::vector<std::pair<int, double>>> row_coeffs;
  int factorizations = 0;
};

SoftArapSolver::SoftArapSolver(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SoftArapSolver::~SoftArapSolver() = default;
SoftArapSolver::SoftArapSolver(SoftArapSolver&&) noexcept = default;
SoftArapSolver& SoftArapSolver::operator=(SoftArapSolver&&) noexcept = default;

Expected<SoftArapSolver> SoftArapSolver::create(const Mesh& rest, std::span<const int> roi,
                                                const SoftArapOptions& options) {
  PH_RETURN_IF_ERROR(options.check());
  const int nv = rest.numVertices();
  if (nv == 0 || rest.numFaces() == 0)
    return makeError(ErrorCode::kInvalidMesh, "SoftArapSolver: empty mesh");
  auto m = std::make_unique<Impl>();
  m->options = options;
  for (const Vec3f& p : rest.positions()) m->rest.push_back(p.cast<double>());
  m->index.assign(size_t(nv), -1);
  if (roi.empty()) {
    for (int v = 0; v < nv; ++v) m->index[size_t(v)] = 0;
  } else {
    for (int v : roi) {
      if (v < 0 || v >= nv)
        return makeError(ErrorCode::kInvalidArgument, "SoftArapSolver: ROI vertex out of range");
      m->index[size_t(v)] = 0;
    }
  }
  for (int v = 0; v < nv; ++v)
    if (m->index[size_t(v)] >= 0) m->index[size_t(v)] = int(m->roi.size()), m->roi.push_back(v);

  // Edge weights: half the sum of the cotangents of the opposite angles.
  std::vector<std::pair<std::pair<int, int>, double>> halves;  // one per triangle side
  for (const Vec3i& t : rest.triangles()) {
    if (m->index[size_t(t[0])] < 0 && m->index[size_t(t[1])] < 0 && m->index[size_t(t[2])] < 0)
      continue;  // no edge of it enters the energy
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
      double w = 1.0;
      if (options.cotangent) {
        const Vec3d u = m->rest[size_t(a)] - m->rest[size_t(c)],
                    v = m->rest[size_t(b)] - m->rest[size_t(c)];
        const double s = u.cross(v).norm();
        w = s > 1e-30 ? 0.5 * u.dot(v) / s : 0.0;
      }
      halves.push_back({{std::min(a, b), std::max(a, b)}, options.cotangent ? w : 0.5});
    }
  }
  std::sort(halves.begin(), halves.end(),
            [](const auto& p, const auto& q) { return p.first < q.first; });
  std::vector<std::pair<std::pair<int, int>, double>> weights;
  for (const auto& h : halves) {
    if (!weights.empty() && weights.back().first == h.first)
      weights.back().second += h.second;
    else
      weights.push_back(h);
  }
  m->incident.assign(size_t(nv), {});
  for (const auto& [ab, w] : weights) {
    const int a = ab.first, b = ab.second;
    if (m->index[size_t(a)] < 0 && m->index[size_t(b)] < 0) continue;
    const double ww = options.cotangent ? std::clamp(w, options.min_weight, 1e3) : 1.0;
    m->incident[size_t(a)].push_back(int(m->edges.size()));
    m->incident[size_t(b)].push_back(int(m->edges.size()));
    m->edges.push_back({a, b, ww});
  }

  // Scalar shape matrix S (n x n, one coordinate); the 3n system is S (x) I3 plus the 3x3
  // constraint blocks.
  const int n = int(m->roi.size());
  std::vector<Eigen::Triplet<double>> trip;
  if (options.laplacian_detail) {
    // Rows: every vertex whose Laplacian involves a ROI vertex. S = L^T L over the ROI columns.
    std::vector<Eigen::Triplet<double>> lt;
    // Row weights (vertex area / mean area)^p, applied as their square roots to L.
    std::vector<double> scale(static_cast<size_t>(nv), 1.0);
    if (options.area_weight_power != 0) {
      std::vector<double> area(static_cast<size_t>(nv), 0.0);
      for (const Vec3i& t : rest.triangles()) {
        const Vec3d& a = m->rest[size_t(t[0])];
        const double third =
            (m->rest[size_t(t[1])] - a).cross(m->rest[size_t(t[2])] - a).norm() / 6;
        for (int k = 0; k < 3; ++k) area[size_t(t[k])] += third;
      }
      double mean = 0;
      for (int v : m->roi) mean += area[size_t(v)] / double(std::max<size_t>(1, m->roi.size()));
      mean = std::max(mean, 1e-30);
      for (int v = 0; v < nv; ++v)
        scale[size_t(v)] = std::pow(std::max(area[size_t(v)], 1e-3 * mean) / mean,
                                    0.5 * options.area_weight_power);
    }
    for (int v = 0; v < nv; ++v) {
      if (m->incident[size_t(v)].empty()) continue;
      double W = 0;
      for (int ei : m->incident[size_t(v)]) W += m->edges[size_t(ei)].w;
      std::vector<std::pair<int, double>> c = {{v, 1.0}};
      for (int ei : m->incident[size_t(v)]) {
        const Edge& e = m->edges[size_t(ei)];
        c.emplace_back(e.a == v ? e.b : e.a, -e.w / W);
      }
      const int r = int(m->rows.size());
      m->rows.push_back(v);
      for (const auto& [u, w] : c)
        if (m->index[size_t(u)] >= 0) lt.emplace_back(r, m->index[size_t(u)], w * scale[size_t(v)]);
      m->row_scale.push_back(scale[size_t(v)]);
      m->row_coeffs.push_back(std::move(c));
    }
    m->lap.resize(long(m->rows.size()), n);
    m->lap.setFromTriplets(lt.begin(), lt.end());
    m->shape = SpMat(m->lap.transpose()) * m->lap;
  } else {
    for (const Edge& e : m->edges) {
      const int ia = m->index[size_t(e.a)], ib = m->index[size_t(e.b)];
      if (ia >= 0) trip.emplace_back(ia, ia, e.w);
      if (ib >= 0) trip.emplace_back(ib, ib, e.w);
      if (ia >= 0 && ib >= 0) trip.emplace_back(ia, ib, -e.w), trip.emplace_back(ib, ia, -e.w);
    }
    m->shape.resize(n, n);
    m->shape.setFromTriplets(trip.begin(), trip.end());
  }
  double mean_diag = 0;
  for (int i = 0; i < n; ++i) mean_diag += m->shape.coeff(i, i) / std::max(1, n);
  m->eps = options.regularization * std::max(mean_diag, 1e-12) + 1e-12;
  for (int i = 0; i < n; ++i) m->shape.coeffRef(i, i) += m->eps;
  m->shape.makeCompressed();
  m->data_rhs.assign(size_t(n), Vec3d::Zero());
  return SoftArapSolver(std::move(m));
}

Status SoftArapSolver::setConstraints(std::span<const SoftConstraint> constraints) {
  Impl& m = *impl_;
  const int nv = int(m.rest.size()), n = int(m.roi.size());
  std::vector<Mat3d> blocks(static_cast<size_t>(n), Mat3d::Zero());
  std::fill(m.data_rhs.begin(), m.data_rhs.end(), Vec3d::Zero());
  bool isotropic = true;
  for (const SoftConstraint& c : constraints) {
    if (c.vertex < 0 || c.vertex >= nv)
      return makeError(ErrorCode::kInvalidArgument, "SoftArapSolver: constraint out of range");
    if (!c.A.allFinite() || !c.target.allFinite())
      return makeError(ErrorCode::kInvalidArgument, "SoftArapSolver: non-finite constraint");
    const int i = m.index[size_t(c.vertex)];
    if (i < 0) continue;
    const Mat3d A = 0.5 * (c.A + c.A.transpose()).cast<double>();
    blocks[size_t(i)] += A;
    m.data_rhs[size_t(i)] += A * c.target.cast<double>();
  }
  for (const Mat3d& A : blocks)
    if ((A - (A.trace() / 3) * Mat3d::Identity()).cwiseAbs().maxCoeff() > 1e-9 * A.trace())
      isotropic = false;
  m.isotropic = isotropic;
  if (!m.analysed) {
    Eigen::AMDOrdering<int> amd;
    const SpMat full = m.shape;
    amd(full, m.perm_inv);
    m.perm = m.perm_inv.inverse();
    m.analysed = true;
  }
  // Isotropic penalties: one n x n system for all three coordinates, solved exactly. Otherwise
  // the coordinates couple through the 3x3 blocks: the three per-coordinate systems with the
  // blocks' diagonals precondition conjugate gradients on the coupled system (factorising the
  // 3n system directly costs about thirty times more).
  for (int k = 0; k < (isotropic ? 1 : 3); ++k) {
    SpMat K = m.shape;
    for (int i = 0; i < n; ++i)
      K.coeffRef(i, i) += isotropic ? blocks[size_t(i)].trace() / 3 : blocks[size_t(i)](k, k);
    SpMat Kp(n, n);
    Kp.selfadjointView<Eigen::Lower>() = K.selfadjointView<Eigen::Lower>().twistedBy(m.perm);
    const Impl::SpMatF Kf = Kp.cast<float>();
    if (!m.pattern_done[k]) m.factor[k].analyzePattern(Kf), m.pattern_done[k] = true;
    m.factor[k].factorize(Kf);
    if (m.factor[k].info() != Eigen::Success)
      return makeError(ErrorCode::kFitFailed, "SoftArapSolver: factorisation failed");
  }
  m.blocks = std::move(blocks);
  ++m.factorizations;
  return Status::success();
}

Expected<std::vector<Vec3f>> SoftArapSolver::solve(std::span<const Vec3f> start) {
  Impl& m = *impl_;
  const int nv = int(m.rest.size()), n = int(m.roi.size());
  if (m.factorizations == 0)
    return makeError(ErrorCode::kInvalidArgument, "SoftArapSolver::solve before setConstraints");
  if (int(start.size()) != nv)
    return makeError(ErrorCode::kInvalidArgument, "SoftArapSolver::solve: start is not #V");
  std::vector<Vec3d> x(static_cast<size_t>(nv)), s(static_cast<size_t>(nv));
  for (int v = 0; v < nv; ++v) s[size_t(v)] = x[size_t(v)] = start[size_t(v)].cast<double>();
  std::vector<Mat3d> R(static_cast<size_t>(nv), Mat3d::Identity());
  Eigen::VectorXd rhs(3 * n);
  for (int it = 0; it < m.options.iterations; ++it) {
    // Local step: the rotation that best takes each vertex's rest edges to its current edges.
    for (int v = 0; v < nv; ++v) {
      if (m.incident[size_t(v)].empty()) continue;
      Mat3d S = Mat3d::Zero();
      for (int ei : m.incident[size_t(v)]) {
        const Edge& e = m.edges[size_t(ei)];
        const int u = e.a == v ? e.b : e.a;
        S += e.w * (m.rest[size_t(v)] - m.rest[size_t(u)]) *
             (x[size_t(v)] - x[size_t(u)]).transpose();
      }
      Eigen::JacobiSVD<Mat3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Mat3d U = svd.matrixU();
      Mat3d Rv = svd.matrixV() * U.transpose();
      if (Rv.determinant() < 0) {
        U.col(2) *= -1;
        Rv = svd.matrixV() * U.transpose();
      }
      R[size_t(v)] = Rv;
    }
    // Global step.
    for (int i = 0; i < n; ++i)
      rhs.segment<3>(3 * i) = m.data_rhs[size_t(i)] + m.eps * s[size_t(m.roi[size_t(i)])];
    if (m.options.laplacian_detail) {
      // rhs += L^T (R L(r) - L_fixed x_fixed), per coordinate.
      Eigen::MatrixXd target(long(m.rows.size()), 3);
      for (size_t r = 0; r < m.rows.size(); ++r) {
        Vec3d lr = Vec3d::Zero(), fixed = Vec3d::Zero();
        for (const auto& [u, w] : m.row_coeffs[r]) {
          lr += w * m.rest[size_t(u)];
          if (m.index[size_t(u)] < 0) fixed += w * x[size_t(u)];
        }
        target.row(long(r)) = m.row_scale[r] * (R[size_t(m.rows[r])] * lr - fixed).transpose();
      }
      const Eigen::MatrixXd lt = m.lap.transpose() * target;  // n x 3
      for (int i = 0; i < n; ++i) rhs.segment<3>(3 * i) += lt.row(i).transpose();
    }
    for (const Edge& e : m.edges) {
      if (m.options.laplacian_detail) break;
      const Vec3d d =
          0.5 * (R[size_t(e.a)] + R[size_t(e.b)]) * (m.rest[size_t(e.a)] - m.rest[size_t(e.b)]);
      const int ia = m.index[size_t(e.a)], ib = m.index[size_t(e.b)];
      if (ia >= 0) rhs.segment<3>(3 * ia) += e.w * (ib >= 0 ? d : Vec3d(d + x[size_t(e.b)]));
      if (ib >= 0) rhs.segment<3>(3 * ib) -= e.w * (ia >= 0 ? d : Vec3d(d - x[size_t(e.a)]));
    }
    const Eigen::MatrixXd B = Eigen::Map<const Eigen::MatrixXd>(rhs.data(), 3, n).transpose();
    // Preconditioned conjugate gradients from the current shape (one or two iterations for
    // isotropic penalties, where the preconditioner is the system in single precision).
    Eigen::MatrixXd X(n, 3);
    {
      for (int i = 0; i < n; ++i) X.row(i) = x[size_t(m.roi[size_t(i)])].transpose();
      auto apply = [&](const Eigen::MatrixXd& P) {
        Eigen::MatrixXd Y = m.shape * P;
        for (int i = 0; i < n; ++i)
          Y.row(i) += (m.blocks[size_t(i)] * P.row(i).transpose()).transpose();
        return Y;
      };
      Eigen::MatrixXd Rr = B - apply(X);
      Eigen::MatrixXd Z = m.solveCoordinates(Rr);
      Eigen::MatrixXd P = Z;
      double rz = (Rr.array() * Z.array()).sum();
      const double stop = m.options.cg_tolerance * B.norm();
      for (int k = 0; k < m.options.cg_max_iterations && Rr.norm() > stop; ++k) {
        const Eigen::MatrixXd KP = apply(P);
        const double alpha = rz / (P.array() * KP.array()).sum();
        X += alpha * P;
        Rr -= alpha * KP;
        Z = m.solveCoordinates(Rr);
        const double rz1 = (Rr.array() * Z.array()).sum();
        P = Z + (rz1 / rz) * P;
        rz = rz1;
        ++m.cg_iterations;
      }
    }
    const Eigen::VectorXd sol =
        Eigen::Map<const Eigen::VectorXd>(Eigen::MatrixXd(X.transpose()).data(), 3 * n);
    if (!sol.allFinite()) return makeError(ErrorCode::kFitFailed, "SoftArapSolver: solve failed");
    for (int i = 0; i < n; ++i) x[size_t(m.roi[size_t(i)])] = sol.segment<3>(3 * i);
  }
  std::vector<Vec3f> out(static_cast<size_t>(nv));
  for (int v = 0; v < nv; ++v) out[size_t(v)] = x[size_t(v)].cast<float>();
  return out;
}

int SoftArapSolver::numFactorizations() const { return impl_->factorizations; }
int SoftArapSolver::numCgIterations() const { return impl_->cg_iterations; }

Expected<std::vector<Vec3f>> deformSoftArap(const Mesh& rest, std::span<const int> roi,
                                            std::span<const SoftConstraint> constraints,
                                            std::span<const Vec3f> start,
                                            const SoftArapOptions& options) {
  auto solver = SoftArapSolver::create(rest, roi, options);
  if (!solver) return solver.error();
  PH_RETURN_IF_ERROR(solver->setConstraints(constraints));
  return solver->solve(start);
}

}  // namespace ph
