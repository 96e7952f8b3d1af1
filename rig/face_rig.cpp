#include "rig/face_rig.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <set>

namespace ph::rig {

Status RigOptions::check() const {
  if (!(translation_amplitude > 0) || !(tongue_roll_amplitude > 0) || !(pupil_amplitude > 0))
    return makeError(ErrorCode::kInvalidArgument, "rig amplitudes must be positive");
  if (!(min_delta >= 0)) return makeError(ErrorCode::kInvalidArgument, "min_delta must be >= 0");
  return shape.check();
}

Status RigShape::check() const {
  for (float f : {lip_middle_radius, lip_midpoint_radius, lip_corner_radius, chin_radius,
                  brow_radius, cheek_radius, nostril_radius, nose_radius, eye_radius})
    if (!(f > 0)) return makeError(ErrorCode::kInvalidArgument, "rig influence radii must be > 0");
  for (float f : {lip_vertical, lip_corner_vertical, brow_vertical, head_pivot_below_chin,
                  head_pivot_behind_jaw, jaw_pivot_ahead_of_ears, jaw_pivot_behind_chin})
    if (!(f >= 0) || !std::isfinite(f))
      return makeError(ErrorCode::kInvalidArgument,
                       "rig vertical falloffs and pivot offsets must be >= 0");
  return Status::success();
}

const MorphTarget* FaceRig::target(int fap) const {
  for (const MorphTarget& t : targets)
    if (t.fap == fap) return &t;
  return nullptr;
}

const NodeChannel* FaceRig::channel(int fap) const {
  for (const NodeChannel& c : channels)
    if (c.fap == fap) return &c;
  return nullptr;
}

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kPi = 3.14159265358979f;

// Raised-cosine falloff: 1 at t = 0, 0 from t = 1 on, smooth (zero slope) at both ends.
float falloff(float t) {
  if (t <= 0) return 1.0f;
  if (t >= 1) return 0.0f;
  return 0.5f * (1.0f + std::cos(kPi * t));
}

// Everything the per-FAP builders need, computed once.
struct Ctx {
  const TemplateHead& templ;
  std::span<const Vec3f> p;  // fitted positions, #V
  std::vector<std::vector<int>> ring;
  std::vector<uint8_t> skin;  // #V: 1 for vertices of the part "skin"
  const RigOptions& opt;
  FaceRig& rig;

