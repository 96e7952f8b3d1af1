// Synthetic heads: the deformed template and ICT-FaceKit identity blends, with ground-truth
// landmarks on the mid-sagittal section.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <span>

#include "head/template_head.h"
#include "synth/synth.h"

namespace ph::synth {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// Outer outline of the mid-sagittal section in the (z, y) plane, ordered by angle around a
// centre so that the nose underside and the submental region stay ordered (a max-z-per-row
// envelope would fold them).
struct Outline {
  std::vector<Vec2f> zy;     // #S points (z, y); NaN where a ray hits nothing
  std::vector<float> theta;  // #S angles, radians, 0 = forward (+z), pi/2 = up
};

Outline polarOutline(const std::vector<std::pair<Vec2f, Vec2f>>& segments, const Vec2f& centre,
                     int bins) {
  Outline out;
  out.zy.assign(size_t(bins), Vec2f(NAN, NAN));
  out.theta.resize(size_t(bins));
  std::vector<float> best(size_t(bins), -1.0f);
  for (int b = 0; b < bins; ++b)
    out.theta[size_t(b)] = -kPi + 2.0f * kPi * (b + 0.5f) / float(bins);
  const float step = 2.0f * kPi / float(bins);
  for (const auto& [a0, b0] : segments) {
    const Vec2f a = a0 - centre, b = b0 - centre;
    float ta = std::atan2(a.y(), a.x()), tb = std::atan2(b.y(), b.x());
    float lo = std::min(ta, tb), hi = std::max(ta, tb);
    // A segment crossing the -pi/pi cut spans the short way round.
    const bool wraps = hi - lo > kPi;
    auto visit = [&](float t0, float t1) {
      const int i0 = int(std::floor((t0 + kPi) / step - 0.5f));
      const int i1 = int(std::ceil((t1 + kPi) / step - 0.5f));
      for (int i = i0; i <= i1; ++i) {
        const int bin = ((i % bins) + bins) % bins;
        const float t = out.theta[size_t(bin)];
        const Vec2f dir(std::cos(t), std::sin(t));
        // Solve a + s (b - a) on the ray r * dir.
        const Vec2f e = b - a;
        const float denom = dir.x() * e.y() - dir.y() * e.x();
        if (std::abs(denom) < 1e-12f) continue;
        const float s = (a.y() * dir.x() - a.x() * dir.y()) / denom;
        if (s < -1e-4f || s > 1.0f + 1e-4f) continue;
        const Vec2f p = a + std::clamp(s, 0.0f, 1.0f) * e;
        const float r = p.dot(dir);
        if (r > best[size_t(bin)]) {
          best[size_t(bin)] = r;
          out.zy[size_t(bin)] = p + centre;
        }
      }
    };
    if (wraps) {
      visit(hi, kPi);
      visit(-kPi, lo);
    } else {
      visit(lo, hi);
    }
  }
  return out;
}

bool valid(const Vec2f& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

// Index of the best-scoring valid outline point in the bin range [i0, i1] (wrapping), with
// a predicate; -1 if none.
template <typename Score, typename Pred>
int argBest(const Outline& o, int i0, int i1, Score score, Pred pred) {
  const int n = int(o.zy.size());
  int best = -1;
  float best_score = -INFINITY;
  for (int k = 0, i = i0;; ++k, i = (i + 1) % n) {
    const Vec2f& p = o.zy[size_t(i)];
    if (valid(p) && pred(p)) {
      const float s = score(p);
      if (s > best_score) {
        best_score = s;
        best = i;
      }
    }
    if (i == i1 || k > n) break;
  }
  return best;
}

// Deepest point of the outline between outline indices i0 and i1, measured inwards from the
// chord (towards the head centre).
int deepestBetween(const Outline& o, int i0, int i1, const Vec2f& centre) {
  if (i0 < 0 || i1 < 0) return -1;
  const Vec2f a = o.zy[size_t(i0)], b = o.zy[size_t(i1)];
  Vec2f normal(-(b - a).y(), (b - a).x());
  if (normal.norm() < 1e-9f) return -1;
  normal.normalize();
  if (normal.dot(centre - a) < 0) normal = -normal;  // points inwards
  return argBest(
      o, std::min(i0, i1), std::max(i0, i1), [&](const Vec2f& p) { return normal.dot(p - a); },
      [](const Vec2f&) { return true; });
}

int binOf(const Outline& o, float theta) {
  const int n = int(o.zy.size());
  int b = int(std::floor((theta + kPi) / (2.0f * kPi) * float(n)));
  return ((b % n) + n) % n;
}

}  // namespace

Expected<Landmarks3D> midlineLandmarks(const Mesh& mesh, const std::vector<int>& skin_faces,
                                       const Landmarks3D& ibug) {
  auto ib = [&](int i) -> Vec3f {
    const Landmark3D* l = findLandmark(ibug, ibugId(i));
    return l ? l->position : Vec3f(NAN, NAN, NAN);
  };
  for (int i : {8, 19, 24, 27, 30, 33, 51, 57, 62, 66})
    if (!ib(i).allFinite())
      return makeError(ErrorCode::kInvalidArgument, "missing ibug." + std::to_string(i));
  float x_mid = 0;
  for (int i : {8, 27, 28, 29, 30, 33, 51, 57}) x_mid += ib(i).x() / 8.0f;

  // Section of the skin with the plane x = x_mid: one segment per crossing triangle.
  const auto pos = mesh.positions();
  const auto tris = mesh.triangles();
  std::vector<std::pair<Vec2f, Vec2f>> segments;
  Eigen::AlignedBox2f box;
  for (int f : skin_faces) {
    const Vec3i& t = tris[size_t(f)];
    Vec2f pts[3];
    int n = 0;
    for (int e = 0; e < 3 && n < 3; ++e) {
      const Vec3f& p = pos[size_t(t[e])];
      const Vec3f& q = pos[size_t(t[(e + 1) % 3])];
      const float dp = p.x() - x_mid, dq = q.x() - x_mid;
      if ((dp < 0) != (dq < 0)) {
        const float s = dp / (dp - dq);
        const Vec3f x = p + s * (q - p);
        pts[n++] = Vec2f(x.z(), x.y());
      }
    }
    if (n == 2) {
      segments.emplace_back(pts[0], pts[1]);
      box.extend(pts[0]);
      box.extend(pts[1]);
    }
  }
  if (segments.size() < 20)
    return makeError(ErrorCode::kInvalidMesh, "the mesh has no midline section");

  const Vec3f tip_guess = ib(30);
  // Centre at nose-tip height, halfway between the face and the back of the head.
  const Vec2f centre(0.5f * (box.min().x() + tip_guess.z()), tip_guess.y());
  const Outline o = polarOutline(segments, centre, 3600);
  const int n = int(o.zy.size());
  auto zy = [&](int i) { return o.zy[size_t(i)]; };
  auto angleOf = [&](const Vec2f& p) { return std::atan2(p.y() - centre.y(), p.x() - centre.x()); };
  const int front_lo = binOf(o, -0.47f * kPi), front_hi = binOf(o, 0.47f * kPi);

  const float y8 = ib(8).y(), y27 = ib(27).y(), y33 = ib(33).y(), y51 = ib(51).y(),
              y57 = ib(57).y();
  const float ybrow = 0.5f * (ib(19).y() + ib(24).y());
  const float ystom = 0.5f * (ib(62).y() + ib(66).y());
  auto maxZ = [](const Vec2f& p) { return p.x(); };
  auto minZ = [](const Vec2f& p) { return -p.x(); };
  auto yIn = [](float lo, float hi) {
    return [lo, hi](const Vec2f& p) { return p.y() >= lo && p.y() <= hi; };
  };

  const int tip = argBest(o, front_lo, front_hi, maxZ, yIn(y33 - 0.005f, y27));
  if (tip < 0) return makeError(ErrorCode::kInvalidMesh, "no nose on the midline section");
  const int brow = binOf(o, angleOf(Vec2f(zy(tip).x(), ybrow)));
  const int nasion =
      argBest(o, tip, brow, minZ, yIn(ib(30).y() + 0.4f * (y27 - ib(30).y()), ybrow));
  const float y_nasion = nasion >= 0 ? zy(nasion).y() : y27;
  const int glabella = argBest(o, std::max(nasion, tip), front_hi, maxZ,
                               yIn(y_nasion, ybrow + 0.5f * (ybrow - y_nasion)));
  const int ul = argBest(o, front_lo, tip, maxZ, yIn(ystom + 0.001f, std::max(y33, y51 + 0.002f)));
  const int subnasale = deepestBetween(o, ul, tip, centre);
  const int ll = argBest(o, front_lo, ul, maxZ, yIn(y57 - 0.006f, ystom - 0.001f));
  const int stomion = deepestBetween(o, ll, ul, centre);
  const int pog = argBest(o, front_lo, ll, maxZ, yIn(y8 - 0.005f, y57 - 0.3f * (y57 - y8)));
  const float c25 = std::cos(25.0f * kPi / 180.0f), s25 = std::sin(25.0f * kPi / 180.0f);
  int menton = -1;
  if (pog >= 0) {
    const Vec2f pg = zy(pog);
    menton = argBest(
        o, binOf(o, -0.75f * kPi), pog, [&](const Vec2f& p) { return -p.y() * c25 + p.x() * s25; },
        [&](const Vec2f& p) { return p.y() >= y8 - 0.03f && p.x() >= pg.x() - 0.05f; });
  }
  const int top = argBest(
      o, 0, n - 1, [](const Vec2f& p) { return p.y(); }, [](const Vec2f&) { return true; });
  const int back = argBest(o, binOf(o, 0.5f * kPi), binOf(o, -0.5f * kPi), minZ,
                           [&](const Vec2f& p) { return p.y() >= ib(30).y(); });

  Landmarks3D out;
  auto add = [&](const std::string& id, int i) {
    if (i >= 0) out.push_back({id, Vec3f(x_mid, zy(i).y(), zy(i).x()), 1.0f});
  };
  add(fdpId(9, 3), tip);
  add(profileId("nasion"), nasion);
  add(profileId("glabella"), glabella);
  add(fdpId(8, 1), ul);
  add(profileId("subnasale"), subnasale);
  add(fdpId(8, 2), ll);
  add(profileId("stomion"), stomion);
  add(fdpId(2, 10), pog);
  add(fdpId(2, 1), menton);
  add(fdpId(11, 4), top);
  add(fdpId(11, 6), back);
  if (menton >= 0 && top >= 0) {
    const float h = zy(top).y() - zy(menton).y();
    const float yn = zy(menton).y() - 0.2f * h;
    auto nearY = [&](const Vec2f& p) { return -std::abs(p.y() - yn); };
    auto all = [](const Vec2f&) { return true; };
    const int nf = argBest(o, binOf(o, -0.5f * kPi), menton, nearY, all);
    const int nb = argBest(o, binOf(o, -kPi + 1e-3f), binOf(o, -0.5f * kPi), nearY, all);
    if (nf >= 0 && std::abs(zy(nf).y() - yn) < 0.003f) add(profileId("neck_front"), nf);
    if (nb >= 0 && std::abs(zy(nb).y() - yn) < 0.003f) add(profileId("neck_back"), nb);
  }
  // Mouth corners in projection.
  out.push_back({fdpId(8, 3), ib(54), 1.0f});
  out.push_back({fdpId(8, 4), ib(48), 1.0f});
  return out;
}

namespace {

float headHeight(const Landmarks3D& l) {
  const Landmark3D* top = findLandmark(l, fdpId(11, 4));
  const Landmark3D* men = findLandmark(l, fdpId(2, 1));
  return top && men ? top->position.y() - men->position.y() : 0.0f;
}

// Replaces or appends landmarks by id.
void merge(Landmarks3D* into, const Landmarks3D& from) {
  for (const Landmark3D& l : from) {
    auto it =
        std::find_if(into->begin(), into->end(), [&](const Landmark3D& x) { return x.id == l.id; });
    if (it != into->end())
      *it = l;
    else
      into->push_back(l);
  }
}

}  // namespace

Status DeformOptions::check() const {
  if (num_bumps < 0 || num_bumps > 1000)
    return makeError(ErrorCode::kInvalidArgument, "num_bumps must be 0..1000");
  if (!(bump_amplitude >= 0 && bump_amplitude < 0.05f))
    return makeError(ErrorCode::kInvalidArgument, "bump_amplitude must be in [0, 0.05) m");
  if (!(bump_radius > 0.005f && bump_radius < 0.5f))
    return makeError(ErrorCode::kInvalidArgument, "bump_radius must be in (0.005, 0.5) m");
  if (!(scale_sd >= 0 && scale_sd < 0.2f))
    return makeError(ErrorCode::kInvalidArgument, "scale_sd must be in [0, 0.2)");
  return {};
}

Expected<SynthHead> makeTemplateHead(const TemplateHead& head, const DeformOptions& deform) {
  PH_RETURN_IF_ERROR(deform.check());
  SynthHead out;
  out.source = "template";
  out.mesh = head.mesh;
  if (out.mesh.numVertices() == 0)
    return makeError(ErrorCode::kInvalidMesh, "the template mesh is empty");
  std::mt19937_64 rng(deform.seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  auto positions = out.mesh.positions();
  std::vector<int> skin = out.mesh.partVertices("skin");
  if (skin.empty()) {
    skin.resize(positions.size());
    for (size_t i = 0; i < skin.size(); ++i) skin[i] = int(i);
  }
  Eigen::AlignedBox3f skin_box;
  for (int v : skin) skin_box.extend(positions[size_t(v)]);

  // Bumps: Gaussian RBF offsets centred on random skin vertices, mirrored across x = 0 so the
  // head stays roughly symmetric.
  struct Bump {
    Vec3f centre, offset;
  };
  std::vector<Bump> bumps;
  std::uniform_int_distribution<size_t> pick(0, skin.size() - 1);
  for (int k = 0; k < deform.num_bumps; ++k) {
    const Vec3f c = positions[size_t(skin[pick(rng)])];
    const Vec3f a(normal(rng) * deform.bump_amplitude, normal(rng) * deform.bump_amplitude,
                  normal(rng) * deform.bump_amplitude);
    bumps.push_back({c, a});
    if (deform.symmetric)
      bumps.push_back({Vec3f(-c.x(), c.y(), c.z()), Vec3f(-a.x(), a.y(), a.z())});
  }
  const Vec3f scale(1.0f + normal(rng) * deform.scale_sd, 1.0f + normal(rng) * deform.scale_sd,
                    1.0f + normal(rng) * deform.scale_sd);
  const Vec3f pivot = skin_box.center();
  const float inv2s2 = 1.0f / (2.0f * deform.bump_radius * deform.bump_radius);
  for (Vec3f& p : positions) {
    Vec3f d = Vec3f::Zero();
    for (const Bump& b : bumps) d += b.offset * std::exp(-(p - b.centre).squaredNorm() * inv2s2);
    p = pivot + (p + d - pivot).cwiseProduct(scale);
  }

  // Ground truth: annotated points evaluated on the deformed copy, midline points recomputed.
  Landmarks3D ibug;
  for (const FeaturePoint& f : head.ibug) ibug.push_back({f.id, f.point.position(out.mesh), 1.0f});
  out.landmarks = head.fdpPositions(out.mesh);
  merge(&out.landmarks, ibug);
  auto midline = midlineLandmarks(out.mesh, out.mesh.partFaces("skin"), ibug);
  if (!midline) return midline.error();
  merge(&out.landmarks, *midline);
  out.head_height = headHeight(out.landmarks);

  // Materials.
  out.textures = {head.skin_texture, head.eye_texture};
  const auto& names = out.mesh.partNames();
  for (const std::string& name : names) {
    int tex = -1;
    Vec3f color(0.78f, 0.58f, 0.48f);
    if (name == "skin" && !head.skin_texture.empty()) tex = 0;
    if ((name == "eye_l" || name == "eye_r") && !head.eye_texture.empty()) tex = 1;
    if (name.starts_with("teeth")) color = Vec3f(0.9f, 0.88f, 0.8f);
    if (name == "mouth_cavity") color = Vec3f(0.35f, 0.1f, 0.1f);
    if (name == "tongue") color = Vec3f(0.7f, 0.3f, 0.3f);
    out.part_texture.push_back(tex);
    out.part_colors.push_back(color);
  }
  return out;
}

Expected<IctModel> loadIctModel(const std::filesystem::path& dir, int num_identities) {
  if (num_identities < 0 || num_identities > 100)
    return makeError(ErrorCode::kInvalidArgument, "num_identities must be 0..100");
  IctModel model;
  auto neutral = readMesh(dir / "generic_neutral_mesh.obj");
  if (!neutral) return neutral.error();
  constexpr float kCm = 0.01f;
  for (const Vec3f& p : neutral->positions()) model.neutral.push_back(p * kCm);
  const int nv = int(model.neutral.size());
  for (int k = 0; k < num_identities; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "identity%03d.obj", k);
    auto id = readMesh(dir / name);
    if (!id) return id.error();
    if (id->numVertices() != nv)
      return makeError(ErrorCode::kParseError, std::string(name) + " has a different vertex count");
    std::vector<Vec3f> delta(static_cast<size_t>(nv));
    const auto p = id->positions();
    for (int v = 0; v < nv; ++v) delta[size_t(v)] = p[size_t(v)] * kCm - model.neutral[size_t(v)];
    model.identities.push_back(std::move(delta));
  }
  // Parts by the documented vertex ranges (shared/README.md).
  auto partOf = [](int v) {
    if (v <= 11247) return 0;                // face, head and neck
    if (v <= 13293) return 3;                // mouth socket
    if (v >= 21451 && v <= 23020) return 1;  // eyeball left
    if (v >= 23021 && v <= 24590) return 2;  // eyeball right
    return -1;
  };
  for (const Vec3i& t : neutral->triangles()) {
    const int p0 = partOf(t[0]);
    if (p0 < 0 || partOf(t[1]) != p0 || partOf(t[2]) != p0) continue;
    model.triangles.push_back(t);
    model.triangle_part.push_back(p0);
  }
  std::ifstream in(dir / "vertex_indices.json");
  if (!in)
    return makeError(ErrorCode::kIoError, "cannot open " + (dir / "vertex_indices.json").string());
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    model.ibug_vertices = j.at("idx_to_landmark_verts").get<std::vector<int>>();
  } catch (const std::exception& e) {
    return makeError(ErrorCode::kParseError, std::string("vertex_indices.json: ") + e.what());
  }
  if (model.ibug_vertices.size() != 68)
    return makeError(ErrorCode::kParseError, "expected 68 iBUG vertices");
  for (int v : model.ibug_vertices)
    if (v < 0 || v >= nv) return makeError(ErrorCode::kParseError, "iBUG vertex out of range");
  return model;
}

