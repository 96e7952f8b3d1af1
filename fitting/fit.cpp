#include "fitting/fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <set>

#include "core/union_find.h"
#include "fitting/silhouette.h"

namespace ph {
namespace {

using fitting_internal::ContourTarget;
using fitting_internal::VertexFaces;

constexpr int kFront = 0;
constexpr int kProfile = 1;
const Mat3f kMirror = Vec3f(-1, 1, 1).asDiagonal();

Mat3f rotX(double a) { return Eigen::AngleAxisf(float(a), Vec3f::UnitX()).toRotationMatrix(); }
Mat3f rotY(double a) { return Eigen::AngleAxisf(float(a), Vec3f::UnitY()).toRotationMatrix(); }
Mat3f rotZ(double a) { return Eigen::AngleAxisf(float(a), Vec3f::UnitZ()).toRotationMatrix(); }
double deg(double rad) { return rad * 180.0 / std::numbers::pi; }

Vec3f evalPoint(const SurfacePoint& sp, std::span<const Vec3f> pos) {
  Vec3f p = Vec3f::Zero();
  for (int k = 0; k < 3; ++k)
    if (sp.vertices[k] >= 0) p += sp.weights[k] * pos[size_t(sp.vertices[k])];
  return p;
}
int dominantVertex(const SurfacePoint& sp) {
  int best = 0;
  for (int k = 1; k < 3; ++k)
    if (sp.vertices[k] >= 0 && sp.weights[k] > sp.weights[best]) best = k;
  return sp.vertices[best];
}

// A 2D measurement of a model point: vertex (+ offset, or mirrored) seen in a view at a pixel.
struct Obs {
  int vertex = -1;
  Vec3f offset = Vec3f::Zero();  // model point = M * X[vertex] + offset, M = I or mirror
  bool mirrored = false;
  int view = kFront;
  Vec2f pixel = Vec2f::Zero();
  float weight = 1.0f;  // multiplies the residual in model units
  int landmark = -1;    // index into the feature matches, or -1 for contours
};

struct FeatureMatch {
  std::string id;
  int feature = -1;  // index into tmpl.features
  int view = kFront;
  Vec2f pixel;
  float confidence = 1.0f;   // the landmark's, times FitOptions::pinned_landmark_weight if pinned
  bool global_only = false;  // FitView::global_only
};

// Pose and global shape parameters; see buildCamera.
struct Params {
  // 0 ax, 1 az (log axis scales, ay = -ax - az), front: 2 roll 3 yaw 4 logscale 5 tx 6 ty,
  // profile: 7 pitch 8 logscale 9 tx 10 ty.
  // Taper (global_taper): 11 12 13 change of the x y z log scales per face height up the face,
  // 14 forward shear of z per face height up the face (forehead slope against chin).
  Eigen::Matrix<double, 15, 1> p = Eigen::Matrix<double, 15, 1>::Zero();
  float y0 = 0, face_h = 1;  // template height and face height the taper is measured from
  // Once the profile is aligned to the front (landmarks both photos show), its scale follows
  // the front camera's (profile logscale = p[4] + tie_log_ratio), so that the silhouette rounds,
  // which refine the front's scale, keep the two photos at one vertical scale. With only three
  // shared points the profile's vertical offset is weakly held by the landmarks and drifts with
  // the silhouettes, so it follows too (profile ty = tie_ty_gain * p[6] + tie_ty_offset); with
  // four or more the joint fit keeps it, and freezing it biased the front yaw on a posed head.
  bool tie_profile = false, tie_ty = false;
  double tie_log_ratio = 0, tie_ty_gain = 1, tie_ty_offset = 0;
  Vec3f axisScale() const {
    return Vec3f(float(std::exp(p[0])), float(std::exp(-p[0] - p[1])), float(std::exp(p[1])));
  }
  // The global shape model applied to a template point.
  Vec3f warp(const Vec3f& x) const {
    const double t = (x.y() - y0) / face_h;
    const Vec3f s(float(std::exp(p[0] + p[11] * t)), float(std::exp(-p[0] - p[1] + p[12] * t)),
                  float(std::exp(p[1] + p[13] * t)));
    Vec3f out = s.cwiseProduct(x);
    out.z() += float(p[14] * t * face_h);
    return out;
  }
};

struct ViewSetup {
  Camera intrinsics;
  Mat3f base = Mat3f::Identity();  // world -> camera for the nominal view
  float depth = 10.0f;             // orthographic camera distance (any positive value)
  bool present = false;
};

Camera buildCamera(const ViewSetup& vs, const Params& P, int view) {
  const auto& p = P.p;
  Camera cam = vs.intrinsics;
  Mat3f head;
  double logscale, tx, ty;
  if (view == kFront) {
    head = rotZ(p[2]) * rotY(p[3]);
    logscale = p[4], tx = p[5], ty = p[6];
  } else {
    head = rotX(p[7]);
    if (P.tie_profile) {
      logscale = p[4] + P.tie_log_ratio, tx = p[9];
      ty = P.tie_ty ? P.tie_ty_gain * p[6] + P.tie_ty_offset : p[10];
    } else {
      logscale = p[8], tx = p[9], ty = p[10];
    }
  }
  cam.rotation = vs.base * head;
  if (cam.projection == Projection::kOrthographic) {
    cam.fx = cam.fy = float(std::exp(logscale));
    cam.cx = float(tx);
    cam.cy = float(ty);
    cam.translation = Vec3f(0, 0, vs.depth);
  } else {
    cam.translation = Vec3f(float(tx), float(ty), float(std::exp(logscale)));
  }
  return cam;
}

// 2x3 Jacobian of the pixel projection at a world point.
Eigen::Matrix<float, 2, 3> projectionJacobian(const Camera& cam, const Vec3f& world) {
  Eigen::Matrix<float, 2, 3> j;
  if (cam.projection == Projection::kOrthographic) {
    j.row(0) = cam.fx * cam.rotation.row(0);
    j.row(1) = cam.fy * cam.rotation.row(1);
  } else {
    const Vec3f c = cam.toCamera(world);
    const float iz = 1.0f / c.z();
    j.row(0) = cam.fx * iz * (cam.rotation.row(0) - c.x() * iz * cam.rotation.row(2));
    j.row(1) = cam.fy * iz * (cam.rotation.row(1) - c.y() * iz * cam.rotation.row(2));
  }
  return j;
}

// Pixels per model unit near the head, for normalising residuals of the two views.
float pixelsPerUnit(const Camera& cam) {
  if (cam.projection == Projection::kOrthographic) return cam.fx;
  return cam.fx / std::max(1e-6f, cam.translation.z());
}

// Model point of an observation under the global model (template scaled per axis).
Vec3f globalPoint(const Obs& o, std::span<const Vec3f> tmpl_pos, const Params& P) {
  const Vec3f x = P.warp(tmpl_pos[size_t(o.vertex)] + o.offset);
  return o.mirrored ? Vec3f(kMirror * x) : x;
}

struct GlobalProblem {
  std::span<const Vec3f> tmpl_pos;
  const ViewSetup* views = nullptr;  // [2]
  std::vector<Obs> obs;
  bool anisotropic = true;
  float max_log_scale = 0.35f;
  bool taper = false;
  double taper_prior = 0;