  const std::vector<int>* region(const std::string& name) const {
    auto it = templ.regions.find(name);
    return it == templ.regions.end() ? nullptr : &it->second;
  }
  const FeaturePoint* feature(const std::string& fdp) const {
    return templ.findFeature("fdp." + fdp);
  }
  bool pointOf(const std::string& fdp, Vec3f* out) const {
    const Landmark3D* l = findLandmark(rig.fdp, "fdp." + fdp);
    if (l) *out = l->position;
    return l != nullptr;
  }
};

// Multi-source Dijkstra over mesh edges restricted to `allowed`, stopping at `limit`. Returns
// per vertex the graph distance (inf when unreachable) and, in *source, the index of the
// nearest source. Falloffs use the straight distance to that source instead of the graph
// distance: graph paths zig-zag along the triangulation, which would make mirrored FAPs differ
// on a mirrored mesh whose diagonals do not mirror.
std::vector<float> geodesic(const Ctx& c, const std::vector<std::pair<int, float>>& sources,
                            const std::vector<uint8_t>& allowed, float limit,
                            std::vector<int>* source = nullptr) {
  std::vector<float> d(c.p.size(), kInf);
  std::vector<int> src(c.p.size(), -1);
  using Item = std::pair<float, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  for (size_t k = 0; k < sources.size(); ++k) {
    const auto [v, d0] = sources[k];
    if (allowed[size_t(v)] && d0 < d[size_t(v)]) {
      d[size_t(v)] = d0;
      src[size_t(v)] = int(k);
      q.push({d0, v});
    }
  }
  while (!q.empty()) {
    auto [dv, v] = q.top();
    q.pop();
    if (dv > d[size_t(v)] || dv > limit) continue;
    for (int n : c.ring[size_t(v)]) {
      if (!allowed[size_t(n)]) continue;
      const float nd = dv + (c.p[size_t(n)] - c.p[size_t(v)]).norm();
      if (nd < d[size_t(n)]) {
        d[size_t(n)] = nd;
        src[size_t(n)] = src[size_t(v)];
        q.push({nd, n});
      }
    }
  }
  if (source) *source = std::move(src);
  return d;
}

std::vector<uint8_t> maskOf(size_t n, const std::vector<int>& verts) {
  std::vector<uint8_t> m(n, 0);
  for (int v : verts) m[size_t(v)] = 1;
  return m;
}

// The skin vertices minus the named regions.
std::vector<uint8_t> skinExcept(const Ctx& c, std::initializer_list<const char*> exclude) {
  std::vector<uint8_t> m = c.skin;
  for (const char* r : exclude)
    if (const auto* reg = c.region(r))
      for (int v : *reg) m[size_t(v)] = 0;
  return m;
}

// Sources for a geodesic from a surface point: its triangle corners at their distance.
std::vector<std::pair<int, float>> pointSources(const Ctx& c, const FeaturePoint& f,
                                                const Vec3f& at) {
  std::vector<std::pair<int, float>> s;
  for (int k = 0; k < 3; ++k)
    if (f.point.vertices[k] >= 0)
      s.push_back({f.point.vertices[k], (c.p[size_t(f.point.vertices[k])] - at).norm()});
  return s;
}

void addTarget(Ctx& c, int fap, float amplitude, RigMesh mesh, const std::vector<Vec3f>& delta) {
  MorphTarget t;
  t.fap = fap;
  t.name = std::string(fapInfo(fap).name);
  t.amplitude = amplitude;
  t.mesh = mesh;
  for (size_t v = 0; v < delta.size(); ++v)
    if (delta[v].norm() > c.opt.min_delta) {
      t.vertices.push_back(int(v));
      t.deltas.push_back(delta[v]);
    }
  if (t.vertices.empty()) {
    c.rig.skipped.push_back({fap, "the deformation moves no vertex on this mesh"});
    return;
  }
  c.rig.targets.push_back(std::move(t));
}

// Weights of a point-centred FAP: geodesic falloff from the FDP point within `allowed`, times
// a vertical falloff (ry > 0) that keeps lip motions from reaching the nose or chin.
std::vector<float> pointWeights(const Ctx& c, const FeaturePoint& f, const Vec3f& at,
                                const std::vector<uint8_t>& allowed, float radius, float ry) {
  std::vector<float> w(c.p.size(), 0.0f);
  // Reachable along the surface within 2 radii (no jumping across the mouth or onto the
  // other lid), weighted by the straight distance.
  const auto d = geodesic(c, pointSources(c, f, at), allowed, 2.0f * radius);
  for (size_t v = 0; v < w.size(); ++v) {
    if (!(d[v] < 2.0f * radius)) continue;
    w[v] = falloff((c.p[v] - at).norm() / radius);
    if (ry > 0) w[v] *= falloff(std::fabs(c.p[v].y() - at.y()) / ry);
  }
  return w;
}

// Weights that are 1 on `core` and fall off over `margin` into `allowed` around it.
std::vector<float> coreWeights(const Ctx& c, const std::vector<int>& core,
                               const std::vector<uint8_t>& allowed, float margin) {
  std::vector<float> w(c.p.size(), 0.0f);
  std::vector<std::pair<int, float>> src;
  std::vector<uint8_t> allowed_plus = allowed;
  for (int v : core) {
    src.push_back({v, 0.0f});
    allowed_plus[size_t(v)] = 1;
  }
  std::vector<int> nearest;
  const auto d = geodesic(c, src, allowed_plus, 2.0f * margin, &nearest);
  for (size_t v = 0; v < w.size(); ++v)
    if (d[v] < 2.0f * margin)
      w[v] = falloff((c.p[v] - c.p[size_t(src[size_t(nearest[v])].first)]).norm() / margin);
  return w;
}

bool hasSymmetry(const Ctx& c) { return c.templ.symmetry.size() == c.p.size(); }

// w'[v] = w[mirror(v)]: the weights of the mirrored FAP.
std::vector<float> mirrored(const Ctx& c, const std::vector<float>& w) {
  std::vector<float> m(w.size());
  for (size_t v = 0; v < w.size(); ++v) m[v] = w[size_t(c.templ.symmetry[v])];
  return m;
}

// The left partner of a right-side FAP ("close_t_r_eyelid" -> 20 -> 19), or 0.
int leftPartner(int fap) {
  std::string n(fapInfo(fap).name);
  if (auto p = n.find("_r_"); p != std::string::npos)
    n.replace(p, 3, "_l_");
  else if (p = n.find("_rm"); p != std::string::npos)
    n.replace(p, 3, "_lm");
  else
    return 0;
  return fapNumber(n).value_or(0);
}

std::vector<Vec3f> translate(const std::vector<float>& w, const Vec3f& offset) {
  std::vector<Vec3f> d(w.size(), Vec3f::Zero());
  for (size_t v = 0; v < w.size(); ++v) d[v] = w[v] * offset;
  return d;
}

// Rotation deltas about `axis` through `pivot` by `angle`, scaled per vertex by w.
std::vector<Vec3f> rotate(const Ctx& c, const std::vector<float>& w, const Vec3f& pivot,
                          const Vec3f& axis, float angle) {
  std::vector<Vec3f> d(w.size(), Vec3f::Zero());
  const Eigen::AngleAxisf r(angle, axis.normalized());
  for (size_t v = 0; v < w.size(); ++v)
    if (w[v] > 0) d[v] = w[v] * (r * (c.p[v] - pivot) + pivot - c.p[v]);
  return d;
}

// Angle about +X (through pivot) that lowers `point` by |dy|. A positive angle lowers a point
// in front of the pivot until it hangs straight below it; the search stays in that range and
// returns its end when |dy| is out of reach.
float angleForDrop(const Vec3f& point, const Vec3f& pivot, float dy) {
  const Vec3f r = point - pivot;
  auto drop = [&](float a) { return r.y() * std::cos(a) - r.z() * std::sin(a) - r.y(); };
  float lo = 0, hi = std::atan2(r.z(), -r.y());
  if (!(hi > 0)) return 0.0f;
  const float target = -std::fabs(dy);
  for (int i = 0; i < 60; ++i) {
    const float mid = 0.5f * (lo + hi);
    (drop(mid) > target ? lo : hi) = mid;
  }
  return 0.5f * (lo + hi);
}

// Least-squares sphere through a part's vertices: centre and radius.
bool fitSphere(std::span<const Vec3f> p, const std::vector<int>& verts, Vec3f* centre,
               float* radius) {
  if (verts.size() < 4) return false;
  Eigen::MatrixXf a(verts.size(), 4);
  Eigen::VectorXf b(verts.size());
  for (size_t i = 0; i < verts.size(); ++i) {
    const Vec3f& x = p[size_t(verts[i])];
    a.row(Eigen::Index(i)) << 2 * x.x(), 2 * x.y(), 2 * x.z(), 1;
    b(Eigen::Index(i)) = x.squaredNorm();
  }
  const Eigen::Vector4f s = a.colPivHouseholderQr().solve(b);
  *centre = s.head<3>();
  const float r2 = s(3) + centre->squaredNorm();
  if (!(r2 > 0)) return false;
  *radius = std::sqrt(r2);
  return true;
}

// ---- per-FAP builders ------------------------------------------------------------------

void buildTranslation(Ctx& c, int fap, const std::vector<uint8_t>& allowed, float radius, float ry,
                      Vec3f dir = Vec3f::Zero()) {
  const FapInfo& info = fapInfo(fap);
  const FeaturePoint* f = c.feature(std::string(info.fdp));
  Vec3f at;
  if (!f || !c.pointOf(std::string(info.fdp), &at)) {
    c.rig.skipped.push_back({fap, "the head has no FDP point " + std::string(info.fdp)});
    return;
  }
  if (dir.isZero()) dir = directionVector(info.direction);
  const float amp = c.opt.translation_amplitude;
  // Right-side weights mirror the left ones and midline weights are made symmetric, so the
  // rig is exactly symmetric on a symmetric head (the mesh's diagonals need not be).
  std::vector<float> w;
  const int partner = leftPartner(fap);
  const FeaturePoint* pf = partner ? c.feature(std::string(fapInfo(partner).fdp)) : nullptr;
  Vec3f pat;
  if (hasSymmetry(c) && pf && c.pointOf(std::string(fapInfo(partner).fdp), &pat)) {
    w = mirrored(c, pointWeights(c, *pf, pat, allowed, radius, ry));
  } else {
    w = pointWeights(c, *f, at, allowed, radius, ry);
    if (hasSymmetry(c) && std::fabs(at.x()) < 0.02f * c.rig.fapu.es0) {
      const auto m = mirrored(c, w);
      for (size_t v = 0; v < w.size(); ++v) w[v] = 0.5f * (w[v] + m[v]);
    }
  }
  addTarget(c, fap, amp, RigMesh::kFace, translate(w, dir * c.rig.fapu.amount(fap, amp)));
}

std::vector<float> jawWeights(const Ctx& c, bool* ok) {
  const auto* jaw = c.region("jaw");
  *ok = jaw != nullptr;
  if (!jaw) return {};
  std::vector<int> core = *jaw;
  if (const auto* ll = c.region("lips_lower")) core.insert(core.end(), ll->begin(), ll->end());
  for (const char* part : {"teeth_lower", "tongue"}) {
    const auto pv = c.templ.mesh.partVertices(part);
    core.insert(core.end(), pv.begin(), pv.end());
  }
  // The floor of the mouth cavity goes with the jaw; its roof stays.
  Vec3f t, b;
  if (c.pointOf("2.2", &t) && c.pointOf("2.3", &b)) {
    const float mouth_y = 0.5f * (t.y() + b.y());
    for (int v : c.templ.mesh.partVertices("mouth_cavity"))
      if (c.p[size_t(v)].y() < mouth_y) core.push_back(v);
  }
  // Vertices of the upper lip (corners the annotation puts in both lips, inner-lip vertices of
  // the mouth cavity) stay with the upper lip.
  if (const auto* ul = c.region("lips_upper")) {
    const auto upper = maskOf(c.p.size(), *ul);
    core.erase(
        std::remove_if(core.begin(), core.end(), [&](int v) { return upper[size_t(v)] != 0; }),
        core.end());
  }
  std::vector<uint8_t> allowed =
      skinExcept(c, {"lips_upper", "nose", "eyelid_upper_l", "eyelid_upper_r", "eyelid_lower_l",
                     "eyelid_lower_r"});
  for (int v : c.templ.mesh.partVertices("mouth_cavity")) allowed[size_t(v)] = 1;
  auto w = coreWeights(c, core, allowed, 0.6f * c.rig.fapu.mns0);
  if (hasSymmetry(c)) {
    const auto m = mirrored(c, w);
    for (size_t v = 0; v < w.size(); ++v) w[v] = 0.5f * (w[v] + m[v]);
  }
  // Region annotations need not be exactly symmetric: the upper lip stays put regardless.
  if (const auto* ul = c.region("lips_upper"))
    for (int v : *ul) w[size_t(v)] = 0.0f;
  return w;
}

void buildJaw(Ctx& c) {
  bool ok = false;
  const auto w = jawWeights(c, &ok);
  Vec3f chin;
  if (!ok || !c.pointOf("2.1", &chin)) {
    for (int fap : {3, 14, 15})
      c.rig.skipped.push_back({fap, "the head has no jaw region or no FDP point 2.1"});
    return;
  }
  const float amp = c.opt.translation_amplitude;
  // A linear morph can only follow a rotation's chord, so the target is the rotation for a
  // quarter of the amplitude, scaled by 4: the jaw's arc is exact near rest and the chin
  // drops exactly one MNS0 at weight 1 even where a pure hinge could not reach that far.
  constexpr float kLinear = 4.0f;
  const float angle = angleForDrop(chin, c.rig.jaw_pivot, c.rig.fapu.amount(3, amp) / kLinear);
  auto open = rotate(c, w, c.rig.jaw_pivot, Vec3f::UnitX(), angle);
  for (Vec3f& d : open) d *= kLinear;
  addTarget(c, 3, amp, RigMesh::kFace, open);
  addTarget(c, 14, amp, RigMesh::kFace, translate(w, Vec3f::UnitZ() * c.rig.fapu.amount(14, amp)));
  addTarget(c, 15, amp, RigMesh::kFace, translate(w, -Vec3f::UnitX() * c.rig.fapu.amount(15, amp)));
}

void buildLid(Ctx& c, int fap, bool upper, bool left) {
  const FapInfo& info = fapInfo(fap);
  const std::string region =
      std::string(upper ? "eyelid_upper_" : "eyelid_lower_") + (left ? "l" : "r");
  const std::string other =
      std::string(upper ? "eyelid_lower_" : "eyelid_upper_") + (left ? "l" : "r");
  const auto* reg = c.region(region);
  const FeaturePoint* f = c.feature(std::string(info.fdp));
  Vec3f at;
  if (!reg || !f || !c.pointOf(std::string(info.fdp), &at)) {
    c.rig.skipped.push_back(
        {fap, "the head has no region " + region + " or FDP point " + std::string(info.fdp)});
    return;
  }
  const Vec3f centre = left ? c.rig.eye_center_l : c.rig.eye_center_r;
  const float irisd = c.rig.fapu.irisd0;
  // The lid moves within its region (weight 1 at the FDP point, fading towards the eye
  // corners) and drags a thin band of skin above/below it.
  auto lidWeights = [&](const std::string& lid, const std::string& opposite, const FeaturePoint& fp,
                        const Vec3f& fat) {
    std::vector<uint8_t> allowed = skinExcept(c, {opposite.c_str(), "eye_l", "eye_r"});
    auto w = pointWeights(c, fp, fat, allowed, 2.2f * irisd, 0.0f);
    const auto band = coreWeights(c, *c.region(lid), allowed, 0.5f * irisd);
    for (size_t v = 0; v < w.size(); ++v) w[v] *= band[v];
    return w;
  };
  std::vector<float> w;
  const int partner = left ? 0 : leftPartner(fap);
  const std::string lreg = region.substr(0, region.size() - 1) + "l";
  const std::string lother = other.substr(0, other.size() - 1) + "l";
  const FeaturePoint* pf = partner ? c.feature(std::string(fapInfo(partner).fdp)) : nullptr;
  Vec3f pat;
  if (partner && hasSymmetry(c) && pf && c.region(lreg) &&
      c.pointOf(std::string(fapInfo(partner).fdp), &pat))
    w = mirrored(c, lidWeights(lreg, lother, *pf, pat));
  else
    w = lidWeights(region, other, *f, at);
  const float amp = c.opt.translation_amplitude;
  const float drop = c.rig.fapu.amount(fap, amp);
  // Rotating about the eyeball centre keeps the lid on the eyeball as it closes.
  float angle = angleForDrop(at, centre, drop);
  if (!upper) angle = -angleForDrop(Vec3f(at.x(), 2 * centre.y() - at.y(), at.z()), centre, drop);
  auto d = rotate(c, w, centre, Vec3f::UnitX(), angle);
  // Partly weighted vertices turn by less and would cut the chord into the eyeball: keep every
  // lid vertex at its own distance from the eyeball centre.
  for (size_t v = 0; v < d.size(); ++v) {
    if (d[v].isZero()) continue;
    const Vec3f p0 = c.p[v] - centre, p1 = p0 + d[v];
    if (p1.norm() > 1e-9f) d[v] = p1 * (p0.norm() / p1.norm()) - p0;
  }
  addTarget(c, fap, amp, RigMesh::kFace, d);
}

void buildPupil(Ctx& c, int fap, bool left) {
  const auto& verts = left ? c.rig.eye_vertices_l : c.rig.eye_vertices_r;
  if (verts.empty() || !(c.rig.eye_radius > 0)) {
    c.rig.skipped.push_back({fap, "the head has no eyeball part"});
    return;
  }
  const Vec3f centre = left ? c.rig.eye_center_l : c.rig.eye_center_r;
  Vec3f gaze = Vec3f::UnitZ(), pupil;
  if (c.pointOf(left ? "3.5" : "3.6", &pupil) && (pupil - centre).norm() > 1e-6f)
    gaze = (pupil - centre).normalized();
  const float r = c.rig.eye_radius;
  const float iris = std::asin(std::min(1.0f, 0.5f * c.rig.fapu.irisd0 / r));
  const float pup = iris / 3.0f;  // neutral pupil: a third of the iris diameter
  const float amp = c.opt.pupil_amplitude;
  const float grow = 0.5f * c.rig.fapu.amount(fap, amp) / r;  // pupil radius growth, radians
  std::vector<Vec3f> d(c.p.size(), Vec3f::Zero());
  for (int v : verts) {
    const Vec3f x = c.p[size_t(v)] - centre;
    if (x.norm() < 1e-9f) continue;
    const float a = std::acos(std::clamp(x.normalized().dot(gaze), -1.0f, 1.0f));
    if (a >= iris || a < 1e-6f) continue;
    const float h = a < pup ? a / pup : (iris - a) / (iris - pup);
    const Vec3f axis = gaze.cross(x);
    if (axis.norm() < 1e-9f) continue;
    d[size_t(v)] = Eigen::AngleAxisf(grow * h, axis.normalized()) * x - x;
  }
  addTarget(c, fap, amp, left ? RigMesh::kEyeL : RigMesh::kEyeR, d);
}

void buildTongue(Ctx& c) {
  const auto tongue = c.templ.mesh.partVertices("tongue");
  if (tongue.size() < 4) {
    for (int fap : {43, 44, 45, 46, 47}) c.rig.skipped.push_back({fap, "the head has no tongue"});
    return;
  }
  std::vector<uint8_t> allowed = maskOf(c.p.size(), tongue);
  Vec3f tip = c.p[size_t(tongue[0])], centroid = Vec3f::Zero();
  int tip_v = tongue[0];
  float xmin = kInf, xmax = -kInf, zmin = kInf;
  for (int v : tongue) {
    const Vec3f& x = c.p[size_t(v)];
    centroid += x;
    if (x.z() > tip.z()) tip = x, tip_v = v;
    xmin = std::min(xmin, x.x()), xmax = std::max(xmax, x.x()), zmin = std::min(zmin, x.z());
  }
  centroid /= float(tongue.size());
  const float length = tip.z() - zmin;
  // FDP 6.1 (tip) and 6.2 (body) when annotated, else from the tongue's own geometry.
  FeaturePoint tipf{"fdp.6.1", SurfacePoint{Vec3i(tip_v, -1, -1), Vec3f(1, 0, 0)}};
  if (const FeaturePoint* f = c.feature("6.1")) {
    tipf = *f;
    c.pointOf("6.1", &tip);
  }
  const float amp = c.opt.translation_amplitude;
  const auto wt = pointWeights(c, tipf, tip, allowed, 0.8f * length, 0.0f);
  addTarget(c, 43, amp, RigMesh::kFace,
            translate(wt, -Vec3f::UnitX() * c.rig.fapu.amount(43, amp)));
  addTarget(c, 44, amp, RigMesh::kFace, translate(wt, Vec3f::UnitY() * c.rig.fapu.amount(44, amp)));
  addTarget(c, 45, amp, RigMesh::kFace, translate(wt, Vec3f::UnitZ() * c.rig.fapu.amount(45, amp)));
  // Body: nearest tongue vertex to the centroid.
  int body_v = tongue[0];
  for (int v : tongue)
    if ((c.p[size_t(v)] - centroid).norm() < (c.p[size_t(body_v)] - centroid).norm()) body_v = v;
  FeaturePoint bodyf{"fdp.6.2", SurfacePoint{Vec3i(body_v, -1, -1), Vec3f(1, 0, 0)}};
  const auto wb = pointWeights(c, bodyf, c.p[size_t(body_v)], allowed, 0.7f * length, 0.0f);
  addTarget(c, 46, amp, RigMesh::kFace, translate(wb, Vec3f::UnitY() * c.rig.fapu.amount(46, amp)));
  // Roll: each half turns up about the tongue's long axis, more towards its sides.
  const float half = std::max(1e-6f, 0.5f * (xmax - xmin));
  const float mid = 0.5f * (xmax + xmin);
  const float angle = c.opt.tongue_roll_amplitude * kAngleUnit;
  std::vector<Vec3f> d(c.p.size(), Vec3f::Zero());
  for (int v : tongue) {
    const Vec3f x = c.p[size_t(v)] - Vec3f(mid, centroid.y(), 0);
    const float s = std::clamp(x.x() / half, -1.0f, 1.0f);
    const Vec3f local(x.x(), x.y(), 0);
    const Eigen::AngleAxisf r((s >= 0 ? 1.0f : -1.0f) * angle * std::fabs(s), Vec3f::UnitZ());
    d[size_t(v)] = r * local - local;
  }
  addTarget(c, 47, c.opt.tongue_roll_amplitude, RigMesh::kFace, d);
}

void buildEars(Ctx& c) {
  for (int fap : {65, 66, 67, 68}) {
    const bool left = fap == 65 || fap == 67;
    const auto* ear = c.region(left ? "ear_l" : "ear_r");
    if (!ear) {
      c.rig.skipped.push_back({fap, "the head has no ear region"});
      continue;
    }
    const auto* ear_l = c.region("ear_l");
    const auto w = !left && ear_l && hasSymmetry(c)
                       ? mirrored(c, coreWeights(c, *ear_l, c.skin, 0.3f * c.rig.fapu.ens0))
                       : coreWeights(c, *ear, c.skin, 0.3f * c.rig.fapu.ens0);
    const float amp = c.opt.translation_amplitude;
    addTarget(c, fap, amp, RigMesh::kFace,
              translate(w, directionVector(fapInfo(fap).direction) * c.rig.fapu.amount(fap, amp)));
  }
}

Vec3f estimateJawPivot(const Ctx& c) {
  Vec3f chin(0, 0, 0), nose(0, 0, 0);
  c.pointOf("2.1", &chin);
  c.pointOf("9.15", &nose);
  // The hinge sits in front of the ears at about the level of the nose bottom.
  Vec3f sum = Vec3f::Zero();
  int n = 0;
  for (const char* id :
       {"10.1", "10.2", "10.3", "10.4", "10.5", "10.6", "10.7", "10.8", "10.9", "10.10"}) {
    Vec3f e;
    if (c.pointOf(id, &e)) sum += e, ++n;
  }
  const RigShape& s = c.opt.shape;
  const float z = n > 0 ? sum.z() / float(n) + s.jaw_pivot_ahead_of_ears * c.rig.fapu.es0
                        : chin.z() - s.jaw_pivot_behind_chin * c.rig.fapu.es0;
  return Vec3f(0, nose.y(), z);
}

// Eyeball centres and radius from the eye parts, else a point behind each pupil.
void placeEyes(Ctx& c) {
  FaceRig& rig = c.rig;
  rig.eye_vertices_l = c.templ.mesh.partVertices("eye_l");
  rig.eye_vertices_r = c.templ.mesh.partVertices("eye_r");
  float rl = 0, rr = 0;
  const bool eyes = fitSphere(c.p, rig.eye_vertices_l, &rig.eye_center_l, &rl) &&
                    fitSphere(c.p, rig.eye_vertices_r, &rig.eye_center_r, &rr);
  if (eyes) {
    rig.eye_radius = 0.5f * (rl + rr);
    return;
  }
  // No eyeball geometry: the lids rotate about a point behind the pupils.
  Vec3f pl, pr;
  c.pointOf("3.5", &pl);
  c.pointOf("3.6", &pr);
  rig.eye_radius = c.opt.shape.eye_radius * rig.fapu.es0;
  rig.eye_center_l = pl - Vec3f(0, 0, rig.eye_radius);
  rig.eye_center_r = pr - Vec3f(0, 0, rig.eye_radius);
}

// The jaw hinge, and the head's pivot at FDP 7.1 or below the chin behind the jaw hinge.
void placePivots(Ctx& c) {
  FaceRig& rig = c.rig;
  rig.jaw_pivot = estimateJawPivot(c);
  if (c.pointOf("7.1", &rig.head_pivot)) return;
  Vec3f chin;
  c.pointOf("2.1", &chin);
  const RigShape& s = c.opt.shape;
  rig.head_pivot = Vec3f(0, chin.y() - s.head_pivot_below_chin * rig.fapu.ens0,
                         rig.jaw_pivot.z() - s.head_pivot_behind_jaw * rig.fapu.es0);
}

// Where a point-centred translation FAP may move the skin, and how far its influence reaches.
struct Influence {
  const std::vector<uint8_t>* allowed = nullptr;  // nullptr: not a translation FAP built here
  float radius = 0;                               // geodesic falloff, m
  float ry = 0;                                   // vertical falloff, m; 0: none
};

// The skin each group of translation FAPs may move.
struct SkinMasks {
  std::vector<uint8_t> upper_lip, lower_lip, lips_both, brow, cheek, nose;
};

SkinMasks skinMasks(const Ctx& c) {
  SkinMasks m;
  m.upper_lip = skinExcept(c, {"lips_lower", "nose"});
  m.lower_lip = skinExcept(c, {"lips_upper"});
  m.lips_both = skinExcept(c, {"nose", "eyelid_lower_l", "eyelid_lower_r"});
  m.brow = skinExcept(c, {"eyelid_upper_l", "eyelid_upper_r", "eyelid_lower_l", "eyelid_lower_r"});
  m.cheek = skinExcept(c, {"lips_upper", "lips_lower", "eyelid_upper_l", "eyelid_upper_r",
                           "eyelid_lower_l", "eyelid_lower_r", "nose"});
  m.nose = skinExcept(c, {"lips_upper", "lips_lower", "eyelid_upper_l", "eyelid_upper_r",
                          "eyelid_lower_l", "eyelid_lower_r"});
  return m;
}

Influence translationInfluence(int fap, const SkinMasks& m, const Fapu& u, const RigShape& s) {
  switch (fap) {
    case 4:
    case 17:
    case 51:  // upper lip middle
      return {&m.upper_lip, s.lip_middle_radius * u.mw0, s.lip_vertical * u.mns0};
    case 8:
    case 9:
    case 55:
    case 56:  // upper lip midpoints
      return {&m.upper_lip, s.lip_midpoint_radius * u.mw0, s.lip_vertical * u.mns0};
    case 5:
    case 16:
    case 52:  // lower lip middle
      return {&m.lower_lip, s.lip_middle_radius * u.mw0, s.lip_vertical * u.mns0};
    case 10:
    case 11:
    case 57:
    case 58:  // lower lip midpoints
      return {&m.lower_lip, s.lip_midpoint_radius * u.mw0, s.lip_vertical * u.mns0};
    case 6:
    case 7:
    case 12:
    case 13:
    case 53:
    case 54:
    case 59:
    case 60:  // corners
      return {&m.lips_both, s.lip_corner_radius * u.mw0, s.lip_corner_vertical * u.mns0};
    case 18:  // chin
      return {&m.lower_lip, s.chin_radius * u.mw0, 0.0f};
    case 31:
    case 32:
    case 33:
    case 34:
    case 35:
    case 36:
    case 37:
    case 38:  // brows
      return {&m.brow, s.brow_radius * u.es0, s.brow_vertical * u.ens0};
    case 39:
    case 40:
    case 41:
    case 42:  // cheeks
      return {&m.cheek, s.cheek_radius * u.es0, 0.0f};
    case 61:
    case 62:  // nostrils
      return {&m.nose, s.nostril_radius * u.ens0, 0.0f};
    case 63:
    case 64:  // nose
      return {&m.nose, s.nose_radius * u.ens0, 0.0f};
    default:
      return {};
  }
}

// FAPs 4..68 on the face, lids and pupils, in FAP order (the skipped list keeps that order).
void buildFaceTargets(Ctx& c) {
  const SkinMasks masks = skinMasks(c);
  for (int fap = 4; fap <= 68; ++fap) {
    if (fap >= 19 && fap <= 22) {  // upper lids 19, 20; lower 21, 22; odd: left
      buildLid(c, fap, fap <= 20, fap % 2 == 1);
    } else if (fap == 29 || fap == 30) {
      buildPupil(c, fap, fap == 29);
    } else {
      const Influence in = translationInfluence(fap, masks, c.rig.fapu, c.opt.shape);
      if (in.allowed) buildTranslation(c, fap, *in.allowed, in.radius, in.ry);
    }
  }
}

// Node channels. Yaw is about +Y (positive turns towards the person's left), pitch about +X
// (positive looks down), roll about +Z (positive tilts to the person's right).
void addNodeChannels(FaceRig& rig) {
  for (auto [fap, node, rot, axis] : {std::tuple{23, RigMesh::kEyeL, true, Vec3f::UnitY().eval()},
                                      {24, RigMesh::kEyeR, true, Vec3f::UnitY().eval()},
                                      {25, RigMesh::kEyeL, true, Vec3f::UnitX().eval()},
                                      {26, RigMesh::kEyeR, true, Vec3f::UnitX().eval()},
                                      {27, RigMesh::kEyeL, false, Vec3f::UnitZ().eval()},
                                      {28, RigMesh::kEyeR, false, Vec3f::UnitZ().eval()},
                                      {48, RigMesh::kFace, true, Vec3f::UnitX().eval()},
                                      {49, RigMesh::kFace, true, Vec3f::UnitY().eval()},
                                      {50, RigMesh::kFace, true, Vec3f::UnitZ().eval()}}) {
    if (node != RigMesh::kFace &&
        (node == RigMesh::kEyeL ? rig.eye_vertices_l : rig.eye_vertices_r).empty()) {
      rig.skipped.push_back({fap, "the head has no eyeball part"});
      continue;
    }
    rig.channels.push_back(NodeChannel{fap, node, rot, axis});
  }
}

}  // namespace