namespace {

// Brows: skin triangles within a band around the polyline of the iBUG brow points (17..21,
// 22..26; the iBUG brow points run from one end of the brow to the other), 8 mm tall at the
// inner end and 3.5 mm at the tail. Irises (11.8 mm across) and pupils (4 mm) on the eyeballs,
// which look along +z. Part indices: 4 brow, 5 iris, 6 pupil.
void paintFaceDetail(const IctModel& model, std::span<const Vec3f> p, std::vector<int>* part) {
  const auto centroid = [&](const Vec3i& t) {
    return Vec3f((p[size_t(t[0])] + p[size_t(t[1])] + p[size_t(t[2])]) / 3.0f);
  };
  for (int side = 0; side < 2; ++side) {
    std::vector<Vec3f> line;
    for (int i = 0; i < 5; ++i) {
      // Inner end first: 21..17 on one side, 22..26 on the other.
      const int k = side == 0 ? 21 - i : 22 + i;
      line.push_back(p[size_t(model.ibug_vertices[size_t(k)])]);
    }
    float length = 0;
    for (size_t i = 1; i < line.size(); ++i) length += (line[i] - line[i - 1]).norm();
    for (size_t f = 0; f < model.triangles.size(); ++f) {
      if ((*part)[f] != 0) continue;
      const Vec3f c = centroid(model.triangles[f]);
      float best = 1e9f, best_t = 0, walked = 0;
      for (size_t i = 1; i < line.size(); ++i) {
        const Vec3f a = line[i - 1], d = line[i] - a;
        const float len = d.norm();
        const float u = std::clamp((c - a).dot(d) / std::max(1e-12f, len * len), 0.0f, 1.0f);
        const float dist = (a + u * d - c).norm();
        if (dist < best) {
          best = dist;
          best_t = (walked + u * len) / std::max(1e-6f, length);
        }
        walked += len;
      }
      const float half_height = 0.004f + (0.00175f - 0.004f) * best_t;
      if (best < half_height) (*part)[f] = 4;
    }
  }
  for (int eye = 1; eye <= 2; ++eye) {
    Vec3f centre = Vec3f::Zero();
    int n = 0;
    for (size_t f = 0; f < model.triangles.size(); ++f)
      if (model.triangle_part[f] == eye) {
        centre += centroid(model.triangles[f]);
        ++n;
      }
    if (n == 0) continue;
    centre /= float(n);
    for (size_t f = 0; f < model.triangles.size(); ++f) {
      if (model.triangle_part[f] != eye) continue;
      const Vec3f d = centroid(model.triangles[f]) - centre;
      const float off_axis = Vec2f(d.x(), d.y()).norm();
      if (d.z() <= 0) continue;
      if (off_axis < 0.002f)
        (*part)[f] = 6;
      else if (off_axis < 0.0059f)
        (*part)[f] = 5;
    }
  }
}

}  // namespace

