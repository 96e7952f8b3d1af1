// The dressed person for realistic photos: hair and beard as offset shells over the head's
// skin, and a clothed torso under the neck.
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>

#include "synth/realistic.h"

namespace ph::synth {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

float smoothstep(float x) {
  const float t = std::clamp(x, 0.0f, 1.0f);
  return t * t * (3 - 2 * t);
}

// Geometry being assembled: the head plus the added parts.
struct Scene {
  std::vector<Vec3f> positions;
  std::vector<Vec3i> triangles;
  std::vector<int> parts;
  std::vector<std::string> part_names;
  std::vector<Vec3f> part_colors;

  int addPart(const std::string& name, const Vec3f& color) {
    part_names.push_back(name);
    part_colors.push_back(color);
    return int(part_names.size()) - 1;
  }
};

// Where the head is: the frame the hairline and beard rules are written in.
struct HeadFrame {
  Vec3f centre;  // x of the nose tip, y of the eyes, z midway between nose tip and skull back
  float brow_y = 0, nose_base_y = 0, menton_y = 0, lower_lip_y = 0;
  Vec3f mouth;  // centre of the lips
  float mouth_half_width = 0, mouth_half_height = 0;
};

Expected<HeadFrame> headFrame(const SynthHead& head) {
  const auto at = [&](const std::string& id) -> const Landmark3D* {
    return findLandmark(head.landmarks, id);
  };
  const Landmark3D *tip = at(fdpId(9, 3)), *back = at(fdpId(11, 6)), *men = at(fdpId(2, 1));
  if (!tip || !back || !men || !at(ibugId(67)))
    return makeError(ErrorCode::kInvalidArgument, "the head lacks iBUG or profile landmarks");
  const auto ib = [&](int i) { return at(ibugId(i))->position; };
  HeadFrame f;
  float eye_y = 0;
  for (int i = 36; i <= 47; ++i) eye_y += ib(i).y() / 12;
  for (int i = 17; i <= 26; ++i) f.brow_y += ib(i).y() / 10;
  f.centre = Vec3f(tip->position.x(), eye_y, 0.5f * (tip->position.z() + back->position.z()));
  f.nose_base_y = ib(33).y();
  f.menton_y = men->position.y();
  f.lower_lip_y = ib(57).y();
  f.mouth = 0.25f * (ib(48) + ib(54) + ib(51) + ib(57));
  f.mouth_half_width = 0.5f * (ib(54) - ib(48)).norm() + 0.004f;
  f.mouth_half_height = 0.5f * std::abs(ib(51).y() - ib(57).y()) + 0.003f;
  return f;
}

// Adds an offset shell over the faces `faces` whose three corners have offset >= 0: each
// corner moves radially from `centre` by its offset, the inside is smoothed (hiding ears and
// other small relief) and then kept at least 1.5 mm outside the skin.
void addShell(std::span<const Vec3f> pos, std::span<const Vec3i> tris,
              const std::vector<int>& faces, const std::vector<float>& offset, const Vec3f& centre,
              int smooth_iterations, int part, Scene* out) {
  std::vector<int> index(pos.size(), -1);
  std::vector<int> src;  // new vertex -> head vertex
  std::vector<Vec3i> shell;
  for (int f : faces) {
    const Vec3i t = tris[size_t(f)];
    if (offset[size_t(t[0])] < 0 || offset[size_t(t[1])] < 0 || offset[size_t(t[2])] < 0) continue;
    Vec3i n;
    for (int k = 0; k < 3; ++k) {
      int& i = index[size_t(t[k])];
      if (i < 0) i = int(src.size()), src.push_back(t[k]);
      n[k] = i;
    }
    shell.push_back(n);
  }
  if (shell.empty()) return;
  std::map<std::pair<int, int>, int> edges;
  for (const Vec3i& t : shell)
    for (int k = 0; k < 3; ++k) ++edges[std::minmax(t[k], t[(k + 1) % 3])];
  std::vector<std::vector<int>> nbr(src.size());
  std::vector<char> pinned(src.size(), 0);
  for (const auto& [e, count] : edges) {
    nbr[size_t(e.first)].push_back(e.second);
    nbr[size_t(e.second)].push_back(e.first);
    if (count == 1) pinned[size_t(e.first)] = pinned[size_t(e.second)] = 1;
  }
  std::vector<Vec3f> q(src.size()), dir(src.size());
  for (size_t i = 0; i < src.size(); ++i) {
    const Vec3f p = pos[size_t(src[i])];
    dir[i] = (p - centre).normalized();
    q[i] = p + offset[size_t(src[i])] * dir[i];
  }
  for (int it = 0; it < smooth_iterations; ++it) {
    std::vector<Vec3f> next = q;
    for (size_t i = 0; i < q.size(); ++i) {
      if (pinned[i] || nbr[i].empty()) continue;
      Vec3f mean = Vec3f::Zero();
      for (int j : nbr[i]) mean += q[size_t(j)];
      next[i] = 0.5f * q[i] + 0.5f * mean / float(nbr[i].size());
    }
    q.swap(next);
  }
  const int base = int(out->positions.size());
  for (size_t i = 0; i < q.size(); ++i) {
    const Vec3f p = pos[size_t(src[i])];
    const float least = (p - centre).dot(dir[i]) + std::min(0.0015f, offset[size_t(src[i])]);
    const float s = (q[i] - centre).dot(dir[i]);
    if (s < least) q[i] += (least - s) * dir[i];
    out->positions.push_back(q[i]);
  }
  for (const Vec3i& t : shell) {
    out->triangles.push_back(t + Vec3i::Constant(base));
    out->parts.push_back(part);
  }
}

// Per head vertex: the hair's radial offset (m), -1 below the hairline.
std::vector<float> hairOffsets(std::span<const Vec3f> pos, const HeadFrame& f, const HairStyle& h,
                               uint64_t seed) {
  std::mt19937_64 rng(seed);
  float phase[3];
  for (float& p : phase) p = std::uniform_real_distribution<float>(0, 2 * kPi)(rng);
  const float front = f.brow_y + h.front_above_brows - f.centre.y();
  std::vector<float> out(pos.size(), -1.0f);
  for (size_t v = 0; v < pos.size(); ++v) {
    const Vec3f r = pos[v] - f.centre;
    const float theta = std::atan2(r.x(), r.z());  // 0 at the face, +-pi at the back
    const float u = std::abs(theta) / kPi;
    float line = u < 0.5f ? front + (h.side - front) * smoothstep((u - 0.2f) / 0.3f)
                          : h.side + (h.back - h.side) * smoothstep((u - 0.5f) / 0.5f);
    line += h.wiggle * (std::sin(3 * theta + phase[0]) + 0.6f * std::sin(5 * theta + phase[1]) +
                        0.4f * std::sin(8 * theta + phase[2]));
    const float above = r.y() - line;
    if (above < 0) continue;
    const float up = std::max(0.0f, r.normalized().y());
    out[v] = 0.0015f + smoothstep(above / 0.025f) * h.thickness * (0.55f + 0.45f * up);
  }
  return out;
}

// Per head vertex: the beard's radial offset (m), -1 where the beard does not grow.
std::vector<float> beardOffsets(std::span<const Vec3f> pos, const HeadFrame& f,
                                const BeardStyle& b) {
  std::vector<float> out(pos.size(), -1.0f);
  const float thick = b.kind == BeardStyle::kFull ? b.thickness : 0.0006f;
  const float top_front = b.moustache ? f.nose_base_y - 0.004f : f.lower_lip_y - 0.004f;
  const float top_side = f.centre.y() - 0.012f;  // sideburns
  const float bottom = f.menton_y - 0.03f;
  for (size_t v = 0; v < pos.size(); ++v) {
    const Vec3f r = pos[v] - f.centre;
    const float deg = std::abs(std::atan2(r.x(), r.z())) * 180.0f / kPi;
    if (deg > 100.0f) continue;
    const float top = top_front + (top_side - top_front) * smoothstep((deg - 20.0f) / 40.0f);
    const float y = pos[v].y();
    if (y > top || y < bottom) continue;
    if (y < f.menton_y && deg > 70.0f) continue;  // the neck's sides stay bare
    const float mx = (pos[v].x() - f.mouth.x()) / f.mouth_half_width;
    const float my = (y - f.mouth.y()) / f.mouth_half_height;
    if (deg < 40.0f && mx * mx + my * my < 1.0f) continue;  // the lips
    const float w = smoothstep((top - y) / 0.012f) * smoothstep((y - bottom) / 0.015f);
    out[v] = 0.0008f + w * thick;
  }
  return out;
}

// Torso under the neck: rings of superellipses widening from the neck to the shoulders.
void addTorso(std::span<const Vec3f> pos, const std::vector<int>& skin_vertices, const Clothing& c,
              Scene* out) {
  float y_min = 1e9f;
  for (int v : skin_vertices) y_min = std::min(y_min, pos[size_t(v)].y());
  Vec3f neck = Vec3f::Zero();
  int n = 0;
  for (int v : skin_vertices)
    if (pos[size_t(v)].y() < y_min + 0.012f) neck += pos[size_t(v)], ++n;
  neck /= float(std::max(n, 1));
  float radius = 0.03f;
  for (int v : skin_vertices)
    if (pos[size_t(v)].y() < y_min + 0.012f)
      radius = std::max(radius,
                        Vec2f(pos[size_t(v)].x() - neck.x(), pos[size_t(v)].z() - neck.z()).norm());
  const float top = y_min + 0.035f, length = 0.7f, r0 = radius * 1.1f;
  const int rings = 30, around = 56;
  const int body = out->addPart("clothing", c.color);
  const int stripe = out->addPart("clothing_stripe", c.stripe_color);
  const int base = int(out->positions.size());
  for (int k = 0; k < rings; ++k) {
    const float d = length * std::pow(float(k) / float(rings - 1), 1.6f);
    const float s = std::pow(std::sin(std::min(1.0f, d / 0.07f) * kPi / 2), 0.5f);
    const float a = r0 + (c.shoulder_half - r0) * s, b = r0 + (c.chest_half - r0) * s;
    for (int j = 0; j < around; ++j) {
      const float t = 2 * kPi * float(j) / float(around);
      const float ct = std::cos(t), st = std::sin(t);
      const float ex = 2.0f / 2.6f;  // superellipse: boxier than an ellipse
      out->positions.emplace_back(
          neck.x() + a * std::copysign(std::pow(std::abs(st), ex), st), top - d,
          neck.z() + 0.01f * s + b * std::copysign(std::pow(std::abs(ct), ex), ct));
    }
  }
  for (int k = 0; k + 1 < rings; ++k) {
    const int part = c.stripe_period_rings > 0 && (k / c.stripe_period_rings) % 2 ? stripe : body;
    for (int j = 0; j < around; ++j) {
      const int a = base + k * around + j, b = base + k * around + (j + 1) % around;
      out->triangles.emplace_back(a, b + around, b);
      out->triangles.emplace_back(a, a + around, b + around);
      out->parts.insert(out->parts.end(), 2, part);
    }
  }
  if (!c.collar) return;
  // A thick roll around the neck base, like a hood or a polo neck.
  const int collar = out->addPart("collar", c.color * 0.8f);
  const float tube = 0.028f, major = r0 + tube * 0.8f;
  const int cb = int(out->positions.size()), nu = 40, nv = 12;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const float u = 2 * kPi * float(i) / float(nu), w = 2 * kPi * float(j) / float(nv);
      const float rr = major + tube * std::cos(w);
      out->positions.emplace_back(neck.x() + rr * std::sin(u), top - 0.01f + tube * std::sin(w),
                                  neck.z() + rr * std::cos(u));
    }
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const int a = cb + i * nv + j, b = cb + ((i + 1) % nu) * nv + j;
      const int a2 = cb + i * nv + (j + 1) % nv, b2 = cb + ((i + 1) % nu) * nv + (j + 1) % nv;
      out->triangles.emplace_back(a, b, b2);
      out->triangles.emplace_back(a, b2, a2);
      out->parts.insert(out->parts.end(), 2, collar);
    }
}

}  // namespace