Expected<FaceRig> buildRig(const TemplateHead& templ, const Mesh& fitted,
                           const RigOptions& options) {
  PH_RETURN_IF_ERROR(options.check());
  if (fitted.numVertices() != templ.mesh.numVertices() ||
      fitted.numFaces() != templ.mesh.numFaces())
    return makeError(ErrorCode::kInvalidMesh,
                     "the fitted mesh does not have the template's topology");
  FaceRig rig;
  rig.fdp = templ.fdpPositions(fitted);
  rig.fdp_surface = templ.fdp;
  auto fapu = computeFapu(rig.fdp);
  if (!fapu) return fapu.error();
  rig.fapu = *fapu;

  Ctx c{templ, fitted.positions(), fitted.vertexNeighbors(), {}, options, rig};
  c.skin.assign(c.p.size(), 0);
  for (int v : templ.mesh.partVertices("skin")) c.skin[size_t(v)] = 1;
  placeEyes(c);
  placePivots(c);

  buildJaw(c);
  buildFaceTargets(c);
  buildTongue(c);
  buildEars(c);
  std::sort(rig.targets.begin(), rig.targets.end(),
            [](const MorphTarget& a, const MorphTarget& b) { return a.fap < b.fap; });
  addNodeChannels(rig);
  return rig;
}

