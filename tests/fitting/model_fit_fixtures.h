#pragma once
// Shared by the stage-1 tests (model_fit_test, model_fit_camera_test): the template, its fit
// template and the shipped shape model, loaded once; a photo's exact landmarks and rendered
// silhouette; the face error measure; random people.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "core/landmarks.h"
#include "fitting/model_fit.h"
#include "head/shape_model.h"
#include "head/template_head.h"
#include "render/renderer.h"

namespace ph::model_fit_test {

struct Fixture {
  TemplateHead head;
  FitTemplate tmpl;
  ShapeModel model;
};

// nullptr when the template or the model cannot be loaded.
inline const Fixture* fixture() {
  static const Fixture* f = [] {
    auto head = loadTemplateHead();
    auto model = loadShapeModel();
    if (!head || !model) return static_cast<Fixture*>(nullptr);
    auto* x = new Fixture{std::move(*head), {}, std::move(*model)};
    x->tmpl = makeFitTemplate(x->head);
    return x;
  }();
  return f;
}

// The template features `cam` sees of `m`, projected exactly (a profile keeps those not on the
// far side of the midline), and the rendered silhouette, into `fv` (its camera is left alone).
inline void shoot(const Fixture& f, const Mesh& m, const Camera& cam, bool profile, FitView& fv) {
  for (const FeaturePoint& p : f.tmpl.features) {
    const Vec3f x = p.point.position(m);
    if (profile && x.x() < -0.003f) continue;
    fv.landmarks.push_back({p.id, cam.project(x).head<2>(), 1.0f});
  }
  RenderOptions ro;
  ro.shade = false;
  auto r = renderMesh(m, cam, ro);
  if (r) fv.mask = r->mask;
}

// RMS distance (m) between two shapes over the skin within 10 cm of the nose tip, after a
// similarity alignment of `a` onto `b` there: orthographic photos do not show the head's size.
inline double faceRms(const Fixture& f, const std::vector<Vec3f>& a, const std::vector<Vec3f>& b) {
  Mesh m = f.tmpl.mesh;
  m.setPositions(b);
  const Vec3f nose = f.head.findFeature("ibug.30")->point.position(m);
  std::vector<int> verts;
  for (int v : f.tmpl.mesh.partVertices("skin"))
    if ((b[size_t(v)] - nose).norm() < 0.1f) verts.push_back(v);
  Eigen::Matrix3Xf src(3, long(verts.size())), dst(3, long(verts.size()));
  for (size_t i = 0; i < verts.size(); ++i) {
    src.col(long(i)) = a[size_t(verts[i])];
    dst.col(long(i)) = b[size_t(verts[i])];
  }
  const Eigen::Matrix4f T = Eigen::umeyama(src, dst, true);
  const Eigen::Matrix3Xf moved = (T.block<3, 3>(0, 0) * src).colwise() + T.block<3, 1>(0, 3);
  return std::sqrt((moved - dst).squaredNorm() / double(std::max<size_t>(1, verts.size())));
}

// k unit-variance coefficients, reproducible from `seed`.
inline std::vector<float> randomIdentity(int k, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> n(0, 1);
  std::vector<float> w(static_cast<size_t>(k));
  for (float& x : w) x = n(rng);
  return w;
}

// Options for photos whose landmarks are the template anchors projected (shoot): no detector
// convention to undo, so no front anchor offset.
inline ModelFitOptions exactPhotoOptions() {
  ModelFitOptions o;
  o.front_anchor_offset_m.clear();
  return o;
}

}  // namespace ph::model_fit_test
