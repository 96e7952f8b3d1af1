#pragma once
// Synthetic heads for the fitting tests: an exactly left/right-symmetric UV-sphere "head" with
// named feature vertices and a separate rigid "eyeball", plus oracle photo inputs.

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/camera.h"
#include "core/mesh.h"
#include "fitting/fit.h"
#include "render/rasterize.h"

namespace ph::test {

struct SyntheticHead {
  FitTemplate tmpl;
  int head_vertices = 0;  // vertices [0, head_vertices) are the head sphere
};

// rows x cols UV sphere of radius r (poles at +-Y, cols even so x -> -x maps the grid onto itself).
inline void addSphere(std::vector<Vec3f>& pos, std::vector<Vec3i>& tris, int rows, int cols,
                      float r, const Vec3f& center) {
  const int base = int(pos.size());
  pos.push_back(center + Vec3f(0, r, 0));
  for (int i = 1; i < rows; ++i) {
    const float th = std::numbers::pi_v<float> * float(i) / float(rows);
    for (int j = 0; j < cols; ++j) {
      const float ph = 2 * std::numbers::pi_v<float> * float(j) / float(cols);
      pos.push_back(center + r * Vec3f(std::sin(th) * std::cos(ph), std::cos(th),
                                       std::sin(th) * std::sin(ph)));
    }
  }
  pos.push_back(center + Vec3f(0, -r, 0));
  const int south = int(pos.size()) - 1;
  auto ring = [&](int i, int j) { return base + 1 + (i - 1) * cols + ((j % cols) + cols) % cols; };
  for (int j = 0; j < cols; ++j) tris.emplace_back(base, ring(1, j + 1), ring(1, j));
  for (int i = 1; i < rows - 1; ++i)
    for (int j = 0; j < cols; ++j) {
      tris.emplace_back(ring(i, j), ring(i, j + 1), ring(i + 1, j + 1));
      tris.emplace_back(ring(i, j), ring(i + 1, j + 1), ring(i + 1, j));
    }
  for (int j = 0; j < cols; ++j) tris.emplace_back(south, ring(rows - 1, j), ring(rows - 1, j + 1));
}

inline int nearestVertex(const std::vector<Vec3f>& pos, int end, const Vec3f& p) {
  int best = 0;
  for (int v = 1; v < end; ++v)
    if ((pos[size_t(v)] - p).squaredNorm() < (pos[size_t(best)] - p).squaredNorm()) best = v;
  return best;
}

inline SyntheticHead makeSyntheticHead() {
  std::vector<Vec3f> pos;
  std::vector<Vec3i> tris;
  const float r = 0.1f;
  addSphere(pos, tris, 40, 64, r, Vec3f::Zero());
  SyntheticHead h;
  h.head_vertices = int(pos.size());
  const int head_faces = int(tris.size());
  // One eyeball inside the head on the midline (keeps the template symmetric).
  addSphere(pos, tris, 8, 12, 0.012f, Vec3f(0, 0.02f, 0.07f));
  auto mesh = Mesh::create(pos, tris);
  h.tmpl.mesh = std::move(*mesh);
  std::vector<int> parts(tris.size(), 0);
  std::fill(parts.begin() + head_faces, parts.end(), 1);
  h.tmpl.mesh.setFaceParts({"skin", "eye"}, parts);
  for (int v = h.head_vertices; v < int(pos.size()); ++v) h.tmpl.rigid.push_back(v);
  // Symmetry by nearest mirrored vertex (exact on this grid).
  h.tmpl.symmetry.resize(pos.size());
  for (int v = 0; v < int(pos.size()); ++v) {
    const Vec3f m(-pos[size_t(v)].x(), pos[size_t(v)].y(), pos[size_t(v)].z());
    int best = 0;
    for (int u = 1; u < int(pos.size()); ++u)
      if ((pos[size_t(u)] - m).squaredNorm() < (pos[size_t(best)] - m).squaredNorm()) best = u;
    h.tmpl.symmetry[size_t(v)] = best;
  }
  // Feature vertices on the front hemisphere, in mirror pairs and on the midline; ids reuse
  // ibug numbers so the chin (8) and the outer eye corners (36, 45) define the face frame.
  struct Spec {
    int id;
    float x, y;
  };
  const Spec specs[] = {{8, 0, -0.08f},        {36, -0.045f, 0.025f}, {45, 0.045f, 0.025f},
                        {39, -0.018f, 0.025f}, {42, 0.018f, 0.025f},  {30, 0, 0.0f},
                        {48, -0.03f, -0.04f},  {54, 0.03f, -0.04f},   {51, 0, -0.035f},
                        {57, 0, -0.05f},       {19, -0.035f, 0.05f},  {24, 0.035f, 0.05f},
                        {27, 0, 0.04f},        {3, -0.07f, -0.03f},   {13, 0.07f, -0.03f}};
  for (const Spec& s : specs) {
    const float z = std::sqrt(std::max(0.0f, r * r - s.x * s.x - s.y * s.y));
    FeaturePoint f;
    f.id = ibugId(s.id);
    f.point.vertices = Vec3i(nearestVertex(pos, h.head_vertices, Vec3f(s.x, s.y, z)), -1, -1);
    h.tmpl.features.push_back(f);
  }
  return h;
}

// Rasterised silhouette (pixel centres, closed rule) of a mesh.
inline Raster<uint8_t> rasterise(std::span<const Vec3f> pos, std::span<const Vec3i> tris,
                                 const Camera& cam) {
  Raster<uint8_t> mask(cam.width, cam.height, 0);
  std::vector<Vec2f> p(pos.size());
  for (size_t i = 0; i < pos.size(); ++i) p[i] = cam.project(pos[i]).head<2>();
  fillTriangles(p, tris, 255, &mask);
  return mask;
}

// Oracle inputs of a "person" mesh on the template's topology.
inline FitInputs oracleInputs(const SyntheticHead& h, std::span<const Vec3f> person, int size = 256,
                              bool pinhole = false) {
  const float ppu = 0.8f * float(size) / 0.2f;
  FitInputs in;
  if (pinhole) {
    const float f = Camera::focalPixelsFrom35mm(50.0f, size, size);
    const float dist = f / ppu;
    in.front.camera = Camera::orbitPinhole(0, 0, Vec3f::Zero(), dist, f, size, size);
    in.profile.camera = Camera::orbitPinhole(90, 0, Vec3f::Zero(), dist, f, size, size);
  } else {
    in.front.camera = Camera::orbitOrthographic(0, 0, Vec3f::Zero(), ppu, size, size);
    in.profile.camera = Camera::orbitOrthographic(90, 0, Vec3f::Zero(), ppu, size, size);
  }
  for (const FeaturePoint& f : h.tmpl.features) {
    const Vec3f p = person[size_t(f.point.vertices[0])];
    in.front.landmarks.push_back({f.id, in.front.camera.project(p).head<2>(), 1.0f});
    if (p.x() > -1e-4f)
      in.profile.landmarks.push_back({f.id, in.profile.camera.project(p).head<2>(), 1.0f});
  }
  const auto tris = h.tmpl.mesh.triangles();
  in.front.mask = rasterise(person, tris, in.front.camera);
  in.profile.mask = rasterise(person, tris, in.profile.camera);
  return in;
}

// Mean vertex distance over [0, n) after the best similarity alignment of those vertices.
inline float alignedMeanError(std::span<const Vec3f> a, std::span<const Vec3f> b, int n) {
  Eigen::Matrix3Xf A(3, n), B(3, n);
  for (int i = 0; i < n; ++i) A.col(i) = a[size_t(i)], B.col(i) = b[size_t(i)];
  const Eigen::Matrix4f T = Eigen::umeyama(A, B, true);
  double s = 0;
  for (int i = 0; i < n; ++i)
    s += ((T.block<3, 3>(0, 0) * A.col(i) + T.block<3, 1>(0, 3)) - B.col(i)).norm();
  return float(s / n);
}

// Mean distance from the true vertices [0, n) to the fitted surface (faces [0, nf)), after a
// similarity alignment of the fitted mesh on those vertices.
inline float alignedSurfaceError(std::span<const Vec3f> fitted, std::span<const Vec3i> tris, int nf,
                                 std::span<const Vec3f> truth, int n) {
  Eigen::Matrix3Xf A(3, n), B(3, n);
  for (int i = 0; i < n; ++i) A.col(i) = fitted[size_t(i)], B.col(i) = truth[size_t(i)];
  const Eigen::Matrix4f T = Eigen::umeyama(A, B, true);
  std::vector<Vec3f> f(fitted.size());
  for (size_t i = 0; i < fitted.size(); ++i)
    f[i] = T.block<3, 3>(0, 0) * fitted[i] + T.block<3, 1>(0, 3);
  double s = 0;
  for (int i = 0; i < n; ++i) {
    float best = 1e30f;
    for (int t = 0; t < nf; ++t) {
      const Vec3i& tr = tris[size_t(t)];
      best = std::min(best, (closestPointOnTriangle(truth[size_t(i)], f[size_t(tr[0])],
                                                    f[size_t(tr[1])], f[size_t(tr[2])]) -
                             truth[size_t(i)])
                                .squaredNorm());
    }
    s += std::sqrt(best);
  }
  return float(s / n);
}

}  // namespace ph::test