Eigen::Quaternionf nodeRotation(const FaceRig& rig, RigMesh node, const FapVector& faps) {
  // Order: yaw (Y), then pitch (X), then roll (Z), applied as q = yaw * pitch * roll.
  Eigen::Quaternionf q = Eigen::Quaternionf::Identity();
  for (int axis_index : {1, 0, 2}) {
    for (const NodeChannel& ch : rig.channels) {
      if (ch.node != node || !ch.rotation) continue;
      if (std::fabs(ch.axis[axis_index]) < 0.5f) continue;
      q = q * Eigen::Quaternionf(Eigen::AngleAxisf(faps[ch.fap] * kAngleUnit, ch.axis));
    }
  }
  return q.normalized();
}

Vec3f nodeTranslation(const FaceRig& rig, RigMesh node, const FapVector& faps) {
  Vec3f t = Vec3f::Zero();
  for (const NodeChannel& ch : rig.channels)
    if (ch.node == node && !ch.rotation) t += ch.axis * rig.fapu.amount(ch.fap, faps[ch.fap]);
  return t;
}

std::vector<Vec3f> posePositions(const FaceRig& rig, std::span<const Vec3f> neutral,
                                 const FapVector& faps) {
  std::vector<Vec3f> p(neutral.begin(), neutral.end());
  for (const MorphTarget& t : rig.targets) {
    const float w = faps[t.fap] / t.amplitude;
    if (w == 0) continue;
    for (size_t k = 0; k < t.vertices.size(); ++k) p[size_t(t.vertices[k])] += w * t.deltas[k];
  }
  for (RigMesh eye : {RigMesh::kEyeL, RigMesh::kEyeR}) {
    const auto& verts = eye == RigMesh::kEyeL ? rig.eye_vertices_l : rig.eye_vertices_r;
    const Vec3f c = eye == RigMesh::kEyeL ? rig.eye_center_l : rig.eye_center_r;
    const Eigen::Quaternionf q = nodeRotation(rig, eye, faps);
    const Vec3f t = nodeTranslation(rig, eye, faps);
    for (int v : verts) p[size_t(v)] = q * (p[size_t(v)] - c) + c + t;
  }
  const Eigen::Quaternionf h = nodeRotation(rig, RigMesh::kFace, faps);
  if (!h.isApprox(Eigen::Quaternionf::Identity()))
    for (Vec3f& x : p) x = h * (x - rig.head_pivot) + rig.head_pivot;
  return p;
}

}  // namespace ph::rig