  Eigen::VectorXd residuals(const Params& P) const {
    Eigen::VectorXd r(2 * obs.size());
    const Camera cams[2] = {buildCamera(views[0], P, kFront), buildCamera(views[1], P, kProfile)};
    for (size_t i = 0; i < obs.size(); ++i) {
      const Obs& o = obs[i];
      const Vec2f d = cams[o.view].project(globalPoint(o, tmpl_pos, P)).head<2>() - o.pixel;
      r[2 * i] = o.weight * d.x();
      r[2 * i + 1] = o.weight * d.y();
    }
    if (taper) {
      // Weak prior towards no taper, in units of the landmark residuals (model units).
      r.conservativeResize(r.size() + 4);
      for (int k = 0; k < 4; ++k) r[r.size() - 4 + k] = taper_prior * P.p[11 + k];
    }
    return r;
  }

  // Levenberg-Marquardt with a central-difference Jacobian (11 parameters).
  void solve(Params& P, int max_iterations, bool profile_pose_fixed = false) const {
    std::vector<int> free;
    if (anisotropic) free = {0, 1};
    if (anisotropic && taper) free.insert(free.end(), {11, 12, 13, 14});
    const bool has_front = views[0].present, has_profile = views[1].present;
    if (has_front) free.insert(free.end(), {2, 3, 4, 5, 6});
    if (has_profile) {
      if (profile_pose_fixed && P.tie_profile && P.tie_ty)
        free.insert(free.end(), {9});
      else if (profile_pose_fixed)
        free.insert(free.end(), {9, 10});
      else
        free.insert(free.end(), {7, 8, 9, 10});
    }
    Eigen::VectorXd r = residuals(P);
    double cost = r.squaredNorm();
    double lambda = 1e-3;
    const int n = int(free.size());
    for (int it = 0; it < max_iterations; ++it) {
      Eigen::MatrixXd J(r.size(), n);
      for (int c = 0; c < n; ++c) {
        const int k = free[size_t(c)];
        const double h = 1e-5 * std::max(1.0, std::abs(P.p[k]));
        Params a = P, b = P;
        a.p[k] += h;
        b.p[k] -= h;
        J.col(c) = (residuals(a) - residuals(b)) / (2 * h);
      }
      const Eigen::MatrixXd A = J.transpose() * J;
      const Eigen::VectorXd g = J.transpose() * r;
      bool improved = false;
      for (int tries = 0; tries < 10 && !improved; ++tries) {
        Eigen::MatrixXd Ad = A;
        for (int c = 0; c < n; ++c) Ad(c, c) += lambda * A(c, c) + 1e-12;
        const Eigen::VectorXd delta = Ad.ldlt().solve(-g);
        Params q = P;
        for (int c = 0; c < n; ++c) q.p[free[size_t(c)]] += delta[c];
        q.p[0] = std::clamp(q.p[0], double(-max_log_scale), double(max_log_scale));
        q.p[1] = std::clamp(q.p[1], double(-max_log_scale), double(max_log_scale));
        const Eigen::VectorXd rq = residuals(q);
        const double cq = rq.squaredNorm();
        if (cq < cost) {
          improved = true;
          const double rel = (cost - cq) / std::max(cost, 1e-30);
          P = q;
          r = rq;
          cost = cq;
          lambda = std::max(1e-9, lambda / 3);
          if (rel < 1e-10) return;
        } else {
          lambda *= 4;
        }
      }
      if (!improved) return;
    }
  }
};

// Brings the profile photo to the front photo's scale and vertical frame: pitch, scale and offset
// of the profile camera such that the landmarks both photos show sit at the heights (and
// left/right places) the front photo gives them, with each landmark's depth free. Independent of
// the template's shape, unlike a fit of the template's landmarks to the profile.
void alignProfileToFront(const std::vector<Vec3f>& front_points,
                         const std::vector<Vec2f>& profile_pixels, const ViewSetup& profile_view,
                         Params& P) {
  const size_t n = front_points.size();
  if (n < 3) return;
  auto residuals = [&](const Params& q) {
    const Camera cam = buildCamera(profile_view, q, kProfile);
    Eigen::VectorXd r(2 * n);
    for (size_t i = 0; i < n; ++i) {
      // Depth that best explains the profile pixel (one Gauss-Newton step; exact for orthographic).
      const Vec3f x0 = front_points[i];
      const Vec2f j = projectionJacobian(cam, x0).col(2);
      const Vec2f d0 = profile_pixels[i] - cam.project(x0).head<2>();
      const float dz = j.squaredNorm() > 0 ? j.dot(d0) / j.squaredNorm() : 0.0f;
      const Vec2f d = cam.project(x0 + Vec3f(0, 0, dz)).head<2>() - profile_pixels[i];
      r[long(2 * i)] = d.x();
      r[long(2 * i + 1)] = d.y();
    }
    return r;
  };
  // Three shared points (e.g. top of head, nose tip, menton) fix scale and offset; the pitch
  // needs a fourth, and without one the head is taken as level (the template's shape would
  // bias a pitch fitted to it, see FitOptions::fix_profile_pose).
  const int np = n >= 4 ? 4 : 3;
  if (np == 3) P.p[7] = 0;
  const int all_idx[4] = {7, 8, 9, 10};
  const int* idx = np == 4 ? all_idx : all_idx + 1;
  Eigen::VectorXd r = residuals(P);
  double cost = r.squaredNorm(), lambda = 1e-3;
  for (int it = 0; it < 50; ++it) {
    Eigen::MatrixXd J(r.size(), np);
    for (int c = 0; c < np; ++c) {
      const double h = 1e-5 * std::max(1.0, std::abs(P.p[idx[c]]));
      Params a = P, b = P;
      a.p[idx[c]] += h;
      b.p[idx[c]] -= h;
      J.col(c) = (residuals(a) - residuals(b)) / (2 * h);
    }
    const Eigen::MatrixXd A = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Eigen::MatrixXd Ad = A;
      for (int c = 0; c < np; ++c) Ad(c, c) += lambda * A(c, c) + 1e-12;
      const Eigen::VectorXd delta = Ad.ldlt().solve(-g);
      Params q = P;
      for (int c = 0; c < np; ++c) q.p[idx[c]] += delta[c];
      const Eigen::VectorXd rq = residuals(q);
      if (rq.squaredNorm() < cost) {
        improved = true;
        const double rel = (cost - rq.squaredNorm()) / std::max(cost, 1e-30);
        P = q, r = rq, cost = rq.squaredNorm();
        lambda = std::max(1e-9, lambda / 3);
        if (rel < 1e-12) return;
      } else {
        lambda *= 4;
      }
    }
    if (!improved) return;
  }
}

// Similarity (Umeyama) taking src to dst: dst ~ s R src + t.
void similarity(const std::vector<Vec3f>& src, const std::vector<Vec3f>& dst, float* s, Mat3f* R,
                Vec3f* t) {
  const int n = int(src.size());
  Eigen::Matrix3Xf a(3, n), b(3, n);
  for (int i = 0; i < n; ++i) a.col(i) = src[size_t(i)], b.col(i) = dst[size_t(i)];
  const Eigen::Matrix4f T = Eigen::umeyama(a, b, true);
  *R = T.block<3, 3>(0, 0);
  *s = std::cbrt(R->determinant());
  *R /= *s;
  *t = T.block<3, 1>(0, 3);
}

// Rigid groups (connected pieces of the rigid vertex set) and the surrounding vertices they
// follow by a similarity.
struct RigidGroup {
  std::vector<int> vertices;
  std::vector<int> anchors;
};

std::vector<RigidGroup> buildRigidGroups(const std::vector<char>& rigid, std::span<const Vec3f> pos,
                                         std::span<const Vec3i> tris) {
  const int nv = int(pos.size());
  // Connected pieces: triangles whose corners are all rigid join their corners.
  UnionFind sets(nv);
  for (const Vec3i& t : tris) {
    if (!rigid[size_t(t[0])] || !rigid[size_t(t[1])] || !rigid[size_t(t[2])]) continue;
    for (int k = 1; k < 3; ++k) sets.join(t[0], t[k]);
  }
  std::map<int, int> root_to_group;
  std::vector<RigidGroup> groups;
  for (int v = 0; v < nv; ++v) {
    if (!rigid[size_t(v)]) continue;
    const int r = sets.find(v);
    auto [it, inserted] = root_to_group.emplace(r, int(groups.size()));
    if (inserted) groups.emplace_back();
    groups[size_t(it->second)].vertices.push_back(v);
  }
  // Anchors: the 40 nearest non-rigid vertices to the group's centroid (ties by index).
  constexpr int kAnchors = 40;
  for (RigidGroup& g : groups) {
    Vec3f c = Vec3f::Zero();
    for (int v : g.vertices) c += pos[size_t(v)];
    c /= float(g.vertices.size());
    std::vector<std::pair<float, int>> d;
    for (int v = 0; v < nv; ++v)
      if (!rigid[size_t(v)]) d.emplace_back((pos[size_t(v)] - c).squaredNorm(), v);
    const size_t k = std::min<size_t>(kAnchors, d.size());
    std::partial_sort(d.begin(), d.begin() + long(k), d.end());
    for (size_t i = 0; i < k; ++i) g.anchors.push_back(d[i].second);
  }
  return groups;
}

// Moves every rigid group by the similarity that takes its anchors from rest to current.
void placeRigid(const std::vector<RigidGroup>& groups, std::span<const Vec3f> rest,
                std::vector<Vec3f>& current) {
  for (const RigidGroup& g : groups) {
    if (g.anchors.size() < 4) continue;
    std::vector<Vec3f> a, b;
    for (int v : g.anchors) a.push_back(rest[size_t(v)]), b.push_back(current[size_t(v)]);
    float s;
    Mat3f R;
    Vec3f t;
    similarity(a, b, &s, &R, &t);
    for (int v : g.vertices) current[size_t(v)] = s * (R * rest[size_t(v)]) + t;
  }
}

// The chin and eye-line heights of the template, for the contour regions.
struct FaceFrame {
  bool valid = false;
  int chin = -1;           // feature index
  int eyes[2] = {-1, -1};  // feature indices
  float chinY(std::span<const FeaturePoint> f, std::span<const Vec3f> pos) const {
    return evalPoint(f[size_t(chin)].point, pos).y();
  }
  float eyeY(std::span<const FeaturePoint> f, std::span<const Vec3f> pos) const {
    return 0.5f * (evalPoint(f[size_t(eyes[0])].point, pos).y() +
                   evalPoint(f[size_t(eyes[1])].point, pos).y());
  }
};

int findFeatureIndex(const FitTemplate& t, std::string_view id) {
  for (size_t i = 0; i < t.features.size(); ++i)
    if (t.features[i].id == id) return int(i);
  return -1;
}

FaceFrame makeFaceFrame(const FitTemplate& t) {
  FaceFrame f;
  f.chin = findFeatureIndex(t, "ibug.8");
  if (f.chin < 0) f.chin = findFeatureIndex(t, "fdp.2.1");
  f.eyes[0] = findFeatureIndex(t, "ibug.36");
  f.eyes[1] = findFeatureIndex(t, "ibug.45");
  if (f.eyes[0] < 0 || f.eyes[1] < 0) {
    f.eyes[0] = findFeatureIndex(t, "fdp.3.7");
    f.eyes[1] = findFeatureIndex(t, "fdp.3.12");
  }
  f.valid = f.chin >= 0 && f.eyes[0] >= 0 && f.eyes[1] >= 0;
  return f;
}

struct Context {
  const FitTemplate& tmpl;
  const FitOptions& opt;
  std::span<const Vec3f> tmpl_pos;
  std::span<const Vec3i> tris;
  VertexFaces adjacency;
  ContourTarget contour[2];
  ViewSetup views[2];
  FaceFrame frame;
  std::vector<char> contour_ok;  // #V: may take a silhouette constraint at all
  std::vector<FeatureMatch> matches;
};

// Silhouette correspondences of the mesh at `pos` seen by `cam` in view `view`.
std::vector<Obs> contourObservations(const Context& ctx, std::span<const Vec3f> pos,
                                     const Camera& cam, int view, float weight) {
  std::vector<Obs> out;
  if (ctx.contour[view].empty()) return out;
  std::vector<char> eligible = ctx.contour_ok;
  float face_h = 0;
  if (ctx.frame.valid) {
    const float cy = ctx.frame.chinY(ctx.tmpl.features, pos),
                ey = ctx.frame.eyeY(ctx.tmpl.features, pos);
    face_h = ey - cy;
    const float min_y = view == kFront ? cy + ctx.opt.front_contour_min_height * face_h
                                       : cy - ctx.opt.profile_contour_below_chin * face_h;
    const float max_y = view == kFront ? cy + ctx.opt.front_contour_max_height * face_h
                                       : std::numeric_limits<float>::max();
    for (size_t v = 0; v < pos.size(); ++v)
      if (pos[v].y() < min_y || pos[v].y() > max_y) eligible[v] = 0;
  } else {
    const Eigen::AlignedBox3f box = [&] {
      Eigen::AlignedBox3f b;
      for (const Vec3f& p : pos) b.extend(p);
      return b;
    }();
    face_h = 0.4f * box.sizes().y();
  }
  const std::vector<int> verts = fitting_internal::outerContourVertices(
      pos, ctx.tris, ctx.adjacency, cam, eligible, ctx.opt.max_raster_size);
  const float max_px = ctx.opt.contour_max_distance * face_h * pixelsPerUnit(cam);
  const float max_cos = ctx.opt.contour_normal_max_cos;
  const std::vector<Vec3f> vn =
      max_cos < 1 ? vertexNormals(pos, ctx.tris, Vec3f::Zero()) : std::vector<Vec3f>{};
  const Vec3f view_dir = cam.viewDirection();
  for (size_t i = 0; i < verts.size(); i += size_t(ctx.opt.contour_stride)) {
    const int v = verts[i];
    const Vec2f p = cam.project(pos[size_t(v)]).head<2>();
    const Vec2f* q = ctx.contour[view].nearestTo(p);
    if (q == nullptr || (*q - p).norm() > max_px) continue;
    if (!vn.empty()) {
      // A true occluding-contour vertex has its normal across the view ray, and the photo's
      // outline lies along that normal's image direction.
      const Vec3f& n = vn[size_t(v)];
      const Vec3f d = cam.projection == Projection::kOrthographic
                          ? view_dir
                          : Vec3f((pos[size_t(v)] - cam.position()).normalized());
      if (std::abs(n.dot(d)) > max_cos) continue;
      const Vec2f n2 = cam.project(pos[size_t(v)] + 0.01f * face_h * n).head<2>() - p;
      const Vec2f r = *q - p;
      if (r.norm() > 1.0f && n2.norm() > 0 && std::abs(r.normalized().dot(n2.normalized())) < 0.7f)
        continue;
    }
    Obs o;
    o.vertex = v;
    o.view = view;
    o.pixel = *q;
    o.weight = weight;
    out.push_back(o);
  }
  return out;
}

// Landmark observations with offsets taken on the mesh at `pos`.
std::vector<Obs> landmarkObservations(const Context& ctx, std::span<const Vec3f> pos,
                                      const Camera* cams) {
  std::vector<Obs> out;
  for (size_t i = 0; i < ctx.matches.size(); ++i) {
    const FeatureMatch& m = ctx.matches[i];
    const SurfacePoint& sp = ctx.tmpl.features[size_t(m.feature)].point;
    Obs o;
    o.vertex = dominantVertex(sp);
    o.offset = evalPoint(sp, pos) - pos[size_t(o.vertex)];
    o.view = m.view;
    o.pixel = m.pixel;
    o.weight = m.confidence / pixelsPerUnit(cams[m.view]);
    o.landmark = int(i);
    out.push_back(o);
  }
  return out;
}

// Removes the landmarks FitOptions::nonrigid_only_features names (global fit only).
void dropGlobalExcluded(const Context& ctx, const FitOptions& options, std::vector<Obs>* obs) {
  const auto& skip = options.nonrigid_only_features;
  if (skip.empty()) return;
  std::erase_if(*obs, [&](const Obs& o) {
    return o.landmark >= 0 &&
           std::find(skip.begin(), skip.end(), ctx.matches[size_t(o.landmark)].id) != skip.end();
  });
}

}  // namespace

