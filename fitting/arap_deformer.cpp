// The only translation unit that includes CGAL's deformation headers (they compile slowly).
#include "fitting/arap_deformer.h"

#define CGAL_EIGEN3_ENABLED 1
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_deformation.h>

#include <algorithm>
#include <string>

namespace ph {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
using VertexIndex = SurfaceMesh::Vertex_index;
using Deformation = CGAL::Surface_mesh_deformation<SurfaceMesh>;
// Smoothed-rotation ARAP (Levi and Gotsman 2014): neighbouring rotations are pulled together, so
// sparse handles give smoother, less creased deformations.
using SreDeformation =
    CGAL::Surface_mesh_deformation<SurfaceMesh, CGAL::Default, CGAL::Default, CGAL::SRE_ARAP>;

}  // namespace

Status ArapOptions::check() const {
  if (iterations < 1 || iterations > 1000)
    return makeError(ErrorCode::kInvalidArgument, "ArapOptions.iterations must be in 1..1000");
  if (!(tolerance >= 0.0) || tolerance > 1.0)
    return makeError(ErrorCode::kInvalidArgument, "ArapOptions.tolerance must be in [0, 1]");
  if (!(rotation_smoothing >= 0.0) || rotation_smoothing > 1e3)
    return makeError(ErrorCode::kInvalidArgument,
                     "ArapOptions.rotation_smoothing must be in [0, 1000]");
  return Status::success();
}

struct ArapDeformer::Impl {
  ArapOptions options;
  SurfaceMesh mesh;
  std::vector<Point> rest;                   // #V
  std::unique_ptr<Deformation> deformation;  // one of the two is set
  std::unique_ptr<SreDeformation> sre;
  template <class F>
  decltype(auto) with(F&& f) {
    return sre ? f(*sre) : f(*deformation);
  }
  std::vector<int> controls;       // sorted copy of the current control set
  std::vector<int> control_order;  // the caller's order of the current set
  int factorizations = 0;
};

ArapDeformer::ArapDeformer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ArapDeformer::~ArapDeformer() = default;
ArapDeformer::ArapDeformer(ArapDeformer&&) noexcept = default;
ArapDeformer& ArapDeformer::operator=(ArapDeformer&&) noexcept = default;

Expected<ArapDeformer> ArapDeformer::create(const Mesh& rest, std::span<const int> roi,
                                            const ArapOptions& options) {
  PH_RETURN_IF_ERROR(options.check());
  if (rest.numVertices() == 0 || rest.numFaces() == 0)
    return makeError(ErrorCode::kInvalidMesh, "ArapDeformer: empty mesh");
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  const auto positions = rest.positions();
  impl->rest.reserve(positions.size());
  for (const Vec3f& p : positions) {
    impl->rest.emplace_back(p.x(), p.y(), p.z());
    impl->mesh.add_vertex(impl->rest.back());
  }
  for (const Vec3i& t : rest.triangles()) {
    // add_face refuses non-manifold configurations; those faces simply carry no ARAP energy.
    (void)impl->mesh.add_face(VertexIndex(t[0]), VertexIndex(t[1]), VertexIndex(t[2]));
  }
  if (options.rotation_smoothing > 0) {
    impl->sre = std::make_unique<SreDeformation>(impl->mesh);
    impl->sre->set_sre_arap_alpha(options.rotation_smoothing);
  } else {
    impl->deformation = std::make_unique<Deformation>(impl->mesh);
  }
  for (int v : roi)
    if (v < 0 || v >= rest.numVertices())
      return makeError(ErrorCode::kInvalidArgument, "ArapDeformer: ROI vertex out of range");
  impl->with([&](auto& d) {
    if (roi.empty()) {
      for (VertexIndex v : impl->mesh.vertices()) d.insert_roi_vertex(v);
    } else {
      for (int v : roi) d.insert_roi_vertex(VertexIndex(v));
    }
  });
  return ArapDeformer(std::move(impl));
}

Status ArapDeformer::setControls(std::span<const int> controls) {
  Impl& m = *impl_;
  const int nv = int(m.rest.size());
  std::vector<int> sorted(controls.begin(), controls.end());
  for (int v : sorted)
    if (v < 0 || v >= nv)
      return makeError(ErrorCode::kInvalidArgument, "ArapDeformer: control vertex out of range");
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
    return makeError(ErrorCode::kInvalidArgument, "ArapDeformer: repeated control vertex");
  m.control_order.assign(controls.begin(), controls.end());
  if (sorted == m.controls && m.factorizations > 0) return Status::success();
  const bool ok = m.with([&](auto& d) {
    d.clear_control_vertices();
    for (int v : sorted) d.insert_control_vertex(VertexIndex(v));
    return d.preprocess();
  });
  if (!ok)
    return makeError(ErrorCode::kFitFailed,
                     "ARAP factorisation failed (rank-deficient system: too few controls?)");
  m.controls = std::move(sorted);
  ++m.factorizations;
  return Status::success();
}

Expected<std::vector<Vec3f>> ArapDeformer::solve(std::span<const Vec3f> targets) {
  Impl& m = *impl_;
  if (m.factorizations == 0)
    return makeError(ErrorCode::kInvalidArgument, "ArapDeformer::solve before setControls");
  if (targets.size() != m.control_order.size())
    return makeError(ErrorCode::kInvalidArgument,
                     "ArapDeformer::solve: " + std::to_string(targets.size()) + " targets for " +
                         std::to_string(m.control_order.size()) + " controls");
  for (size_t i = 0; i < targets.size(); ++i) {
    const Vec3f& t = targets[i];
    if (!t.allFinite())
      return makeError(ErrorCode::kInvalidArgument, "ArapDeformer: non-finite target");
    m.with([&](auto& d) {
      d.set_target_position(VertexIndex(m.control_order[i]), Point(t.x(), t.y(), t.z()));
    });
  }
  m.with([&](auto& d) { d.deform(unsigned(m.options.iterations), m.options.tolerance); });
  std::vector<Vec3f> out;
  out.reserve(m.rest.size());
  for (VertexIndex v : m.mesh.vertices()) {
    const Point& p = m.mesh.point(v);
    out.emplace_back(float(p.x()), float(p.y()), float(p.z()));
  }
  for (const Vec3f& p : out)
    if (!p.allFinite())
      return makeError(ErrorCode::kFitFailed, "ARAP produced non-finite positions");
  return out;
}

void ArapDeformer::resetToRest() {
  impl_->with([](auto& d) { d.reset(); });
}

int ArapDeformer::numFactorizations() const { return impl_->factorizations; }

Expected<std::vector<Vec3f>> deformArap(const Mesh& rest, std::span<const int> roi,
                                        std::span<const int> controls,
                                        std::span<const Vec3f> targets,
                                        const ArapOptions& options) {
  auto deformer = ArapDeformer::create(rest, roi, options);
  if (!deformer) return deformer.error();
  PH_RETURN_IF_ERROR(deformer->setControls(controls));
  return deformer->solve(targets);
}

}  // namespace ph
