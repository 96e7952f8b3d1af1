// Plausibility checks of a fitted head (services/internal/plausibility.h).
#include "services/internal/plausibility.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <unordered_map>
#include <utility>

#include "head/shape_model.h"

namespace ph {

Status PlausibilityOptions::check() const {
  const auto bad = [](const char* what) {
    return makeError(ErrorCode::kInvalidArgument, std::string("qa.plausibility: ") + what);
  };
  if (!(conservative_quality >= 0 && conservative_quality <= 1))
    return bad("conservative_quality must be in [0, 1]");
  if (!(conservative_sigma_scale >= 1)) return bad("conservative_sigma_scale must be >= 1");
  if (max_intersecting_faces < 0) return bad("max_intersecting_faces must be >= 0");
  if (!(max_eye_offset > 0) || !(max_mouth_gap > 0)) return bad("eye and mouth bounds must be > 0");
  if (!(min_head_length > 0 && min_head_length < max_head_length) ||
      !(min_head_breadth > 0 && min_head_breadth < max_head_breadth) ||
      !(min_cephalic_index > 0 && min_cephalic_index < max_cephalic_index) ||
      !(min_height_ratio > 0 && min_height_ratio < max_height_ratio))
    return bad("each range needs 0 < min < max");
  return {};
}

namespace services_internal {
namespace {

// Segment pq against triangle abc (Moller-Trumbore), interior crossings only.
bool segmentCrossesTriangle(const Vec3f& p, const Vec3f& q, const Vec3f& a, const Vec3f& b,
                            const Vec3f& c) {
  const Vec3f d = q - p, e1 = b - a, e2 = c - a;
  const Vec3f h = d.cross(e2);
  const float det = e1.dot(h);
  if (std::abs(det) < 1e-18f) return false;  // parallel or coplanar: touching, not crossing
  const float inv = 1.0f / det;
  const Vec3f s = p - a;
  const float u = inv * s.dot(h);
  if (u <= 0.0f || u >= 1.0f) return false;
  const Vec3f qv = s.cross(e1);
  const float v = inv * d.dot(qv);
  if (v <= 0.0f || u + v >= 1.0f) return false;
  const float t = inv * e2.dot(qv);
  return t > 0.0f && t < 1.0f;
}

bool trianglesCross(std::span<const Vec3f> x, const Vec3i& s, const Vec3i& t) {
  for (int k = 0; k < 3; ++k) {
    if (segmentCrossesTriangle(x[s[k]], x[s[(k + 1) % 3]], x[t[0]], x[t[1]], x[t[2]])) return true;
    if (segmentCrossesTriangle(x[t[k]], x[t[(k + 1) % 3]], x[s[0]], x[s[1]], x[s[2]])) return true;
  }
  return false;
}

Vec3f centroid(std::span<const Vec3f> x, const std::vector<int>& vertices) {
  Vec3f c = Vec3f::Zero();
  for (int v : vertices) c += x[size_t(v)];
  return vertices.empty() ? c : Vec3f(c / float(vertices.size()));
}

std::vector<int> joined(const TemplateHead& head, const char* a, const char* b) {
  std::vector<int> v = head.region(a);
  const auto& w = head.region(b);
  v.insert(v.end(), w.begin(), w.end());
  return v;
}

struct Figures {
  Vec3f eye_offset[2];
  float mouth_gap = 0;
  float length = 0, breadth = 0, height = 0;
  float face_departure = 0;
};

// Median distance, along the reference's normals, of the face vertices from the reference's
// after a similarity onto them: how unusual the fitted face is, in the benches' own terms.
float faceDeparture(std::span<const Vec3f> x, const HeadLayout& l) {
  const Eigen::Index n = Eigen::Index(l.face.size());
  if (n < 4) return 0.0f;
  Eigen::Matrix3Xf src(3, n), dst(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    src.col(i) = x[size_t(l.face[size_t(i)])];
    dst.col(i) = l.face_ref[size_t(i)];
  }
  const Eigen::Matrix4f t = Eigen::umeyama(src, dst, true);
  std::vector<float> d(static_cast<size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vec3f y = t.topLeftCorner<3, 3>() * src.col(i) + t.topRightCorner<3, 1>();
    d[size_t(i)] = std::abs(l.face_normal[size_t(i)].dot(y - dst.col(i)));
  }
  std::nth_element(d.begin(), d.begin() + n / 2, d.end());
  return d[size_t(n / 2)];
}

Figures measure(const Mesh& mesh, const HeadLayout& l) {
  const auto x = mesh.positions();
  Figures f;
  float eye_y = 0;
  for (int e = 0; e < 2; ++e) {
    const Vec3f ball = centroid(x, l.eye[e]);
    f.eye_offset[e] = ball - centroid(x, l.lids[e]);
    eye_y += 0.5f * ball.y();
  }
  const float width = (l.mouth_corner[0].position(mesh) - l.mouth_corner[1].position(mesh)).norm();
  f.mouth_gap = width > 0
                    ? (l.lip_inner[0].position(mesh) - l.lip_inner[1].position(mesh)).norm() / width
                    : 0.0f;
  Eigen::AlignedBox3f above, skin;
  const auto tris = mesh.triangles();
  for (int fi : l.skin_faces)
    for (int k = 0; k < 3; ++k) {
      const int v = tris[size_t(fi)][k];
      skin.extend(x[size_t(v)]);
      if (x[size_t(v)].y() >= eye_y && !l.ear[size_t(v)]) above.extend(x[size_t(v)]);
    }
  if (!above.isEmpty()) {
    f.breadth = above.sizes().x();
    f.length = above.sizes().z();
  }
  if (!skin.isEmpty()) f.height = skin.max().y() - l.menton.position(mesh).y();
  f.face_departure = faceDeparture(x, l);
  return f;
}

std::string mm(float metres) {
  char b[32];
  std::snprintf(b, sizeof b, "%.0f mm", 1000.0f * metres);
  return b;
}

}  // namespace

int countIntersectingFaces(const Mesh& mesh, const std::vector<int>& faces) {
  const auto x = mesh.positions();
  const auto tris = mesh.triangles();
  if (faces.empty()) return 0;
  double edge = 0;
  for (int f : faces) edge += (x[tris[f][0]] - x[tris[f][1]]).norm();
  const float cell = std::max(1e-6f, float(2.0 * edge / double(faces.size())));
  // A uniform grid of two mean edge lengths: each face goes into the cells its box touches.
  std::unordered_map<int64_t, std::vector<int>> grid;
  const auto key = [](int64_t i, int64_t j, int64_t k) {
    return ((i & 0x1FFFFF) << 42) | ((j & 0x1FFFFF) << 21) | (k & 0x1FFFFF);
  };
  for (int f : faces) {
    Eigen::AlignedBox3f b;
    for (int k = 0; k < 3; ++k) b.extend(x[tris[f][k]]);
    const Eigen::Vector3i lo = (b.min() / cell).array().floor().cast<int>(),
                          hi = (b.max() / cell).array().floor().cast<int>();
    for (int i = lo.x(); i <= hi.x(); ++i)
      for (int j = lo.y(); j <= hi.y(); ++j)
        for (int k = lo.z(); k <= hi.z(); ++k) grid[key(i, j, k)].push_back(f);
  }
  std::vector<char> hit(size_t(mesh.numFaces()), 0);
  for (const auto& [k, list] : grid)
    for (size_t a = 0; a < list.size(); ++a)
      for (size_t b = a + 1; b < list.size(); ++b) {
        const Vec3i& s = tris[list[a]];
        const Vec3i& t = tris[list[b]];
        bool shared = false;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) shared |= s[i] == t[j];
        if (shared || (hit[list[a]] && hit[list[b]])) continue;
        if (trianglesCross(x, s, t)) hit[list[a]] = hit[list[b]] = 1;
      }
  return int(std::count(hit.begin(), hit.end(), 1));
}

HeadLayout headLayout(const TemplateHead& head, const ShapeModel* model) {
  HeadLayout l;
  const Mesh& m = head.mesh;
  l.ear.assign(size_t(m.numVertices()), 0);
  for (const char* ear : {"ear_l", "ear_r"})
    for (int v : head.region(ear)) l.ear[size_t(v)] = 1;
  std::vector<char> folds(size_t(m.numVertices()), 0);
  for (const char* r : {"eyelid_upper_l", "eyelid_lower_l", "eyelid_upper_r", "eyelid_lower_r",
                        "lips_upper", "lips_lower", "nose", "ear_l", "ear_r", "mouth_cavity"})
    for (int v : head.region(r)) folds[size_t(v)] = 1;
  for (int f : m.partFaces("skin")) {
    const Vec3i& t = m.triangles()[size_t(f)];
    if (!folds[size_t(t[0])] && !folds[size_t(t[1])] && !folds[size_t(t[2])])
      l.skin_faces.push_back(f);
  }
  l.eye[0] = m.partVertices("eye_l");
  l.eye[1] = m.partVertices("eye_r");
  l.lids[0] = joined(head, "eyelid_upper_l", "eyelid_lower_l");
  l.lids[1] = joined(head, "eyelid_upper_r", "eyelid_lower_r");
  const auto ibug = [&](int i) { return head.ibug[size_t(i)].point; };
  l.lip_inner[0] = ibug(62);
  l.lip_inner[1] = ibug(66);
  l.mouth_corner[0] = ibug(48);
  l.mouth_corner[1] = ibug(54);
  l.menton = ibug(8);
  Mesh ref = m;
  if (model && model->numVertices() == m.numVertices()) ref.setPositions(model->neutral);
  // The radius the benches score the face within (bench/realistic.sh, bench/e2e).
  constexpr float kFaceRadius = 0.1f;
  const Vec3f nose = head.ibug[30].point.position(ref);
  const std::vector<Vec3f> normals = ref.vertexNormals();
  for (int v : m.partVertices("skin")) {
    const Vec3f& p = ref.positions()[size_t(v)];
    if ((p - nose).norm() > kFaceRadius) continue;
    l.face.push_back(v);
    l.face_ref.push_back(p);
    l.face_normal.push_back(normals[size_t(v)]);
  }
  const Figures f = measure(ref, l);
  l.eye_offset_ref[0] = f.eye_offset[0];
  l.eye_offset_ref[1] = f.eye_offset[1];
  l.mouth_gap_ref = f.mouth_gap;
  l.intersecting_faces_ref =
      std::max(countIntersectingFaces(m, l.skin_faces), countIntersectingFaces(ref, l.skin_faces));
  return l;
}

PlausibilityCheck checkPlausibility(const Mesh& mesh, const HeadLayout& l,
                                    const PlausibilityOptions& o) {
  PlausibilityCheck out;
  if (!o.enabled || mesh.numVertices() != int(l.ear.size())) return out;
  const Figures f = measure(mesh, l);
  const int crossing = countIntersectingFaces(mesh, l.skin_faces);
  const float eye_off[2] = {(f.eye_offset[0] - l.eye_offset_ref[0]).norm(),
                            (f.eye_offset[1] - l.eye_offset_ref[1]).norm()};
  const float index = f.length > 0 ? f.breadth / f.length : 0.0f;
  const float height_ratio = f.length > 0 ? f.height / f.length : 0.0f;
  out.figures = {{"intersecting_skin_faces", crossing},
                 {"eye_offset_mm", {1000.0f * eye_off[0], 1000.0f * eye_off[1]}},
                 {"mouth_gap", f.mouth_gap},
                 {"head_length_mm", 1000.0f * f.length},
                 {"head_breadth_mm", 1000.0f * f.breadth},
                 {"head_height_mm", 1000.0f * f.height},
                 {"face_departure_mm", 1000.0f * f.face_departure},
                 {"cephalic_index", index},
                 {"height_ratio", height_ratio}};
  const auto fail = [&](const std::string& why) {
    out.ok = false;
    out.reasons.push_back(why);
  };
  if (crossing > l.intersecting_faces_ref + o.max_intersecting_faces)
    fail("self_intersection: " + std::to_string(crossing) + " skin faces cross others");
  for (int e = 0; e < 2; ++e)
    if (eye_off[e] > o.max_eye_offset)
      fail(std::string("eye_socket: the ") + (e == 0 ? "left" : "right") + " eyeball sits " +
           mm(eye_off[e]) + " from its place in the lids");
  if (f.mouth_gap - l.mouth_gap_ref > o.max_mouth_gap)
    fail("mouth_open: the lips part by " + std::to_string(int(std::lround(100 * f.mouth_gap))) +
         "% of the mouth width at rest");
  if (f.length < o.min_head_length || f.length > o.max_head_length)
    fail("cranium: head length " + mm(f.length) + " outside " + mm(o.min_head_length) + " to " +
         mm(o.max_head_length));
  if (f.breadth < o.min_head_breadth || f.breadth > o.max_head_breadth)
    fail("cranium: head breadth " + mm(f.breadth) + " outside " + mm(o.min_head_breadth) + " to " +
         mm(o.max_head_breadth));
  if (index < o.min_cephalic_index || index > o.max_cephalic_index)
    fail("cranium: breadth / length " + std::to_string(index).substr(0, 4) +
         " outside human proportions");
  if (height_ratio < o.min_height_ratio || height_ratio > o.max_height_ratio)
    fail("cranium: height / length " + std::to_string(height_ratio).substr(0, 4) +
         " outside human proportions");
  return out;
}

Expected<PlausibilityCheck> keepPlausible(FitResult* fit, const ModelFitResult* stage1,
                                          const ConservativeFit& conservative,
                                          const HeadLayout& layout, const PlausibilityOptions& o) {
  PlausibilityCheck fitted = checkPlausibility(fit->mesh, layout, o);
  if (fitted.ok) return fitted;
  std::string why;
  for (const std::string& r : fitted.reasons) why += (why.empty() ? "" : "; ") + r;
  if (!o.conservative_fallback)
    return makeError(ErrorCode::kImplausibleHead, "the fitted head is implausible: " + why);
  const size_t n = size_t(fit->mesh.numVertices());
  const auto accept = [&](PlausibilityCheck c, const char* name) {
    c.fallback = name;
    c.fitted_reasons = fitted.reasons;
    c.fitted_figures = fitted.figures;
    return c;
  };
  const auto tryShape = [&](std::span<const Vec3f> x) -> std::optional<PlausibilityCheck> {
    Mesh m = fit->mesh;
    m.setPositions(x);
    PlausibilityCheck c = checkPlausibility(m, layout, o);
    if (!c.ok) return std::nullopt;
    fit->mesh = std::move(m);
    return c;
  };
  const auto pos = fit->mesh.positions();
  if (stage1 && stage1->neutral.size() == n &&
      !std::equal(pos.begin(), pos.end(), stage1->neutral.begin()))
    if (auto c = tryShape(stage1->neutral)) return accept(std::move(*c), "stage1_neutral");
  if (conservative) {
    auto mean = conservative();
    if (mean && size_t(mean->mesh.numVertices()) == n) {
      PlausibilityCheck c = checkPlausibility(mean->mesh, layout, o);
      if (c.ok) {
        *fit = std::move(*mean);
        return accept(std::move(c), "model_mean");
      }
    }
  }
  const std::span<const Vec3f> global = std::as_const(fit->global_mesh).positions();
  if (global.size() == n && !std::equal(pos.begin(), pos.end(), global.begin()))
    if (auto c = tryShape(global)) return accept(std::move(*c), "global_fit");
  return makeError(ErrorCode::kImplausibleHead,
                   "the fitted head is implausible (" + why + ") and so is every conservative fit");
}

}  // namespace services_internal
}  // namespace ph