FitTemplate makeFitTemplate(const TemplateHead& head) {
  FitTemplate t;
  t.mesh = head.mesh;
  t.features = head.ibug;
  t.features.insert(t.features.end(), head.fdp.begin(), head.fdp.end());
  t.symmetry = head.symmetry;
  for (const char* part : {"eye_l", "eye_r", "teeth_upper", "teeth_lower", "tongue"}) {
    const std::vector<int> v = head.mesh.partVertices(part);
    t.rigid.insert(t.rigid.end(), v.begin(), v.end());
  }
  for (const char* region : {"neck", "mouth_cavity"}) {
    auto it = head.regions.find(region);
    if (it != head.regions.end())
      t.no_contour.insert(t.no_contour.end(), it->second.begin(), it->second.end());
  }
  for (int i = 0; i <= 16; ++i) t.outline_features.push_back(ibugId(i));
  t.outer_faces = head.mesh.partFaces("skin");
  std::vector<char> on_skin(size_t(head.mesh.numVertices()), 0);
  for (int f : t.outer_faces)
    for (int k = 0; k < 3; ++k) on_skin[size_t(head.mesh.triangles()[size_t(f)][k])] = 1;
  for (int v : head.mesh.partVertices("mouth_cavity"))
    if (!on_skin[size_t(v)]) t.inner.push_back(v);
  t.inner_rest_depth =
      depthsBehindSurface(head.mesh.triangles(), t.inner, t.outer_faces, head.mesh.positions());
  return t;
}

