#include "fitting/model_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string_view>

#include "core/landmarks.h"
#include "fitting/inner_parts.h"
#include "fitting/internal/fit_context.h"
#include "fitting/occluding_contour.h"
#include "fitting/silhouette.h"

namespace ph {
namespace {

using fitting_internal::contains;
using fitting_internal::findFeatureIndex;

constexpr int kFront = 0, kProfile = 1;
using Mat3X = Eigen::Matrix<float, 3, Eigen::Dynamic>;
using Mat23 = Eigen::Matrix<float, 2, 3>;

// One 2D measurement of a model point p(w) = p0 + B w.
struct Obs {
  int view = 0;
  Vec2f pixel = Vec2f::Zero();
  float weight = 1;    // confidence x pinning x Huber
  float sigma = 1;     // metres
  bool along = false;  // contour: only the component along `dir` counts
  Vec2f dir = Vec2f::Zero();
  Vec3f p0 = Vec3f::Zero();
  Mat3X B;
};

struct Landmark {
  int view = 0;
  Vec2f pixel;
  float weight = 1;
  Vec3i vertices;
  Vec3f bary;
  Vec3f offset = Vec3f::Zero();  // model frame, added to the anchor (front_anchor_offset_m)
  // A front outline landmark matched to the mesh's occluding contour each round
  // (ModelFitOptions::slide_outline_features); the anchor only says where to look.
  bool slides = false;
  // Only the residual along `across` (unit, image) counts: a point between the ends of a
  // feature's contour (ModelFitOptions::slide_contour_features).
  bool across_only = false;
  Vec2f across = Vec2f::Zero();
};

// The view's factor on both sigmas (ModelFitOptions::profile_sigma_scale for the profile).
float noiseScale(const ModelFitOptions& options, int view) {
  return view == kProfile ? options.profile_sigma_scale : 1.0f;
}

float pixelsPerUnit(const Camera& c, const Vec3f& x) {
  if (c.projection == Projection::kOrthographic) return 0.5f * (c.fx + c.fy);
  return 0.5f * (c.fx + c.fy) / std::max(1e-6f, c.toCamera(x).z());
}

Mat23 projectionJacobian(const Camera& c, const Vec3f& x) {
  Mat23 J;
  if (c.projection == Projection::kOrthographic) {
    J.row(0) = c.fx * c.rotation.row(0);
    J.row(1) = c.fy * c.rotation.row(1);
    return J;
  }
  const Vec3f q = c.toCamera(x);
  const float z = std::max(1e-6f, q.z());
  Mat23 P;
  P << c.fx / z, 0, -c.fx * q.x() / (z * z), 0, c.fy / z, -c.fy * q.y() / (z * z);
  return P * c.rotation;
}

// Camera moved by d = (rotation vector about `pivot`, translation, log scale (orthographic)).
Camera perturbed(const Camera& c, const Eigen::Matrix<float, 7, 1>& d, const Vec3f& pivot) {
  Camera o = c;
  const Vec3f w = d.head<3>();
  const Mat3f dR =
      w.norm() > 0 ? Mat3f(Eigen::AngleAxisf(w.norm(), w.normalized())) : Mat3f::Identity();
  o.rotation = dR * c.rotation;
  o.translation = c.rotation * pivot + c.translation + d.segment<3>(3) - o.rotation * pivot;
  if (c.projection == Projection::kOrthographic) {
    o.fx = c.fx * std::exp(d[6]);
    o.fy = c.fy * std::exp(d[6]);
  }
  return o;
}

// Residual rows of one observation at p, in units of its sigma (ppu: pixels per metre, held
// fixed within a step so that a camera step cannot shrink residuals by zooming out).
int residual(const Obs& o, const Camera& c, const Vec3f& p, float ppu, float* out) {
  const Vec2f e = (c.project(p).head<2>() - o.pixel) * (std::sqrt(o.weight) / (ppu * o.sigma));
  if (o.along) {
    out[0] = o.dir.dot(e);
    return 1;
  }
  out[0] = e.x(), out[1] = e.y();
  return 2;
}

float huberWeight(float r, float k) { return r <= k ? 1.0f : k / r; }

Vec3f pointOf(const Landmark& l, std::span<const Vec3f> pos) {
  Vec3f p = Vec3f::Zero();
  for (int k = 0; k < 3; ++k)
    if (l.vertices[k] >= 0) p += l.bary[k] * pos[size_t(l.vertices[k])];
  return p + l.offset;
}

Mat3X basisOf(const ShapeModel& m, const Vec3i& vertices, const Vec3f& bary, int cols) {
  Mat3X B = Mat3X::Zero(3, cols);
  for (int k = 0; k < 3; ++k)
    if (vertices[k] >= 0) B += bary[k] * m.basis.block(3 * long(vertices[k]), 0, 3, cols);
  return B;
}

// Columns of the model used: the first K identity modes, then the expressions (if fitted).
struct Columns {
  int k = 0, e = 0;
  int total() const { return k + e; }
};

// The stages of fitShapeModel, in the order it runs them.

// The model's columns used, as one matrix, and their prior weights.
struct ModelColumns {
  Columns cols;
  ShapeModel used;         // only `basis` is set: identity modes then expressions (basisOf's view)
  Eigen::VectorXf lambda;  // per column: 1 (unit-variance identity) or expression_prior
};

ModelColumns selectColumns(const ShapeModel& model, const ModelFitOptions& options) {
  ModelColumns mc;
  Columns& cols = mc.cols;
  cols.k = options.identity_modes > 0 ? std::min(options.identity_modes, model.num_identity)
                                      : model.num_identity;
  cols.e = options.fit_expressions ? model.numExpressions() : 0;
  const int M = cols.total();
  mc.lambda = Eigen::VectorXf::Ones(M);
  mc.lambda.tail(cols.e).setConstant(options.expression_prior);
  Eigen::MatrixXf basis(model.basis.rows(), M);
  basis.leftCols(cols.k) = model.basis.leftCols(cols.k);
  basis.rightCols(cols.e) = model.basis.middleCols(model.num_identity, cols.e);
  mc.used.basis = std::move(basis);
  return mc;
}

// The model's vertices at coefficients c (the used columns).
std::vector<Vec3f> evaluateColumns(const ShapeModel& model, const Columns& cols,
                                   const Eigen::VectorXf& c) {
  const Eigen::VectorXf off = model.basis.leftCols(cols.k) * c.head(cols.k) +
                              model.basis.middleCols(model.num_identity, cols.e) * c.tail(cols.e);
  std::vector<Vec3f> out = model.neutral;
  for (int v = 0; v < model.numVertices(); ++v) out[size_t(v)] += off.segment<3>(3 * long(v));
  return out;
}

struct Cameras {
  Camera cams[2];
  bool has_profile = false;
  int numViews() const { return has_profile ? 2 : 1; }
};

bool finite(const Cameras& c) {
  for (int view = 0; view < c.numViews(); ++view) {
    const Camera& k = c.cams[view];
    if (!k.rotation.allFinite() || !k.translation.allFinite() || !std::isfinite(k.fx) ||
        !std::isfinite(k.fy))
      return false;
  }
  return true;
}

// fitHead's global fit of the model's neutral (pose, scale, and the profile's side from the
// nose direction).
Expected<Cameras> initialCameras(const FitTemplate& tmpl, const ShapeModel& model,
                                 const FitInputs& inputs, const FitOptions& camera_init) {
  FitOptions init = camera_init;
  init.icp_rounds = 0;
  init.soft_rounds = 0;
  const FitTemplate neutral_tmpl = withRestShape(tmpl, model.neutral);
  auto global = fitHead(neutral_tmpl, inputs, init);
  if (!global) return global.error();
  Cameras c;
  c.cams[0] = global->front_camera;
  c.cams[1] = global->profile_camera;
  c.has_profile = global->has_profile;
  return c;
}

// The iBUG points between the ends of a contour, with the neighbours whose chord gives the
// contour's direction there.
struct ContourPoint {
  int point, before, after;
};
constexpr ContourPoint kContourPoints[] = {
    {18, 17, 19}, {19, 18, 20}, {20, 19, 21}, {23, 22, 24}, {24, 23, 25}, {25, 24, 26},
    {37, 36, 38}, {38, 37, 39}, {40, 39, 41}, {41, 40, 36}, {43, 42, 44}, {44, 43, 45},
    {46, 45, 47}, {47, 46, 42}, {49, 48, 50}, {50, 49, 51}, {52, 51, 53}, {53, 52, 54},
    {55, 54, 56}, {56, 55, 57}, {58, 57, 59}, {59, 58, 48}, {61, 60, 62}, {63, 62, 64},
    {65, 64, 66}, {67, 66, 60}};

// The unit image normal of the front contour through `id`, from its neighbours' detections;
// nullopt when `id` is not between the ends of a contour or a neighbour is missing.
std::optional<Vec2f> contourNormal(const FitView& front, std::string_view id) {
  const std::optional<int> i = ibugIndex(id);
  const ContourPoint* c = std::find_if(std::begin(kContourPoints), std::end(kContourPoints),
                                       [&](const ContourPoint& p) { return i == p.point; });
  if (!i || c == std::end(kContourPoints)) return std::nullopt;
  const auto usable = [&](int k) {
    const Landmark2D* l = findLandmark(front.landmarks, ibugId(k));
    return l && l->confidence > 0 && l->position.allFinite() ? l : nullptr;
  };
  const Landmark2D* a = usable(c->before);
  const Landmark2D* b = usable(c->after);
  if (!a || !b) return std::nullopt;
  const Vec2f t = b->position - a->position;
  if (!(t.norm() > 0)) return std::nullopt;
  return Vec2f(-t.y(), t.x()) / t.norm();
}

// Landmark matches, as fitHead makes them.
Expected<std::vector<Landmark>> matchLandmarks(const FitTemplate& tmpl, const FitInputs& inputs,
                                               const ModelFitOptions& options,
                                               const FitOptions& camera_init, int num_views) {
  std::vector<Landmark> lms;
  const std::vector<std::string>& outline = tmpl.outline_features;
  const FitView* fv[2] = {&inputs.front, &inputs.profile};
  for (int view = 0; view < num_views; ++view)
    for (const Landmark2D& l : fv[view]->landmarks) {
      const int fi = findFeatureIndex(tmpl, l.id);
      if (fi < 0 || !(l.confidence > 0) || !l.position.allFinite()) continue;
      if (contains(options.excluded_features, l.id)) continue;
      if (contains(outline, l.id) && (view == kProfile || !options.use_outline_features)) continue;
      const bool placed = contains(fv[view]->pinned, l.id);
      const float pin = placed ? camera_init.pinned_landmark_weight : 1.0f;
      const SurfacePoint& sp = tmpl.features[size_t(fi)].point;
      Vec3f offset = Vec3f::Zero();
      if (view == kFront)
        for (const auto& [id, d] : options.front_anchor_offset_m)
          if (id == l.id) offset.head<2>() = d;
      const bool slides =
          options.slide_outline_features && view == kFront && contains(outline, l.id);
      lms.push_back({view, l.position, pin * std::min(1.0f, l.confidence), sp.vertices, sp.weights,
                     offset, slides});
      // A reviewer's placed point counts whole: its place along the contour is theirs.
      if (options.slide_contour_features && view == kFront && !placed)
        if (auto n = contourNormal(*fv[view], l.id)) {
          lms.back().across_only = true;
          lms.back().across = *n;
        }
    }
  if (std::count_if(lms.begin(), lms.end(), [](const Landmark& l) { return l.view == 0; }) < 4)
    return makeError(ErrorCode::kInvalidArgument, "fitShapeModel: fewer than 4 front landmarks");
  return lms;
}

// What the silhouette term needs, fixed over the rounds.
struct ContourSetup {
  bool use = false;
  // Per view, never null (empty: no silhouette).
  std::shared_ptr<const fitting_internal::ContourTarget> target[2] = {
      std::make_shared<const fitting_internal::ContourTarget>(),
      std::make_shared<const fitting_internal::ContourTarget>()};
  fitting_internal::VertexFaces adjacency;
  std::vector<char> eligible;              // per vertex: may be a silhouette vertex
  int chin = -1;                           // feature index of the chin (ibug.8), -1: none
  std::vector<int> eyes;                   // feature indices of the eye landmarks (ibug.36..47)
  std::vector<std::pair<int, int>> edges;  // where outline landmarks slide: eligible, not ears
  float sigma_scale[2] = {1.0f, 1.0f};     // FitView::silhouette_sigma_scale per view
  bool extent() const { return chin >= 0 && !eyes.empty(); }  // faceExtent can be measured
  bool active() const { return use && extent(); }
};

ContourSetup prepareContours(const FitTemplate& tmpl, const FitInputs& inputs,
                             const ModelFitOptions& options, int num_views) {
  ContourSetup cs;
  const int nv = tmpl.mesh.numVertices();
  const FitView* fv[2] = {&inputs.front, &inputs.profile};
  cs.use = options.contour_weight > 0 && options.max_contour_points > 0;
  if (cs.use)
    for (int view = 0; view < num_views; ++view) {
      cs.target[view] = fitting_internal::contourTargetOf(*fv[view]);
      cs.sigma_scale[view] = fv[view]->silhouette_sigma_scale;
    }
  cs.adjacency = fitting_internal::buildVertexFaces(nv, tmpl.mesh.triangles());
  cs.eligible.assign(size_t(nv), 1);
  for (int v : tmpl.rigid) cs.eligible[size_t(v)] = 0;
  for (int v : tmpl.no_contour) cs.eligible[size_t(v)] = 0;
  for (int b : tmpl.mesh.boundaryVertices()) cs.eligible[size_t(b)] = 0;
  cs.chin = findFeatureIndex(tmpl, "ibug.8");
  for (int i = 36; i <= 47; ++i)
    if (int f = findFeatureIndex(tmpl, "ibug." + std::to_string(i)); f >= 0) cs.eyes.push_back(f);
  std::vector<char> outline_eligible = cs.eligible;
  for (int v : tmpl.ears) outline_eligible[size_t(v)] = 0;
  cs.edges = fitting_internal::meshEdges(tmpl.mesh.triangles(), outline_eligible);
  return cs;
}

// A landmark's observation at its anchor (its model point does not move over the surface).
Obs anchorObservation(const Landmark& l, const ModelColumns& mc, const ShapeModel& model,
                      const ModelFitOptions& options) {
  Obs o;
  o.view = l.view;
  o.pixel = l.pixel;
  o.weight = l.weight;
  o.sigma = options.landmark_sigma * noiseScale(options, l.view);
  o.B = basisOf(mc.used, l.vertices, l.bary, mc.cols.total());
  o.p0 = pointOf(l, model.neutral);
  o.along = l.across_only;
  o.dir = l.across;
  return o;
}

// Landmark observations at their anchors; with `sliding` false, those that slide
// (Landmark::slides) are left to outlineObservations.
std::vector<Obs> landmarkObservations(std::span<const Landmark> lms, const ModelColumns& mc,
                                      const ShapeModel& model, const ModelFitOptions& options,
                                      bool sliding = true) {
  std::vector<Obs> obs;
  for (const Landmark& l : lms)
    if (sliding || !l.slides) obs.push_back(anchorObservation(l, mc, model, options));
  return obs;
}

// Face height (eyes' mean height above the chin) and chin height of the shape `pos`.
struct FaceExtent {
  float chin_y = 0;
  float face_h = 1;
};

FaceExtent faceExtent(const FitTemplate& tmpl, const ContourSetup& cs, std::span<const Vec3f> pos) {
  const SurfacePoint& chin_point = tmpl.features[size_t(cs.chin)].point;
  FaceExtent fe;
  fe.chin_y = pointOf({0, {}, 1, chin_point.vertices, chin_point.weights}, pos).y();
  float eye_y = 0;
  for (int f : cs.eyes) {
    Landmark l{
        0, {}, 1, tmpl.features[size_t(f)].point.vertices, tmpl.features[size_t(f)].point.weights};
    eye_y += pointOf(l, pos).y() / float(cs.eyes.size());
  }
  fe.face_h = std::max(1e-6f, eye_y - fe.chin_y);
  return fe;
}

// Silhouette correspondences of one view at the shape `pos`, appended to `obs`; returns
// how many were matched.
int contourObservations(const FitTemplate& tmpl, const ShapeModel& model, const ModelColumns& mc,
                        const ContourSetup& cs, const ModelFitOptions& options, int view,
                        const Camera& cam, std::span<const Vec3f> pos,
                        std::span<const Vec3f> normals, const FaceExtent& fe,
                        std::vector<Obs>& obs) {
  const int nv = tmpl.mesh.numVertices();
  std::vector<char> eligible = cs.eligible;
  const float min_y =
      view == kFront ? fe.chin_y : fe.chin_y - options.profile_contour_below_chin * fe.face_h;
  for (int v = 0; v < nv; ++v)
    if (pos[size_t(v)].y() < min_y) eligible[size_t(v)] = 0;
  const std::vector<int> verts = fitting_internal::outerContourVertices(
      pos, tmpl.mesh.triangles(), cs.adjacency, cam, eligible, options.max_raster_size);
  const size_t stride =
      std::max<size_t>(1, (verts.size() + size_t(options.max_contour_points) - 1) /
                              size_t(options.max_contour_points));
  int matched = 0;
  for (size_t i = 0; i < verts.size(); i += stride) {
    const int v = verts[i];
    const Vec3f& x = pos[size_t(v)];
    const Vec2f p = cam.project(x).head<2>();
    const Vec2f* q = cs.target[view]->nearestTo(p);
    const float ppu = pixelsPerUnit(cam, x);
    if (q == nullptr || (*q - p).norm() > options.contour_max_distance * fe.face_h * ppu) continue;
    const Vec3f ray = cam.projection == Projection::kOrthographic
                          ? cam.viewDirection()
                          : Vec3f((x - cam.position()).normalized());
    if (std::abs(normals[size_t(v)].dot(ray)) > options.contour_max_facing) continue;
    Vec2f dir =
        cam.project(x + options.contour_normal_offset * fe.face_h * normals[size_t(v)]).head<2>() -
        p;
    if (dir.norm() < 1e-6f) continue;
    dir.normalize();
    Obs o;
    o.view = view;
    o.pixel = *q;
    o.weight = options.contour_weight;
    o.sigma = options.contour_sigma * noiseScale(options, view) * cs.sigma_scale[view];
    o.along = true;
    o.dir = dir;
    o.B = mc.used.basis.block(3 * long(v), 0, 3, mc.cols.total());
    o.p0 = model.neutral[size_t(v)];
    obs.push_back(std::move(o));
    ++matched;
  }
  return matched;
}

// The sliding landmarks on the front view's occluding contour at the shape `pos`, appended to
// `obs`: each pulls the contour point within outline_search_radius of its anchor that projects
// nearest it, along the contour's image normal, so that it may slide along the outline: the
// landmark net marks the face's edge, not a vertex. Each also holds to its anchor, loosely
// (outline_anchor_sigma_scale), or fully when no contour point is near it.
void outlineObservations(std::span<const Landmark> lms, const ModelColumns& mc,
                         const ShapeModel& model, const ContourSetup& cs,
                         const ModelFitOptions& options, const Camera& cam,
                         std::span<const Vec3f> pos, std::span<const Vec3f> normals,
                         const FaceExtent& fe, std::vector<Obs>& obs) {
  const std::vector<fitting_internal::ContourPoint> contour =
      fitting_internal::occludingContour(pos, normals, cs.edges, cam);
  const long M = mc.cols.total();
  for (const Landmark& l : lms) {
    if (!l.slides) continue;
    const fitting_internal::ContourPoint* c = fitting_internal::nearestContourPoint(
        contour, pointOf(l, pos), options.outline_search_radius, l.pixel);
    Obs o = anchorObservation(l, mc, model, options);
    if (c == nullptr) {
      obs.push_back(std::move(o));
      continue;
    }
    Obs at_anchor = o;
    at_anchor.sigma *= options.outline_anchor_sigma_scale;
    obs.push_back(std::move(at_anchor));
    const Vec2f dir =
        cam.project(c->position + options.contour_normal_offset * fe.face_h * c->normal).head<2>() -
        c->pixel;
    if (dir.norm() < 1e-6f) continue;
    o.along = true;
    o.dir = dir.normalized();
    o.B = (1 - c->t) * mc.used.basis.block(3 * long(c->a), 0, 3, M) +
          c->t * mc.used.basis.block(3 * long(c->b), 0, 3, M);
    o.p0 = (1 - c->t) * model.neutral[size_t(c->a)] + c->t * model.neutral[size_t(c->b)];
    obs.push_back(std::move(o));
  }
}

// Observations at the current shape: landmarks, the sliding ones on the mesh's contour, then
// each view's silhouette (matches[view] is set for the views whose silhouette was matched this
// round).
std::vector<Obs> roundObservations(const FitTemplate& tmpl, const ShapeModel& model,
                                   const ModelColumns& mc, std::span<const Landmark> lms,
                                   const ContourSetup& cs, const Cameras& cameras,
                                   const ModelFitOptions& options, std::span<const Vec3f> pos,
                                   int matches[2]) {
  const bool slide = cs.extent() && std::any_of(lms.begin(), lms.end(),
                                                [](const Landmark& l) { return l.slides; });
  std::vector<Obs> obs = landmarkObservations(lms, mc, model, options, !slide);
  if (!slide && !cs.active()) return obs;
  const FaceExtent fe = faceExtent(tmpl, cs, pos);
  const std::vector<Vec3f> normals = [&] {
    Mesh m = tmpl.mesh;
    m.setPositions(pos);
    return m.vertexNormals();
  }();
  if (slide)
    outlineObservations(lms, mc, model, cs, options, cameras.cams[kFront], pos, normals, fe, obs);
  if (!cs.active()) return obs;
  for (int view = 0; view < cameras.numViews(); ++view) {
    if (cs.target[view]->empty()) continue;
    matches[view] = contourObservations(tmpl, model, mc, cs, options, view, cameras.cams[view], pos,
                                        normals, fe, obs);
  }
  return obs;
}

// Huber weights from the current residuals.
void applyHuber(std::vector<Obs>& obs, const Camera cams[2], const Eigen::VectorXf& w,
                float huber) {
  for (Obs& o : obs) {
    const Vec3f p = o.p0 + o.B * w;
    float r[2];
    const float ppu = pixelsPerUnit(cams[o.view], p);
    Obs unit = o;
    unit.weight = 1;
    const int n = residual(unit, cams[o.view], p, ppu, r);
    const float norm = n == 1 ? std::abs(r[0]) : std::hypot(r[0], r[1]);
    o.weight *= huberWeight(norm, huber);
  }
}

constexpr float kDeg = 180.0f / std::numbers::pi_v<float>;

// What the camera priors know of a view: its nominal side (+1: the camera on the person's
// left, -1: right, 0: the front) and the detector's yaw estimate.
struct ViewPrior {
  float side = 0;
  float yaw_deg = 0, yaw_confidence = 0;
  float pixels_per_unit = 0;  // the global fit's scale at the head (0: not bounded)
};

// A camera's pose about the head at `pivot`, degrees (see CameraPriorOptions): yaw, elevation,
// roll. A pinhole camera's is measured along its ray to the pivot, which is what the head sees.
Vec3f viewAngles(const Camera& c, const Vec3f& pivot) {
  const Vec3f back = c.projection == Projection::kOrthographic
                         ? Vec3f(-c.viewDirection())
                         : Vec3f((c.position() - pivot).normalized());
  const Vec3f up = c.rotation * Vec3f::UnitY();  // world up in camera axes; level: (0, -1, 0)
  return {std::atan2(back.x(), back.z()) * kDeg,
          std::asin(std::clamp(back.y(), -1.0f, 1.0f)) * kDeg, std::atan2(up.x(), -up.y()) * kDeg};
}

// Residual rows (sigma units) of the pose bounds and the yaw estimate, appended to r.
void posePriorRows(const Camera& c, const Vec3f& pivot, const ViewPrior& vp,
                   const CameraPriorOptions& o, std::vector<float>& r) {
  if (!o.enabled) return;
  const Vec3f a = viewAngles(c, pivot);
  const auto beyond = [&](float x, float lo, float hi) {
    r.push_back((x < lo ? lo - x : x > hi ? x - hi : 0.0f) / o.softness_deg);
  };
  if (vp.side == 0) {
    beyond(a.x(), -o.front_max_yaw_deg, o.front_max_yaw_deg);
    beyond(a.y(), -o.front_max_elevation_deg, o.front_max_elevation_deg);
    beyond(a.z(), -o.front_max_roll_deg, o.front_max_roll_deg);
    return;
  }
  const float yaw = vp.side * a.x();  // towards the nominal side: 90 is a true profile
  beyond(yaw, o.profile_min_yaw_deg, o.profile_max_yaw_deg);
  beyond(a.y(), -o.profile_max_elevation_deg, o.profile_max_elevation_deg);
  beyond(a.z(), -o.profile_max_roll_deg, o.profile_max_roll_deg);
  if (vp.yaw_confidence > 0)
    r.push_back((yaw - vp.yaw_deg) * std::sqrt(std::min(1.0f, vp.yaw_confidence)) /
                o.yaw_estimate_sigma_deg);
}

// The camera's rotation at pose angles a (viewAngles): the level orbit camera, rolled.
Mat3f poseRotation(const Vec3f& a) {
  return Eigen::AngleAxisf(a.z() / kDeg, Vec3f::UnitZ()).toRotationMatrix() *
         Camera::orbitOrthographic(a.x(), a.y(), Vec3f::Zero(), 1, 2, 2).rotation;
}

// The camera moved about `pivot` onto the nearest pose within the bounds (the pivot keeps its
// place in the image): the bounds hold whatever the data say, the soft rows only steer.
Camera withinBounds(const Camera& c, const Vec3f& pivot, const ViewPrior& vp,
                    const CameraPriorOptions& o) {
  if (!o.enabled) return c;
  const Vec3f a = viewAngles(c, pivot);
  Vec3f b = a;
  if (vp.side == 0) {
    b.x() = std::clamp(a.x(), -o.front_max_yaw_deg, o.front_max_yaw_deg);
    b.y() = std::clamp(a.y(), -o.front_max_elevation_deg, o.front_max_elevation_deg);
    b.z() = std::clamp(a.z(), -o.front_max_roll_deg, o.front_max_roll_deg);
  } else {
    b.x() = vp.side * std::clamp(vp.side * a.x(), o.profile_min_yaw_deg, o.profile_max_yaw_deg);
    b.y() = std::clamp(a.y(), -o.profile_max_elevation_deg, o.profile_max_elevation_deg);
    b.z() = std::clamp(a.z(), -o.profile_max_roll_deg, o.profile_max_roll_deg);
  }
  if (b == a) return c;
  Camera out = c;
  out.rotation = c.rotation * poseRotation(a).transpose() * poseRotation(b);
  out.translation = c.translation + c.rotation * pivot - out.rotation * pivot;
  // Looking straight down or up the pose's yaw is undefined (orbitRotation degenerates).
  return out.rotation.allFinite() && out.translation.allFinite() ? out : c;
}

// Whether c's scale at `pivot` is within CameraPriorOptions::max_scale_change of the global
// fit's.
bool scaleWithinBounds(const Camera& c, const Vec3f& pivot, const ViewPrior& vp,
                       const CameraPriorOptions& o) {
  if (!o.enabled || !(vp.pixels_per_unit > 0)) return true;
  const float ratio = pixelsPerUnit(c, pivot) / vp.pixels_per_unit;
  return ratio <= o.max_scale_change && ratio * o.max_scale_change >= 1.0f;
}

// The mean model point of a view's observations at coefficients w (the camera steps' pivot);
// n: how many.
Vec3f viewPivot(std::span<const Obs> obs, const Eigen::VectorXf& w, int view, int* n) {
  Vec3f pivot = Vec3f::Zero();
  *n = 0;
  for (const Obs& o : obs)
    if (o.view == view) pivot += o.p0 + o.B * w, ++*n;
  return *n > 0 ? Vec3f(pivot / float(*n)) : pivot;
}

// The camera with a 35 mm-equivalent focal length f35 that sees `pivot` where `c` does and at
// the same scale, moved along the ray through it (a dolly zoom); `c` may be orthographic.
Camera dollyTo(const Camera& c, const Vec3f& pivot, float f35) {
  Camera o = c;
  o.projection = Projection::kPinhole;
  o.fx = o.fy = Camera::focalPixelsFrom35mm(f35, c.width, c.height);
  o.cx = c.width * 0.5f, o.cy = c.height * 0.5f;
  const Vec3f rp = c.rotation * pivot;
  const Vec2f u = c.project(pivot).head<2>();
  const float z = o.fx / pixelsPerUnit(c, pivot);
  o.translation = Vec3f((u.x() - o.cx) * z / o.fx, (u.y() - o.cy) * z / o.fy, z) - rp;
  return o;
}

// -2 log of the focal-length prior (FocalEstimateOptions) at f35 up to a constant, >= 0.
float focalPriorCost(float f35, const FocalEstimateOptions& o) {
  const float u = std::log(f35), mu = std::log(o.prior_35mm), s = o.prior_log_sigma;
  const float lens = (1 - o.far_weight) * std::exp(-0.5f * (u - mu) * (u - mu) / (s * s)) /
                     (s * std::sqrt(2 * std::numbers::pi_v<float>));
  const float far =
      u >= std::log(o.far_min_35mm) ? o.far_weight / std::log(o.max_35mm / o.far_min_35mm) : 0.0f;
  const float peak = (1 - o.far_weight) / (s * std::sqrt(2 * std::numbers::pi_v<float>)) +
                     o.far_weight / std::log(o.max_35mm / o.far_min_35mm);
  return std::max(0.0f, -2.0f * std::log(std::max(1e-30f, lens + far) / peak));
}

// Camera steps of one view (Gauss-Newton, numeric Jacobian, Levenberg damping), with the
// pose priors' rows.
void stepCamera(std::span<const Obs> obs, const Eigen::VectorXf& w, int view,
                const ModelFitOptions& options, const ViewPrior& prior, Camera& cam) {
  int n = 0;
  const Vec3f pivot = viewPivot(obs, w, view, &n);
  if (n < options.camera_min_observations) return;
  const float ppu = pixelsPerUnit(cam, pivot);
  for (int step = 0; step < options.camera_steps; ++step) {
    const auto residuals = [&](const Camera& c) {
      std::vector<float> r;
      for (const Obs& o : obs) {
        if (o.view != view) continue;
        float e[2];
        const int k = residual(o, c, o.p0 + o.B * w, ppu, e);
        r.insert(r.end(), e, e + k);
      }
      posePriorRows(c, pivot, prior, options.camera_prior, r);
      return Eigen::VectorXf(Eigen::Map<Eigen::VectorXf>(r.data(), long(r.size())));
    };
    const Eigen::VectorXf r0 = residuals(cam);
    Eigen::MatrixXf J(r0.size(), 7);
    const float h = options.camera_jacobian_step;
    for (int j = 0; j < 7; ++j) {
      Eigen::Matrix<float, 7, 1> d = Eigen::Matrix<float, 7, 1>::Zero();
      d[j] = j >= 3 && j < 6 ? h * options.camera_translation_step_scale : h;
      J.col(j) = (residuals(perturbed(cam, d, pivot)) - r0) / d[j];
    }
    Eigen::MatrixXf H = J.transpose() * J;
    const float damping = options.camera_damping;
    H.diagonal().array() += damping * (H.diagonal().array() + damping);
    const Eigen::Matrix<float, 7, 1> delta = -H.ldlt().solve(J.transpose() * r0);
    if (!delta.allFinite()) break;
    const Camera next =
        withinBounds(perturbed(cam, delta, pivot), pivot, prior, options.camera_prior);
    if (!scaleWithinBounds(next, pivot, prior, options.camera_prior)) break;
    cam = next;
  }
}

// Coefficient step: exact for orthographic cameras (the model is linear), one Gauss-Newton
// step for pinhole ones. Returns the step (not finite: singular).
Eigen::VectorXf coefficientStep(std::span<const Obs> obs, const Camera cams[2],
                                const Eigen::VectorXf& lambda, const Eigen::VectorXf& w) {
  Eigen::MatrixXf H = lambda.asDiagonal();
  Eigen::VectorXf g = lambda.cwiseProduct(w);
  for (const Obs& o : obs) {
    const Vec3f p = o.p0 + o.B * w;
    const Camera& c = cams[o.view];
    const float ppu = pixelsPerUnit(c, p);
    const float s = std::sqrt(o.weight) / (ppu * o.sigma);
    Eigen::MatrixXf Jr = s * (projectionJacobian(c, p) * o.B);  // 2 x M
    Eigen::VectorXf e = s * (c.project(p).head<2>() - o.pixel);
    if (o.along) {
      Jr = o.dir.transpose() * Jr;
      e = Eigen::VectorXf::Constant(1, o.dir.dot(e.head<2>()));
    }
    H += Jr.transpose() * Jr;
    g += Jr.transpose() * e;
  }
  return -H.ldlt().solve(g);
}

// Clamps the expression coefficients to 0..1.
void clampExpressions(const Columns& cols, Eigen::VectorXf& w) {
  for (int e = 0; e < cols.e; ++e) w[cols.k + e] = std::clamp(w[cols.k + e], 0.0f, 1.0f);
}

// The camera turned about the vertical axis through `pivot` so that its yaw (viewAngles) grows
// by `deg`.
Camera turned(const Camera& c, const Vec3f& pivot, float deg) {
  Camera o = c;
  o.rotation = c.rotation * Eigen::AngleAxisf(-deg / kDeg, Vec3f::UnitY()).toRotationMatrix();
  o.translation = c.translation + c.rotation * pivot - o.rotation * pivot;
  return o;
}

// Which photos have no focal length, and the ones estimated for them (one per photo: the two
// may be taken at other zooms).
struct FocalState {
  bool free[2] = {false, false};
  float f35[2] = {0, 0};
  bool any() const { return free[0] || free[1]; }
};

// The Huber cost (sigma units, see huberWeight) of the observations, the coefficients' prior,
// and the camera and focal priors' squared rows.
double totalCost(std::span<const Obs> obs, const Cameras& cams, const Eigen::VectorXf& w,
                 const Eigen::VectorXf& lambda, const ViewPrior priors[2], const FocalState& focal,
                 const ModelFitOptions& options) {
  double cost = w.dot(lambda.cwiseProduct(w));
  for (const Obs& o : obs) {
    const Vec3f p = o.p0 + o.B * w;
    Obs unit = o;
    unit.weight = 1;
    float r[2];
    const Camera& c = cams.cams[o.view];
    const int k = residual(unit, c, p, pixelsPerUnit(c, p), r);
    const float rn = k == 1 ? std::abs(r[0]) : std::hypot(r[0], r[1]), h = options.huber;
    cost += o.weight * (rn <= h ? rn * rn : 2 * h * rn - h * h);
  }
  std::vector<float> rows;
  for (int view = 0; view < cams.numViews(); ++view) {
    int n = 0;
    const Vec3f pivot = viewPivot(obs, w, view, &n);
    if (n > 0) posePriorRows(cams.cams[view], pivot, priors[view], options.camera_prior, rows);
    if (focal.free[view])
      cost += options.focal.prior_weight * focalPriorCost(focal.f35[view], options.focal);
  }
  for (float x : rows) cost += x * x;
  return cost;
}

// The orthographic camera that sees `pivot` where `c` does, at the same scale and rotation.
Camera orthographicAt(const Camera& c, const Vec3f& pivot) {
  Camera o = c;
  o.projection = Projection::kOrthographic;
  const Vec2f u = c.project(pivot).head<2>();
  o.fx = o.fy = pixelsPerUnit(c, pivot);
  o.translation = Vec3f(0, 0, c.toCamera(pivot).z()) - c.rotation * pivot;
  o.cx = u.x(), o.cy = u.y();
  return o;
}

// A photo without a focal length moved to focal length f35 (a dolly zoom about its pivot); at
// FocalEstimateOptions::max_35mm, orthographic.
void setFocal(std::span<const Obs> obs, const Eigen::VectorXf& w, int view, float f35,
              const FocalEstimateOptions& fo, Cameras& cams, FocalState& focal) {
  for (int v = 0; v < cams.numViews(); ++v) {
    if (v != view && !(fo.shared && focal.free[v])) continue;
    int n = 0;
    const Vec3f pivot = viewPivot(obs, w, v, &n);
    if (n > 0)
      cams.cams[v] = f35 >= 0.999f * fo.max_35mm ? orthographicAt(cams.cams[v], pivot)
                                                 : dollyTo(cams.cams[v], pivot, f35);
    focal.f35[v] = f35;
  }
}

// One Newton step (numeric, on the total cost) of a view's log focal length, with backtracking.
void stepFocal(std::span<const Obs> obs, const Eigen::VectorXf& w, const Eigen::VectorXf& lambda,
               const ViewPrior priors[2], const ModelFitOptions& options, int view, Cameras& cams,
               FocalState& focal) {
  const FocalEstimateOptions& fo = options.focal;
  const auto cost_at = [&](float log_f, Cameras* out) {
    Cameras c = cams;
    FocalState f = focal;
    setFocal(obs, w, view, std::exp(log_f), fo, c, f);
    const double value = totalCost(obs, c, w, lambda, priors, f, options);
    if (out) *out = c;
    return value;
  };
  const float u = std::log(focal.f35[view]), h = 0.05f;
  const double c0 = cost_at(u, nullptr), cp = cost_at(u + h, nullptr), cm = cost_at(u - h, nullptr);
  const double g = (cp - cm) / (2 * h), curv = (cp - 2 * c0 + cm) / (h * h);
  const float max_step = 0.7f;  // log units: a factor of 2 per step
  float du = curv > 0 ? float(-g / curv) : (g > 0 ? -max_step : max_step);
  du = std::clamp(du, -max_step, max_step);
  for (int k = 0; k < 4; ++k, du *= 0.5f) {
    const float v = std::clamp(u + du, std::log(fo.min_35mm), std::log(fo.max_35mm));
    Cameras moved;
    if (cost_at(v, &moved) < c0) {
      cams = moved;
      for (int w2 = 0; w2 < 2; ++w2)
        if (w2 == view || (fo.shared && focal.free[w2]))
          focal.f35[w2] = v >= std::log(fo.max_35mm) ? fo.max_35mm : std::exp(v);
      return;
    }
  }
}

// For each photo without a focal length in turn, the one among
// FocalEstimateOptions::candidates_35mm that best explains the landmarks (a few camera and
// coefficient steps each); sets the cameras and coefficients to its fit.
void searchFocal(std::span<const Obs> landmarks, const ModelColumns& mc, const ViewPrior priors[2],
                 const ModelFitOptions& options, Cameras& cams, FocalState& focal,
                 Eigen::VectorXf& w) {
  for (int view = 0; view < cams.numViews(); ++view) {
    if (!focal.free[view] || (view == kProfile && options.focal.shared && focal.free[kFront]))
      continue;
    double best = std::numeric_limits<double>::infinity();
    const Cameras start = cams;
    const FocalState start_focal = focal;
    const Eigen::VectorXf w0 = w;
    for (float candidate : options.focal.candidates_35mm) {
      const float f35 = std::clamp(candidate, options.focal.min_35mm, options.focal.max_35mm);
      Cameras c = start;
      FocalState f = start_focal;
      Eigen::VectorXf x = w0;
      setFocal(landmarks, x, view, f35, options.focal, c, f);
      for (int round = 0; round < options.focal.candidate_rounds; ++round) {
        std::vector<Obs> obs(landmarks.begin(), landmarks.end());
        applyHuber(obs, c.cams, x, options.huber);
        for (int v = 0; v < c.numViews(); ++v) stepCamera(obs, x, v, options, priors[v], c.cams[v]);
        const Eigen::VectorXf delta = coefficientStep(obs, c.cams, mc.lambda, x);
        if (!delta.allFinite()) break;
        x += delta;
        clampExpressions(mc.cols, x);
      }
      const double cost = totalCost(landmarks, c, x, mc.lambda, priors, f, options);
      if (cost < best) best = cost, cams = c, focal = f, w = x;
    }
  }
}

// One hypothesis of FocalEstimateOptions::select: cameras and coefficients refit to a round's
// observations.
struct Hypothesis {
  Cameras cams;
  Eigen::VectorXf w;
  double cost = 0;  // totalCost without the focal prior
  double data = 0;  // its observations' Huber cost alone
};

// `selection_steps` camera and coefficient steps on fixed observations `raw` (Huber weights
// re-found each step), then the costs.
Hypothesis refitHypothesis(std::span<const Obs> raw, const ModelColumns& mc,
                           const ViewPrior priors[2], const ModelFitOptions& options, Cameras cams,
                           Eigen::VectorXf w) {
  for (int step = 0; step < options.focal.selection_steps; ++step) {
    std::vector<Obs> obs(raw.begin(), raw.end());
    applyHuber(obs, cams.cams, w, options.huber);
    Cameras next = cams;
    for (int v = 0; v < next.numViews(); ++v)
      stepCamera(obs, w, v, options, priors[v], next.cams[v]);
    const Eigen::VectorXf delta = coefficientStep(obs, next.cams, mc.lambda, w);
    if (!delta.allFinite() || !finite(next)) break;
    cams = next;
    w += delta;
    clampExpressions(mc.cols, w);
  }
  Hypothesis h{cams, w};
  const FocalState none;
  h.cost = totalCost(raw, cams, w, mc.lambda, priors, none, options);
  ModelFitOptions data_only = options;
  data_only.camera_prior.enabled = false;
  h.data = totalCost(raw, cams, w, Eigen::VectorXf::Zero(w.size()), priors, none, data_only);
  return h;
}

// FocalEstimateOptions::select: perspective (the current cameras) against every estimated
// photo orthographic, on one round's observations. Returns whether perspective won, and then
// adopts its refit cameras and coefficients (orthographic is the caller's restart).
bool selectProjection(std::span<const Obs> raw, const ModelColumns& mc, const ViewPrior priors[2],
                      const ModelFitOptions& options, Cameras& cams, const FocalState& focal,
                      Eigen::VectorXf& w, ModelFitResult& result) {
  const FocalEstimateOptions& fo = options.focal;
  Cameras ortho = cams;
  FocalState ortho_focal = focal;
  for (int view = 0; view < cams.numViews(); ++view)
    if (focal.free[view]) setFocal(raw, w, view, fo.max_35mm, fo, ortho, ortho_focal);
  const Hypothesis p = refitHypothesis(raw, mc, priors, options, cams, w);
  const Hypothesis o = refitHypothesis(raw, mc, priors, options, ortho, w);
  int rows = 0;
  for (const Obs& x : raw) rows += x.weight > 0 ? (x.along ? 1 : 2) : 0;
  const double n = std::max(2, rows);
  // n log(RSS_o / RSS_p), with the priors' share of the difference counted in RSS units.
  const double rss_p = std::max(1e-9, p.data), rss_o = std::max(rss_p, rss_p + (o.cost - p.cost));
  result.perspective_evidence = float(n * std::log(rss_o / rss_p));
  result.perspective_penalty = float(fo.selection_penalty * std::log(n));
  bool long_lens = false;
  for (int view = 0; view < cams.numViews(); ++view)
    long_lens = long_lens || (focal.free[view] && focal.f35[view] > fo.max_selected_35mm);
  const bool perspective = result.perspective_evidence > result.perspective_penalty && !long_lens;
  if (perspective && finite(p.cams) && p.w.allFinite()) {
    cams = p.cams;
    w = p.w;
  }
  return perspective;
}

void preparePriors(std::span<const Obs> landmarks, const FitInputs& inputs,
                   const ModelFitOptions& options, const Eigen::VectorXf& w, Cameras& cams,
                   ViewPrior priors[2]);

// FocalEstimateOptions::restart: fitHead's global fit again with the focal lengths the
// candidates found, and the coefficients and priors from it, as with EXIF's focal lengths.
void restartAtFocal(const FitTemplate& tmpl, const ShapeModel& model, const FitInputs& inputs,
                    const FitOptions& camera_init, std::span<const Obs> landmarks,
                    const ModelFitOptions& options, const FocalState& focal, Cameras& cams,
                    ViewPrior priors[2], Eigen::VectorXf& w) {
  FitInputs known = inputs;
  FitView* views[2] = {&known.front, &known.profile};
  bool any = false;
  for (int view = 0; view < cams.numViews(); ++view) {
    if (!focal.free[view] || focal.f35[view] >= 0.999f * options.focal.max_35mm) continue;
    Camera& c = views[view]->camera;
    c.projection = Projection::kPinhole;
    c.fx = c.fy = Camera::focalPixelsFrom35mm(focal.f35[view], c.width, c.height);
    c.cx = c.width * 0.5f, c.cy = c.height * 0.5f;
    any = true;
  }
  if (!any) return;
  auto again = initialCameras(tmpl, model, known, camera_init);
  if (!again || !finite(*again)) return;
  cams = *again;
  w.setZero();
  for (int view = 0; view < 2; ++view) priors[view] = ViewPrior();
  preparePriors(landmarks, inputs, options, w, cams, priors);
}

// The views' priors: the profile's side from its initial camera and the detector's yaw
// estimate, to which the profile camera is turned when there is one.
void preparePriors(std::span<const Obs> landmarks, const FitInputs& inputs,
                   const ModelFitOptions& options, const Eigen::VectorXf& w, Cameras& cams,
                   ViewPrior priors[2]) {
  for (int view = 0; view < cams.numViews(); ++view) {
    int n = 0;
    const Vec3f pivot = viewPivot(landmarks, w, view, &n);
    if (n == 0) continue;
    Camera& c = cams.cams[view];
    ViewPrior& p = priors[view];
    if (view == kProfile) {
      p.side = viewAngles(c, pivot).x() >= 0 ? 1.0f : -1.0f;
      if (options.camera_prior.enabled && options.camera_prior.use_yaw_estimate &&
          inputs.profile.yaw_confidence > 0) {
        p.yaw_deg = inputs.profile.yaw_deg;
        p.yaw_confidence = inputs.profile.yaw_confidence;
        c = turned(c, pivot, p.side * p.yaw_deg - viewAngles(c, pivot).x());
      }
    }
    c = withinBounds(c, pivot, p, options.camera_prior);
    p.pixels_per_unit = pixelsPerUnit(c, pivot);
  }
}

// The fitted coefficients, shapes, cameras and landmark errors (result.contour_matches is
// the caller's).
void assembleResult(const ShapeModel& model, const Columns& cols, std::span<const Landmark> lms,
                    const Cameras& cameras, const Eigen::VectorXf& w, std::vector<Vec3f> pos,
                    ModelFitResult& result) {
  for (int view = 0; view < 2; ++view) {
    double sum = 0;
    int n = 0;
    for (const Landmark& l : lms)
      if (l.view == view)
        sum += (cameras.cams[view].project(pointOf(l, pos)).head<2>() - l.pixel).squaredNorm(), ++n;
    result.landmark_rms_px[view] = n > 0 ? float(std::sqrt(sum / n)) : 0.0f;
  }
  result.identity.assign(w.data(), w.data() + cols.k);
  result.expression.assign(size_t(model.numExpressions()), 0.0f);
  for (int e = 0; e < cols.e; ++e) result.expression[size_t(e)] = w[cols.k + e];
  result.expressive = std::move(pos);
  result.neutral = model.evaluate(result.identity);
  result.front_camera = cameras.cams[0];
  result.profile_camera = cameras.cams[1];
  result.has_profile = cameras.has_profile;
}

// What the refinement follows (PriorRefineOptions): a landmark it leaves to stage 1 is held where
// stage 1 put it (its anchor on `expressive`, the template at the stage-1 shape the photos show,
// through that view's camera), so the surface stays there while the followed points pull.
// *followed counts the points followed.
FitInputs refinementInputs(const FitTemplate& expressive, const FitInputs& in,
                           const PriorRefineOptions& ro, const Camera* const cams[2],
                           int* followed) {
  *followed = 0;
  FitInputs out = in;
  const bool placed_only =
      ro.placed_only && !(in.front.pinned.empty() && in.profile.pinned.empty());
  FitView* views[2] = {&out.front, &out.profile};
  for (int view = 0; view < 2; ++view)
    for (Landmark2D& l : views[view]->landmarks) {
      const bool left =
          placed_only ? !contains(views[view]->pinned, l.id)
                      : contains(ro.model_only_features, l.id) ||
                            (!ro.outline_features && contains(expressive.outline_features, l.id));
      const int f = findFeatureIndex(expressive, l.id);
      if (left && f >= 0)
        l.position = cams[view]
                         ->project(expressive.features[size_t(f)].point.position(expressive.mesh))
                         .head<2>();
      else if (!left && !contains(views[view]->global_only, l.id))
        ++*followed;
    }
  return out;
}

}  // namespace

Status ModelFitOptions::check() const {
  auto bad = [](const std::string& what) {
    return makeError(ErrorCode::kInvalidArgument, "ModelFitOptions." + what);
  };
  if (identity_modes < 0) return bad("identity_modes must be >= 0");
  if (rounds < 1 || rounds > 50) return bad("rounds must be in 1..50");
  if (!(landmark_sigma > 0) || !(contour_sigma > 0)) return bad("sigmas must be > 0");
  if (!(outline_search_radius > 0)) return bad("outline_search_radius must be > 0");
  if (!(outline_anchor_sigma_scale >= 1)) return bad("outline_anchor_sigma_scale must be >= 1");
  if (!(contour_weight >= 0)) return bad("contour_weight must be >= 0");
  if (max_contour_points < 0) return bad("max_contour_points must be >= 0");
  if (!(huber > 0)) return bad("huber must be > 0");
  if (!(expression_prior >= 0)) return bad("expression_prior must be >= 0");
  if (!(contour_max_distance > 0)) return bad("contour_max_distance must be > 0");
  for (const auto& [id, d] : front_anchor_offset_m)
    if (!(d.allFinite() && d.norm() <= 0.05f))
      return bad("front_anchor_offset_m must be within 0.05 m");
  if (!(profile_sigma_scale >= 0.1f && profile_sigma_scale <= 100))
    return bad("profile_sigma_scale must be within [0.1, 100]");
  if (!(unconfirmed_profile_sigma_scale >= 1 && unconfirmed_profile_sigma_scale <= 100))
    return bad("unconfirmed_profile_sigma_scale must be within [1, 100]");
  if (max_raster_size < 64 || max_raster_size > 4096)
    return bad("max_raster_size must be in 64..4096");
  if (!(profile_contour_below_chin >= 0)) return bad("profile_contour_below_chin must be >= 0");
  if (!(contour_max_facing > 0 && contour_max_facing <= 1))
    return bad("contour_max_facing must be in (0, 1]");
  if (!(contour_normal_offset > 0)) return bad("contour_normal_offset must be > 0");
  if (camera_steps < 0 || camera_steps > 20) return bad("camera_steps must be in 0..20");
  if (camera_min_observations < 1) return bad("camera_min_observations must be >= 1");
  if (!(camera_jacobian_step > 0)) return bad("camera_jacobian_step must be > 0");
  if (!(camera_translation_step_scale > 0)) return bad("camera_translation_step_scale must be > 0");
  if (!(camera_damping > 0)) return bad("camera_damping must be > 0");
  PH_RETURN_IF_ERROR(camera_prior.check());
  PH_RETURN_IF_ERROR(refine.check());
  if (focal.selection_round < 0 || focal.selection_round >= rounds)
    return bad("focal.selection_round must be in 0..rounds-1");
  return focal.check();
}

std::vector<std::string> lipLandmarkIds() {
  std::vector<std::string> ids;
  for (int i = 48; i < 68; ++i) ids.push_back(ibugId(i));
  return ids;
}

Status PriorRefineOptions::check() const {
  auto bad = [](const std::string& what) {
    return makeError(ErrorCode::kInvalidArgument, "PriorRefineOptions." + what);
  };
  if (icp_rounds < 0 || icp_rounds > 20) return bad("icp_rounds must be in 0..20");
  if (soft_rounds < 0 || soft_rounds > 20) return bad("soft_rounds must be in 0..20");
  if (!(symmetry_weight >= 0 && symmetry_weight <= 1))
    return bad("symmetry_weight must be in [0, 1]");
  if (!(landmark_slide_weight >= 0 && std::isfinite(landmark_slide_weight)))
    return bad("landmark_slide_weight must be >= 0");
  return Status::success();
}

Status CameraPriorOptions::check() const {
  auto bad = [](const std::string& what) {
    return makeError(ErrorCode::kInvalidArgument, "CameraPriorOptions." + what);
  };
  for (float x : {front_max_yaw_deg, front_max_elevation_deg, front_max_roll_deg,
                  profile_max_elevation_deg, profile_max_roll_deg})
    if (!(x >= 0)) return bad("the angle bounds must be >= 0");
  if (!(profile_min_yaw_deg >= 0 && profile_min_yaw_deg <= profile_max_yaw_deg &&
        profile_max_yaw_deg <= 180))
    return bad("profile yaw bounds must satisfy 0 <= min <= max <= 180");
  if (!(softness_deg > 0)) return bad("softness_deg must be > 0");
  if (!(yaw_estimate_sigma_deg > 0)) return bad("yaw_estimate_sigma_deg must be > 0");
  if (!(max_scale_change >= 1)) return bad("max_scale_change must be >= 1");
  return Status::success();
}

Status FocalEstimateOptions::check() const {
  auto bad = [](const std::string& what) {
    return makeError(ErrorCode::kInvalidArgument, "FocalEstimateOptions." + what);
  };
  if (!(min_35mm > 0 && min_35mm < max_35mm)) return bad("need 0 < min_35mm < max_35mm");
  if (!(prior_35mm > 0) || !(prior_log_sigma > 0)) return bad("the prior must be > 0");
  if (!(far_weight >= 0 && far_weight <= 1)) return bad("far_weight must be in 0..1");
  if (!(far_min_35mm > 0 && far_min_35mm < max_35mm))
    return bad("far_min_35mm must be in (0, max_35mm)");
  if (candidate_rounds < 1 || candidate_rounds > 20) return bad("candidate_rounds must be 1..20");
  for (float c : candidates_35mm)
    if (!(c > 0)) return bad("candidates_35mm must be > 0");
  if (!(prior_weight >= 0)) return bad("prior_weight must be >= 0");
  if (selection_steps < 1 || selection_steps > 20) return bad("selection_steps must be 1..20");
  if (!(selection_penalty >= 0)) return bad("selection_penalty must be >= 0");
  if (!(max_selected_35mm > 0)) return bad("max_selected_35mm must be > 0");
  return Status::success();
}

FitTemplate withRestShape(const FitTemplate& tmpl, std::span<const Vec3f> rest) {
  FitTemplate t = tmpl;
  t.mesh.setPositions(rest);
  if (!t.inner.empty())
    t.inner_rest_depth =
        depthsBehindSurface(t.mesh.triangles(), t.inner, t.outer_faces, t.mesh.positions());
  return t;
}

Expected<ModelFitResult> fitShapeModel(const FitTemplate& tmpl, const ShapeModel& model,
                                       const FitInputs& inputs, const ModelFitOptions& given,
                                       const FitOptions& camera_init) {
  PH_RETURN_IF_ERROR(given.check());
  ModelFitOptions options = given;
  if (!(inputs.profile.yaw_confidence > 0))
    options.profile_sigma_scale *= options.unconfirmed_profile_sigma_scale;
  if (model.numVertices() != tmpl.mesh.numVertices())
    return makeError(ErrorCode::kInvalidArgument,
                     "fitShapeModel: the shape model's vertex count differs from the template's");
  const ModelColumns mc = selectColumns(model, options);
  auto cameras = initialCameras(tmpl, model, inputs, camera_init);
  if (!cameras) return cameras.error();
  auto lms = matchLandmarks(tmpl, inputs, options, camera_init, cameras->numViews());
  if (!lms) return lms.error();
  const ContourSetup contours = prepareContours(tmpl, inputs, options, cameras->numViews());

  ModelFitResult result;
  result.profile_unconfirmed = options.profile_sigma_scale > given.profile_sigma_scale;
  Eigen::VectorXf w = Eigen::VectorXf::Zero(mc.cols.total());
  ViewPrior priors[2];
  FocalState focal;
  // The start without a focal estimate: where an orthographic selection begins again.
  Cameras start_cameras;
  ViewPrior start_priors[2];
  {
    const std::vector<Obs> landmarks = landmarkObservations(*lms, mc, model, options);
    preparePriors(landmarks, inputs, options, w, *cameras, priors);
    start_cameras = *cameras;
    std::copy(priors, priors + 2, start_priors);
    for (int view = 0; view < cameras->numViews(); ++view)
      focal.free[view] = options.focal.enabled &&
                         (view == kFront ? inputs.front : inputs.profile).camera.projection ==
                             Projection::kOrthographic;
    for (int view = 0; view < cameras->numViews(); ++view)
      if (focal.free[view])
        setFocal(landmarks, w, view, options.focal.prior_35mm, options.focal, *cameras, focal);
    if (focal.any()) searchFocal(landmarks, mc, priors, options, *cameras, focal, w);
    if (focal.any() && options.focal.restart)
      restartAtFocal(tmpl, model, inputs, camera_init, landmarks, options, focal, *cameras, priors,
                     w);
  }
  std::vector<Vec3f> pos = evaluateColumns(model, mc.cols, w);
  for (int round = 0; round < options.rounds; ++round) {
    const Cameras cameras_before = *cameras;
    const FocalState focal_before = focal;
    const Eigen::VectorXf w_before = w;
    std::vector<Obs> obs = roundObservations(tmpl, model, mc, *lms, contours, *cameras, options,
                                             pos, result.contour_matches);
    if (focal.any() && options.focal.select && round == options.focal.selection_round &&
        !selectProjection(obs, mc, priors, options, *cameras, focal, w, result)) {
      // Orthographic won: the fit begins again as it would without the estimate (its own
      // global pose, priors and rounds), not from the perspective attempt's state, which
      // lands elsewhere and lost on the realistic bench (bench/RESULTS.md).
      *cameras = start_cameras;
      std::copy(start_priors, start_priors + 2, priors);
      for (int view = 0; view < 2; ++view)
        if (focal.free[view]) focal.f35[view] = options.focal.max_35mm;
      focal.free[kFront] = focal.free[kProfile] = false;
      w.setZero();
      pos = evaluateColumns(model, mc.cols, w);
      round = -1;
      continue;
    }
    applyHuber(obs, cameras->cams, w, options.huber);
    for (int view = 0; view < cameras->numViews(); ++view)
      stepCamera(obs, w, view, options, priors[view], cameras->cams[view]);
    for (int view = 0; view < cameras->numViews(); ++view)
      if (focal.free[view] && !(view == kProfile && options.focal.shared && focal.free[kFront]))
        stepFocal(obs, w, mc.lambda, priors, options, view, *cameras, focal);
    const Eigen::VectorXf delta = coefficientStep(obs, cameras->cams, mc.lambda, w);
    if (!delta.allFinite() || !finite(*cameras)) {
      // A degenerate round ends the iterations at the last good state instead of failing the
      // build: what the earlier rounds fitted (at worst the mean head in the global pose) holds.
      if (!finite(cameras_before))
        return makeError(ErrorCode::kFitFailed, "fitShapeModel: singular");
      *cameras = cameras_before;
      focal = focal_before;
      w = w_before;
      break;
    }
    w += delta;
    clampExpressions(mc.cols, w);
    pos = evaluateColumns(model, mc.cols, w);
  }
  assembleResult(model, mc.cols, *lms, *cameras, w, std::move(pos), result);
  for (int view = 0; view < 2; ++view) result.estimated_focal_35mm[view] = focal.f35[view];
  return result;
}

Expected<FitResult> fitHeadWithPrior(const FitTemplate& tmpl, const ShapeModel& model,
                                     const FitInputs& inputs, const FitOptions& fit_options,
                                     const ModelFitOptions& model_options, bool refine,
                                     ModelFitResult* stage1) {
  // Stage 1 fits the photos' masks up to three times (global fit, its restart, the rounds) and
  // the measuring or refining pass once more: their boundary lookups are built once.
  const FitInputs shared = withContourTargets(inputs);
  auto s1 = fitShapeModel(tmpl, model, shared, model_options, fit_options);
  if (!s1) return s1.error();
  if (stage1) *stage1 = *s1;
  // Both paths start from the shape the photos show at stage 1's cameras, so no second global
  // fit re-estimates the pose and proportions the prior set; the refinement (when asked) takes
  // only what the model could not explain. The fitted expression is then taken back out, so a
  // smile or an open jaw in the photos (which a reviewer's points follow too) stays out of the
  // neutral head.
  const PriorRefineOptions& ro = model_options.refine;
  const Camera* const cams[2] = {&s1->front_camera, &s1->profile_camera};
  const FitTemplate expressive = withRestShape(tmpl, s1->expressive);
  int followed = 0;
  const FitInputs refine_inputs =
      refine ? refinementInputs(expressive, shared, ro, cams, &followed) : FitInputs{};
  FitOptions options = fit_options;
  options.icp_rounds = 0;  // the measuring pass: residuals, silhouette figures and inner parts
  options.soft_rounds = 0;
  std::optional<FitTemplate> refined;
  if (followed > 0) {
    FitOptions ro_options = fit_options;
    ro_options.icp_rounds = ro.icp_rounds;
    ro_options.soft_rounds = ro.soft_rounds;
    ro_options.symmetry_weight = ro.symmetry_weight;
    ro_options.landmark_slide_weight = ro.landmark_slide_weight;
    ro_options.nonrigid_front_contour = ro_options.nonrigid_profile_contour = ro.silhouettes;
    auto x =
        refineHead(expressive, refine_inputs, ro_options, s1->front_camera, s1->profile_camera);
    if (!x) return x.error();
    refined = withRestShape(tmpl, x->mesh.positions());
  }
  // Measured against the photos' own landmarks, not the held ones.
  auto r = refineHead(refined ? *refined : expressive, shared, options, s1->front_camera,
                      s1->profile_camera);
  if (!r) return r.error();
  std::vector<Vec3f> x(r->mesh.positions().begin(), r->mesh.positions().end());
  for (size_t v = 0; v < x.size(); ++v) x[v] += s1->neutral[v] - s1->expressive[v];
  r->mesh.setPositions(x);
  r->global_mesh = r->mesh;  // the stage-1 neutral, as the conservative fallback takes it
  if (refined) r->global_mesh.setPositions(s1->neutral);
  r->has_profile = s1->has_profile;
  return r;
}

}  // namespace ph