Status IctOptions::check() const {
  if (!(weight_sd >= 0 && weight_sd <= 3))
    return makeError(ErrorCode::kInvalidArgument, "weight_sd must be 0..3");
  return {};
}

Expected<SynthHead> makeIctHead(const IctModel& model, const IctOptions& options,
                                std::vector<float>* weights) {
  PH_RETURN_IF_ERROR(options.check());
  if (model.neutral.empty() || model.triangles.empty())
    return makeError(ErrorCode::kInvalidArgument, "the ICT model is empty");
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::vector<float> w(model.identities.size());
  for (float& x : w) x = normal(rng) * options.weight_sd;
  std::vector<Vec3f> p = model.neutral;
  for (size_t k = 0; k < w.size(); ++k)
    for (size_t v = 0; v < p.size(); ++v) p[v] += w[k] * model.identities[k][v];
  if (weights) *weights = w;

  SynthHead out;
  out.source = "ict";
  auto mesh = Mesh::create(p, model.triangles);
  if (!mesh) return mesh.error();
  out.mesh = std::move(*mesh);
  std::vector<int> part = model.triangle_part;
  if (options.face_detail) paintFaceDetail(model, p, &part);
  out.mesh.setFaceParts({"skin", "eye_l", "eye_r", "mouth_cavity", "brow", "iris", "pupil"}, part);
  Vec3f skin = options.skin_color;
  if (options.random_skin_color) {
    std::uniform_real_distribution<float> tone(0.35f, 1.0f);
    skin = skin * tone(rng);
  }
  // Drawn after the skin tone so that heads made before face_detail keep their tones.
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  const Vec3f brow = Vec3f(0.16f, 0.11f, 0.07f) * (0.3f + 0.9f * unit(rng));
  const Vec3f irises[] = {
      {0.30f, 0.18f, 0.08f}, {0.18f, 0.10f, 0.05f}, {0.25f, 0.35f, 0.50f}, {0.28f, 0.32f, 0.18f}};
  const Vec3f iris = irises[std::min(3, int(unit(rng) * 4))];
  out.part_texture = {-1, -1, -1, -1, -1, -1, -1};
  out.part_colors = {skin,
                     Vec3f(0.85f, 0.85f, 0.82f),
                     Vec3f(0.85f, 0.85f, 0.82f),
                     Vec3f(0.3f, 0.08f, 0.08f),
                     brow.cwiseMin(skin * 0.6f),
                     iris,
                     Vec3f(0.03f, 0.03f, 0.03f)};

  Landmarks3D ibug;
  for (int i = 0; i < 68; ++i)
    ibug.push_back({ibugId(i), p[size_t(model.ibug_vertices[size_t(i)])], 1.0f});
  out.landmarks = ibug;
  auto midline = midlineLandmarks(out.mesh, out.mesh.partFaces("skin"), ibug);
  if (!midline) return midline.error();
  merge(&out.landmarks, *midline);
  out.head_height = headHeight(out.landmarks);
  return out;
}

}  // namespace ph::synth