Status FitOptions::check() const {
  auto bad = [](const std::string& what) {
    return makeError(ErrorCode::kInvalidArgument, "FitOptions." + what);
  };
  if (!(max_log_scale >= 0 && max_log_scale <= 1)) return bad("max_log_scale must be in [0, 1]");
  if (!(global_taper_prior >= 0 && std::isfinite(global_taper_prior)))
    return bad("global_taper_prior must be >= 0");
  if (!(inner_parts.margin >= 0 && inner_parts.margin < 0.05f))
    return bad("inner_parts.margin must be in [0, 0.05)");
  if (inner_parts.falloff_rings < 0 || inner_parts.falloff_rings > 20)
    return bad("inner_parts.falloff_rings must be in [0, 20]");
  if (!(profile_alignment_min_confidence >= 0 && profile_alignment_min_confidence <= 1))
    return bad("profile_alignment_min_confidence must be in [0, 1]");
  if (global_contour_rounds < 0 || global_contour_rounds > 10)
    return bad("global_contour_rounds must be in 0..10");
  if (!(global_contour_weight >= 0 && std::isfinite(global_contour_weight)))
    return bad("global_contour_weight must be >= 0");
  if (icp_rounds < 0 || icp_rounds > 20) return bad("icp_rounds must be in 0..20");
  PH_RETURN_IF_ERROR(arap.check());
  if (soft_rounds < 0 || soft_rounds > 20) return bad("soft_rounds must be in 0..20");
  if (!(soft_weight > 0 && std::isfinite(soft_weight))) return bad("soft_weight must be > 0");
  if (!(soft_contour_weight > 0 && std::isfinite(soft_contour_weight)))
    return bad("soft_contour_weight must be > 0");
  if (!(soft_region_radius >= 0 && std::isfinite(soft_region_radius)))
    return bad("soft_region_radius must be >= 0");
  if (!(soft_patch_weight >= 0 && std::isfinite(soft_patch_weight)))
    return bad("soft_patch_weight must be >= 0");
  PH_RETURN_IF_ERROR(soft.check());
  if (!(contour_max_distance > 0 && contour_max_distance <= 10))
    return bad("contour_max_distance must be in (0, 10]");
  if (contour_stride < 1) return bad("contour_stride must be >= 1");
  if (!(contour_normal_max_cos > 0 && contour_normal_max_cos <= 1))
    return bad("contour_normal_max_cos must be in (0, 1]");
  if (!(contour_step > 0 && contour_step <= 1)) return bad("contour_step must be in (0, 1]");
  if (!(feature_patch_radius >= 0 && feature_patch_radius <= 1))
    return bad("feature_patch_radius must be in [0, 1]");
  if (!(pinned_landmark_weight >= 1 && std::isfinite(pinned_landmark_weight)))
    return bad("pinned_landmark_weight must be >= 1");
  if (!(landmark_slide_weight >= 0 && std::isfinite(landmark_slide_weight)))
    return bad("landmark_slide_weight must be >= 0");
  if (!(landmark_slide_min_cos >= 0 && landmark_slide_min_cos <= 1))
    return bad("landmark_slide_min_cos must be in [0, 1]");
  if (!(symmetry_weight >= 0 && symmetry_weight <= 1))
    return bad("symmetry_weight must be in [0, 1]");
  if (!(front_contour_min_height >= -1 && front_contour_min_height <= 1))
    return bad("front_contour_min_height must be in [-1, 1]");
  if (!(front_contour_max_height > front_contour_min_height))
    return bad("front_contour_max_height must exceed front_contour_min_height");
  if (!(profile_contour_below_chin >= 0 && profile_contour_below_chin <= 1))
    return bad("profile_contour_below_chin must be in [0, 1]");
  if (max_raster_size < 64 || max_raster_size > 4096)
    return bad("max_raster_size must be in 64..4096");
  return Status::success();
}