Expected<SynthHead> dressHead(const SynthHead& head, const Scenario& s) {
  auto frame = headFrame(head);
  if (!frame) return frame.error();
  const Mesh& m = head.mesh;
  Scene scene;
  scene.positions.assign(m.positions().begin(), m.positions().end());
  scene.triangles.assign(m.triangles().begin(), m.triangles().end());
  scene.parts.assign(m.faceParts().begin(), m.faceParts().end());
  scene.part_names = m.partNames();
  scene.part_colors = head.part_colors;
  scene.part_colors.resize(scene.part_names.size(), Vec3f(0.8f, 0.6f, 0.5f));
  const int brow = m.partIndex("brow");
  const Vec3f skin =
      m.partIndex("skin") >= 0 ? scene.part_colors[size_t(m.partIndex("skin"))] : s.skin_color;
  if (brow >= 0 && s.hair.enabled)
    scene.part_colors[size_t(brow)] = (s.hair.color * 0.9f).cwiseMin(skin * 0.6f);
  const std::vector<int> skin_faces = m.partFaces("skin");
  const auto pos = m.positions();
  if (s.hair.enabled) {
    const int part = scene.addPart("hair", s.hair.color);
    const Vec3f centre = frame->centre + Vec3f(0, 0.02f, 0);
    addShell(pos, m.triangles(), skin_faces, hairOffsets(pos, *frame, s.hair, s.seed), centre, 12,
             part, &scene);
  }
  if (s.beard.kind != BeardStyle::kNone) {
    const Vec3f color =
        s.beard.kind == BeardStyle::kFull ? s.hair.color : 0.55f * skin + 0.45f * s.hair.color;
    const int part = scene.addPart("beard", color);
    const Vec3f centre(frame->centre.x(), frame->mouth.y(), frame->centre.z());
    addShell(pos, m.triangles(), skin_faces, beardOffsets(pos, *frame, s.beard), centre, 4, part,
             &scene);
  }
  addTorso(pos, m.partVertices("skin"), s.clothing, &scene);
  auto mesh = Mesh::create(std::move(scene.positions), std::move(scene.triangles));
  if (!mesh) return mesh.error();
  SynthHead out;
  out.mesh = std::move(*mesh);
  out.mesh.setFaceParts(scene.part_names, scene.parts);
  out.part_texture.assign(scene.part_names.size(), -1);
  out.part_colors = scene.part_colors;
  out.landmarks = head.landmarks;
  out.head_height = head.head_height;
  out.source = head.source;
  return out;
}

std::vector<uint8_t> partLabels(const SynthHead& head) {
  std::vector<uint8_t> out;
  for (const std::string& name : head.mesh.partNames()) {
    uint8_t l = kLabelSkin;
    if (name == "eye_l" || name == "eye_r" || name == "iris" || name == "pupil") l = kLabelEye;
    if (name == "brow") l = kLabelBrow;
    if (name == "hair") l = kLabelHair;
    if (name == "beard") l = kLabelBeard;
    if (name.rfind("clothing", 0) == 0 || name == "collar") l = kLabelClothing;
    out.push_back(l);
  }
  return out;
}

}  // namespace ph::synth