Expected<FitResult> fitHead(const FitTemplate& tmpl, const FitInputs& inputs,
                            const FitOptions& options) {
  PH_RETURN_IF_ERROR(options.check());
  const int nv = tmpl.mesh.numVertices();
  if (nv == 0 || tmpl.mesh.numFaces() == 0)
    return makeError(ErrorCode::kInvalidMesh, "fitHead: empty template");
  if (!tmpl.symmetry.empty() && int(tmpl.symmetry.size()) != nv)
    return makeError(ErrorCode::kInvalidArgument, "fitHead: symmetry map size differs from #V");
  for (const FeaturePoint& f : tmpl.features)
    for (int k = 0; k < 3; ++k)
      if (f.point.vertices[k] >= nv)
        return makeError(ErrorCode::kInvalidArgument, "fitHead: feature " + f.id + " out of range");
  const FitView* fv[2] = {&inputs.front, &inputs.profile};
  for (int v = 0; v < 2; ++v) {
    const Raster<uint8_t>& m = fv[v]->mask;
    if (!m.empty() && (m.width != fv[v]->camera.width || m.height != fv[v]->camera.height))
      return makeError(ErrorCode::kInvalidArgument,
                       "fitHead: mask size differs from the camera's image size");
  }

  Context ctx{tmpl, options, tmpl.mesh.positions(), tmpl.mesh.triangles(), {}, {}, {}, {}, {}, {}};
  ctx.adjacency = fitting_internal::buildVertexFaces(nv, ctx.tris);
  ctx.frame = makeFaceFrame(tmpl);
  std::vector<char> rigid(static_cast<size_t>(nv), 0);
  for (int v : tmpl.rigid)
    if (v >= 0 && v < nv) rigid[size_t(v)] = 1;
  ctx.contour_ok.assign(size_t(nv), 1);
  for (int v = 0; v < nv; ++v) ctx.contour_ok[size_t(v)] = !rigid[size_t(v)];
  for (int v : tmpl.no_contour)
    if (v >= 0 && v < nv) ctx.contour_ok[size_t(v)] = 0;
  for (const int b : tmpl.mesh.boundaryVertices()) ctx.contour_ok[size_t(b)] = 0;

  // Landmark matches.
  std::set<std::string> outline(tmpl.outline_features.begin(), tmpl.outline_features.end());
  for (int view = 0; view < 2; ++view) {
    for (const Landmark2D& l : fv[view]->landmarks) {
      const int fi = findFeatureIndex(tmpl, l.id);
      if (fi < 0 || !(l.confidence > 0) || !l.position.allFinite()) continue;
      if (outline.count(l.id) && (view == kProfile || !options.use_outline_features)) continue;
      const auto& pinned = fv[view]->pinned;
      const float weight = std::find(pinned.begin(), pinned.end(), l.id) != pinned.end()
                               ? options.pinned_landmark_weight
                               : 1.0f;
      const auto& global_only = fv[view]->global_only;
      ctx.matches.push_back(
          {l.id, fi, view, l.position, weight * std::min(1.0f, l.confidence),
           std::find(global_only.begin(), global_only.end(), l.id) != global_only.end()});
    }
  }
  int count[2] = {0, 0};
  for (const FeatureMatch& m : ctx.matches) ++count[m.view];
  if (count[kFront] < 4)
    return makeError(ErrorCode::kInvalidArgument,
                     "fitHead: fewer than 4 front landmarks match template features");
  const bool has_profile = count[kProfile] >= 3;
  if (!has_profile) {
    std::erase_if(ctx.matches, [](const FeatureMatch& m) { return m.view == kProfile; });
  }
  for (int view = 0; view < 2; ++view) {
    if (view == kProfile && !has_profile) continue;
    ctx.contour[view] = fitting_internal::buildContourTarget(fv[view]->mask);
  }

  // Nominal views and the initial pose from a 2D similarity of the template's features.
  const Eigen::AlignedBox3f box = tmpl.mesh.bounds();
  const float depth = 10.0f * std::max(1e-6f, box.sizes().maxCoeff()) + 1.0f;
  ctx.views[kFront] = {fv[0]->camera, Mat3f::Identity(), depth, true};
  ctx.views[kFront].base = Camera::orbitOrthographic(0, 0, Vec3f::Zero(), 1, 2, 2).rotation;
  ctx.views[kProfile] = {fv[1]->camera, Mat3f::Identity(), depth, has_profile};
  if (has_profile) {
    // The nose points to the image left when the camera looks at the person's left side (+X).
    float nose_u = 0, mean_u = 0;
    int n = 0;
    bool have_nose = false;
    for (const FeatureMatch& m : ctx.matches) {
      if (m.view != kProfile) continue;
      mean_u += m.pixel.x(), ++n;
      if (m.id == "ibug.30" || m.id == "fdp.9.3") nose_u = m.pixel.x(), have_nose = true;
    }
    mean_u /= float(std::max(1, n));
    const float yaw = (!have_nose || nose_u < mean_u) ? 90.0f : -90.0f;
    ctx.views[kProfile].base = Camera::orbitOrthographic(yaw, 0, Vec3f::Zero(), 1, 2, 2).rotation;
  }
  Params P;
  if (ctx.frame.valid) {
    const float cy = ctx.frame.chinY(tmpl.features, ctx.tmpl_pos),
                ey = ctx.frame.eyeY(tmpl.features, ctx.tmpl_pos);
    P.y0 = 0.5f * (cy + ey);
    P.face_h = std::max(1e-6f, ey - cy);
  } else {
    P.y0 = box.center().y();
    P.face_h = std::max(1e-6f, 0.4f * box.sizes().y());
  }
  for (int view = 0; view < 2; ++view) {
    if (!ctx.views[view].present) continue;
    Vec2f mq = Vec2f::Zero(), mu = Vec2f::Zero();
    std::vector<std::pair<Vec2f, Vec2f>> pairs;
    for (const FeatureMatch& m : ctx.matches) {
      if (m.view != view) continue;
      const Vec3f x =
          ctx.views[view].base * evalPoint(tmpl.features[size_t(m.feature)].point, ctx.tmpl_pos);
      pairs.emplace_back(x.head<2>(), m.pixel);
      mq += x.head<2>(), mu += m.pixel;
    }
    mq /= float(pairs.size()), mu /= float(pairs.size());
    double sq = 0, su = 0;
    for (auto& [q, u] : pairs) sq += (q - mq).squaredNorm(), su += (u - mu).squaredNorm();
    const double s = std::sqrt(su / std::max(sq, 1e-30));
    const int o = view == kFront ? 4 : 8;
    const Camera& in = ctx.views[view].intrinsics;
    if (in.projection == Projection::kOrthographic) {
      P.p[o] = std::log(s);
      P.p[o + 1] = mu.x() - s * mq.x();
      P.p[o + 2] = mu.y() - s * mq.y();
    } else {
      const double D = in.fx / s;
      P.p[o] = std::log(D);
      P.p[o + 1] = (mu.x() - in.cx) * D / in.fx - mq.x();
      P.p[o + 2] = (mu.y() - in.cy) * D / in.fy - mq.y();
    }
  }

  // Stage 1: global fit on landmarks, then with silhouettes.
  GlobalProblem gp;
  gp.tmpl_pos = ctx.tmpl_pos;
  gp.views = ctx.views;
  gp.anisotropic = options.anisotropic;
  gp.max_log_scale = options.max_log_scale;
  gp.taper = options.global_taper && ctx.frame.valid;
  {
    int n_land = 0;
    for (const FeatureMatch& m : ctx.matches) n_land += m.view == kFront || m.view == kProfile;
    gp.taper_prior = options.global_taper_prior * std::sqrt(double(n_land));
  }
  auto cameras = [&](const Params& p) {
    return std::array<Camera, 2>{buildCamera(ctx.views[0], p, kFront),
                                 buildCamera(ctx.views[1], p, kProfile)};
  };
  auto scaled = [&](const Params& p) {
    std::vector<Vec3f> x(static_cast<size_t>(nv));
    for (int v = 0; v < nv; ++v) x[size_t(v)] = p.warp(ctx.tmpl_pos[size_t(v)]);
    return x;
  };
  {
    auto cams = cameras(P);
    gp.obs = landmarkObservations(ctx, ctx.tmpl_pos, cams.data());
    dropGlobalExcluded(ctx, options, &gp.obs);
    // Offsets are scaled with the template inside globalPoint.
    gp.solve(P, 50);
    bool profile_fixed = false;
    if (has_profile) {
      // Landmarks in both photos: their front-photo places (depth from the model) against their
      // profile pixels give the profile's pitch and scale; then the joint fit keeps them.
      cams = cameras(P);
      std::vector<Vec3f> front_points;
      std::vector<Vec2f> profile_pixels;
      for (const FeatureMatch& m : ctx.matches) {
        if (m.view != kProfile || m.confidence < options.profile_alignment_min_confidence) continue;
        const FeatureMatch* f = nullptr;
        for (const FeatureMatch& o : ctx.matches)
          if (o.view == kFront && o.feature == m.feature) f = &o;
        if (f == nullptr) continue;
        const Vec3f x = P.warp(evalPoint(tmpl.features[size_t(m.feature)].point, ctx.tmpl_pos));
        // Move x within the front image plane onto its front pixel (minimum-norm correction).
        const Eigen::Matrix<float, 2, 3> J = projectionJacobian(cams[0], x);
        const Vec2f d = f->pixel - cams[0].project(x).head<2>();
        const Vec3f dx = J.transpose() * (J * J.transpose()).inverse() * d;
        front_points.push_back(x + dx);
        profile_pixels.push_back(m.pixel);
      }
      if (front_points.size() >= 3) {
        alignProfileToFront(front_points, profile_pixels, ctx.views[kProfile], P);
        profile_fixed = options.fix_profile_pose;
        // Only like with like: an orthographic scale and a pinhole distance do not scale alike.
        if (profile_fixed &&
            ctx.views[kFront].intrinsics.projection == ctx.views[kProfile].intrinsics.projection) {
          P.tie_profile = true;
          P.tie_log_ratio = P.p[8] - P.p[4];
          // Orthographic offsets are pixels and scale with the camera; pinhole ones stay free.
          P.tie_ty = front_points.size() < 4 &&
                     ctx.views[kFront].intrinsics.projection == Projection::kOrthographic;
          P.tie_ty_gain = std::exp(P.tie_log_ratio);
          P.tie_ty_offset = P.p[10] - P.tie_ty_gain * P.p[6];
        }
        gp.solve(P, 50, profile_fixed);
      }
    }
    for (int round = 0; round < options.global_contour_rounds; ++round) {
      cams = cameras(P);
      const std::vector<Vec3f> x = scaled(P);
      std::vector<Obs> obs = landmarkObservations(ctx, ctx.tmpl_pos, cams.data());
      dropGlobalExcluded(ctx, options, &obs);
      const size_t n_land = obs.size();
      std::vector<Obs> contour;
      for (int view = 0; view < 2; ++view) {
        if (!ctx.views[view].present) continue;
        std::vector<Obs> c = contourObservations(ctx, x, cams[size_t(view)], view, 1.0f);
        contour.insert(contour.end(), c.begin(), c.end());
      }
      if (contour.empty()) break;
      const float w =
          options.global_contour_weight * std::sqrt(float(n_land) / float(contour.size()));
      for (Obs& o : contour) {
        o.weight = w / pixelsPerUnit(cams[size_t(o.view)]);
        obs.push_back(o);
      }
      gp.obs = std::move(obs);
      gp.solve(P, 30, profile_fixed);
    }
  }

  FitResult result;
  result.has_profile = has_profile;
  result.axis_scale = P.axisScale();
  result.front_roll_deg = float(deg(P.p[2]));
  result.front_yaw_deg = float(deg(P.p[3]));
  result.profile_pitch_deg = float(deg(P.p[7]));
  const auto cams = cameras(P);
  result.front_camera = cams[0];
  result.profile_camera = cams[1];

  std::vector<Vec3f> global = scaled(P);
  const std::vector<RigidGroup> groups = buildRigidGroups(rigid, ctx.tmpl_pos, ctx.tris);
  placeRigid(groups, ctx.tmpl_pos, global);
  result.global_mesh = tmpl.mesh;
  result.global_mesh.setPositions(global);

  // Stage 2: ARAP non-rigid ICP from the globally fitted shape.
  std::vector<Vec3f> x = global;
  std::vector<Obs> last_contour;
  if (options.icp_rounds + options.soft_rounds > 0) {
    // Parts of the deformable set without any feature handle cannot be solved; they follow rigidly
    // like the rigid parts. Components via union-find over non-rigid triangles.
    UnionFind sets(nv);
    for (const Vec3i& t : ctx.tris) {
      if (rigid[size_t(t[0])] || rigid[size_t(t[1])] || rigid[size_t(t[2])]) continue;
      for (int k = 1; k < 3; ++k) sets.join(t[0], t[k]);
    }
    std::set<int> handled;
    for (const FeatureMatch& m : ctx.matches)
      handled.insert(sets.find(dominantVertex(tmpl.features[size_t(m.feature)].point)));
    std::vector<char> follow = rigid;
    std::vector<int> roi;
    for (int v = 0; v < nv; ++v) {
      if (rigid[size_t(v)]) continue;
      if (handled.count(sets.find(v)))
        roi.push_back(v);
      else
        follow[size_t(v)] = 1;
    }
    const std::vector<RigidGroup> followers = buildRigidGroups(follow, global, ctx.tris);
    for (int v = 0; v < nv; ++v)
      if (follow[size_t(v)]) ctx.contour_ok[size_t(v)] = 0;

    Mesh rest = tmpl.mesh;
    rest.setPositions(global);
    auto deformer = ArapDeformer::create(rest, roi, options.arap);
    if (!deformer) return deformer.error();
    // Graded patches around each feature handle (on the global shape).
    const float face_h = ctx.frame.valid ? ctx.frame.eyeY(tmpl.features, global) -
                                               ctx.frame.chinY(tmpl.features, global)
                                         : 0.4f * rest.bounds().sizes().y();
    std::optional<SoftArapSolver> soft;
    if (options.soft_rounds > 0) {
      // The soft stage moves the face: ROI vertices within soft_region_radius face heights of a
      // matched landmark; the rest (back of the head, neck) keeps the ARAP result.
      std::vector<int> soft_roi;
      if (options.soft_region_radius > 0) {
        std::vector<Vec3f> anchors;
        for (const FeatureMatch& m : ctx.matches)
          anchors.push_back(evalPoint(tmpl.features[size_t(m.feature)].point, global));
        const float r2 = std::pow(options.soft_region_radius * face_h, 2.0f);
        for (int v : roi)
          for (const Vec3f& a : anchors)
            if ((global[size_t(v)] - a).squaredNorm() < r2) {
              soft_roi.push_back(v);
              break;
            }
      } else {
        soft_roi = roi;
      }
      auto s = SoftArapSolver::create(rest, soft_roi, options.soft);
      if (!s) return s.error();
      soft.emplace(std::move(*s));
    }
    const float radius = options.feature_patch_radius * face_h;
    const std::vector<std::vector<int>> rings = rest.vertexNeighbors();
    std::map<int, std::vector<std::pair<int, float>>> patches;  // handle vertex -> (vertex, weight)
    if (radius > 0) {
      for (const FeatureMatch& m : ctx.matches) {
        const int h = dominantVertex(tmpl.features[size_t(m.feature)].point);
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
            const float d = (global[size_t(u)] - global[size_t(h)]).norm();
            if (d >= radius) continue;
            const float q = 1 - (d / radius) * (d / radius);
            const float w = q * q;
            if (w >= 0.5f) patch.emplace_back(u, w);  // the outer half is left to ARAP
            stack.push_back(u);
          }
        }
        std::sort(patch.begin(), patch.end());
      }
    }

    const float sym_w = tmpl.symmetry.empty() ? 0.0f : options.symmetry_weight;
    for (int round = 0; round < options.icp_rounds + options.soft_rounds; ++round) {
      const bool soft_round = round >= options.icp_rounds;
      std::vector<Obs> obs = landmarkObservations(ctx, x, cams.data());
      std::erase_if(obs, [&](const Obs& o) { return ctx.matches[size_t(o.landmark)].global_only; });
      const size_t n_land = obs.size();
      std::vector<Obs> contour;
      for (int view = 0; view < 2; ++view) {
        if (!ctx.views[view].present) continue;
        if (!(view == kFront ? options.nonrigid_front_contour : options.nonrigid_profile_contour))
          continue;
        std::vector<Obs> c = contourObservations(ctx, x, cams[size_t(view)], view, 0.0f);
        for (Obs& o : c) {
          o.weight = (soft_round ? std::sqrt(options.soft_contour_weight) : 1.0f) /
                     pixelsPerUnit(cams[size_t(view)]);
          const Vec2f p = cams[size_t(view)].project(x[size_t(o.vertex)]).head<2>();
          if (options.contour_step < 1) o.pixel = p + options.contour_step * (o.pixel - p);
        }
        contour.insert(contour.end(), c.begin(), c.end());
      }
      last_contour = contour;
      obs.insert(obs.end(), contour.begin(), contour.end());
      if (sym_w > 0) {
        for (size_t i = 0, n = obs.size(); i < n; ++i) {
          Obs m = obs[i];
          const int mv = tmpl.symmetry[size_t(m.vertex)];
          if (mv < 0 || mv >= nv || follow[size_t(mv)]) continue;
          m.vertex = mv;
          m.mirrored = true;
          m.weight *= sym_w;
          obs.push_back(m);
        }
      }
      (void)n_land;
      // Per-vertex target: one Gauss-Newton step of the vertex's own observations, with a weak
      // pull to its current place so unobserved directions stay.
      std::map<int, std::pair<Mat3f, Vec3f>> normal;  // vertex -> (A, b)
      std::map<int, std::pair<Mat3f, int>> slide;     // vertex -> (tangent term, view bits)
      std::vector<Vec3f> vn;
      if (options.landmark_slide_weight > 0) {
        vn = vertexNormals(x, ctx.tris);
      }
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
          const float scale = 0.5f * w2 * (J.transpose() * J).trace();
          bool slid = false;
          if (!vn.empty()) {
            // Motion along the vertex normal is penalised, scaled like one observed direction;
            // used only when a single view sees the vertex's landmarks (else all 3D is observed).
            const Vec3f& n = vn[size_t(o.vertex)];
            // Sliding keeps n . d = 0, so the unseen depth moves by (image move) * tan(angle to
            // the view ray): near the silhouette a pixel of correction becomes a long spike.
            if (std::abs((M * n).dot(cam.viewDirection())) >= options.landmark_slide_min_cos) {
              S += options.landmark_slide_weight * scale * (n * n.transpose());
              slid = true;
            }
          }
          if (!slid && soft_round) {
            // Not sliding: the unseen coordinate stays, as a hard ARAP target keeps it (a free
            // one would follow the smoothness prior into a spike near the silhouette).
            const Vec3f d = Vec3f(J.row(0).transpose()).cross(Vec3f(J.row(1).transpose()));
            if (d.squaredNorm() > 0) S += scale * (d * d.transpose()) / d.squaredNorm();
          }
        }
      }
      for (const auto& [v, sv] : slide)
        if (sv.second != 3 || options.landmark_slide_both_views) normal[v].first += sv.first;
      std::map<int, Vec3f> targets;
      for (auto& [v, ab] : normal) {
        Mat3f A = ab.first;
        const float reg = 1e-4f * A.trace() + 1e-20f;
        A += reg * Mat3f::Identity();
        targets[v] = x[size_t(v)] + A.ldlt().solve(ab.second);
      }
      if (soft_round) {
        // Soft refinement: the vertex's own observations as a penalty; directions no view
        // observes are left to the shape term instead of being pinned.
        std::vector<SoftConstraint> cons;
        for (const auto& [v, ab] : normal)
          cons.push_back({v, options.soft_weight * ab.first, targets[v]});
        if (options.soft_patches) {
          // Graded patches: a neighbour takes w times the handle's displacement, measured with
          // the handle's own observation matrix (unseen directions stay free here too).
          std::map<int, std::pair<Mat3f, Vec3f>> acc;  // vertex -> (sum w A, sum w A t)
          for (const auto& [h, patch] : patches) {
            auto it = normal.find(h);
            if (it == normal.end()) continue;
            const Mat3f& Ah = it->second.first;
            const Vec3f d = targets[h] - x[size_t(h)];
            for (const auto& [u, w] : patch) {
              if (normal.count(u)) continue;
              auto& [A, b] = acc.try_emplace(u, Mat3f::Zero(), Vec3f::Zero()).first->second;
              A += w * Ah;
              b += w * Ah * (x[size_t(u)] + d);
            }
          }
          for (const auto& [u, ab] : acc) {
            const Mat3f A = ab.first + (1e-4f * ab.first.trace() + 1e-20f) * Mat3f::Identity();
            cons.push_back({u, options.soft_weight * options.soft_patch_weight * ab.first,
                            A.ldlt().solve(ab.second)});
          }
        }
        PH_RETURN_IF_ERROR(soft->setConstraints(cons));
        auto solved = soft->solve(x);
        if (!solved) return solved.error();
        x = std::move(*solved);
        placeRigid(followers, global, x);
        continue;
      }
      // Graded patches: neighbours of a handle take w times its displacement (Shepard blend).
      std::map<int, std::pair<Vec3f, float>> patch_acc;
      for (const auto& [h, patch] : patches) {
        auto it = targets.find(h);
        if (it == targets.end()) continue;
        const Vec3f d = it->second - x[size_t(h)];
        for (const auto& [u, w] : patch) {
          auto& [sum, ws] = patch_acc.try_emplace(u, Vec3f::Zero(), 0.0f).first->second;
          sum += w * d;
          ws += w;
        }
      }
      for (const auto& [u, acc] : patch_acc) {
        if (targets.count(u)) continue;
        targets[u] = x[size_t(u)] + acc.first / std::max(1.0f, acc.second);
      }
      std::vector<int> controls;
      std::vector<Vec3f> target_pos;
      for (const auto& [v, t] : targets) controls.push_back(v), target_pos.push_back(t);
      PH_RETURN_IF_ERROR(deformer->setControls(controls));
      auto solved = deformer->solve(target_pos);
      if (!solved) return solved.error();
      x = std::move(*solved);
      placeRigid(followers, global, x);
    }
    result.arap_factorizations = deformer->numFactorizations();
  }
  if (options.keep_inner_parts_inside && !tmpl.inner.empty()) {
    const std::vector<float> rest_depth =
        tmpl.inner_rest_depth.size() == tmpl.inner.size()
            ? tmpl.inner_rest_depth
            : depthsBehindSurface(ctx.tris, tmpl.inner, tmpl.outer_faces, ctx.tmpl_pos);
    result.inner_vertices_pushed = keepInnerPartsInside(ctx.tris, tmpl.inner, rest_depth,
                                                        tmpl.outer_faces, options.inner_parts, &x);
  }
  result.mesh = tmpl.mesh;
  result.mesh.setPositions(x);

  // QA residuals.
  double sum_l[2] = {0, 0};
  int n_l[2] = {0, 0};
  for (const FeatureMatch& m : ctx.matches) {
    const Vec3f p = evalPoint(tmpl.features[size_t(m.feature)].point, x);
    const float d = (cams[size_t(m.view)].project(p).head<2>() - m.pixel).norm();
    result.landmark_residuals.push_back({m.id, m.view, d, m.global_only});
    if (!m.global_only) sum_l[m.view] += double(d) * d, ++n_l[m.view];
  }
  double sum_c[2] = {0, 0};
  for (const Obs& o : last_contour) {
    const float d = (cams[size_t(o.view)].project(x[size_t(o.vertex)]).head<2>() - o.pixel).norm();
    sum_c[o.view] += double(d) * d, ++result.contour_matches[o.view];
  }
  for (int v = 0; v < 2; ++v) {
    result.landmark_rms_px[v] = n_l[v] ? float(std::sqrt(sum_l[v] / n_l[v])) : 0.0f;
    result.contour_rms_px[v] =
        result.contour_matches[v] ? float(std::sqrt(sum_c[v] / result.contour_matches[v])) : 0.0f;
  }
  return result;
}

}  // namespace ph
