#pragma once
// ICT-FaceKit helpers for the accuracy benches (e2e, realistic): ICT-FaceKit's full model from
// shapes.f32 (all 100 identity modes and the expression shapes), the error against a person's
// true face, and the error of ICT's own generic neutral, unfitted, against a person.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "bench/common/surface_error.h"
#include "core/mesh.h"
#include "synth/synth.h"

namespace ph::e2e {

constexpr int kNarrowFaceLast = 6705;  // ICT vertices 0..6705: the narrow face area

// Replaces model->identities by shapes.f32's 100 identity modes (metres) and returns the
// expressions the out-of-model photos show, each with its largest random weight.
inline bool addAllIctShapes(const std::filesystem::path& dir, synth::IctModel* model,
                            std::vector<std::pair<std::vector<Vec3f>, float>>* expressions,
                            std::vector<std::string>* expression_names = nullptr) {
  std::ifstream js(dir / "shapes.json");
  std::ifstream in(dir / "shapes.f32", std::ios::binary);
  if (!js || !in) return false;
  const auto meta = nlohmann::json::parse(js, nullptr, false);
  if (meta.is_discarded()) return false;
  const auto names = meta["shapes"].get<std::vector<std::string>>();
  const size_t nv = model->neutral.size();
  if (meta["vertices"].get<size_t>() != nv) return false;
  // Largest weights: a visible but ordinary expression (an open jaw of 0.3 parts the lips by
  // about a centimetre).
  const std::vector<std::pair<std::string, float>> wanted = {
      {"jawOpen", 0.3f},       {"mouthSmile_L", 0.6f},  {"mouthSmile_R", 0.6f},
      {"browInnerUp_L", 0.5f}, {"browInnerUp_R", 0.5f}, {"mouthFunnel", 0.3f}};
  model->identities.clear();
  std::vector<float> buf(nv * 3);
  for (const std::string& name : names) {
    if (!in.read(reinterpret_cast<char*>(buf.data()), std::streamsize(buf.size() * 4)))
      return false;
    if (name == "generic_neutral_mesh") continue;
    const auto w =
        std::find_if(wanted.begin(), wanted.end(), [&](const auto& p) { return p.first == name; });
    if (name.rfind("identity", 0) != 0 && w == wanted.end()) continue;
    std::vector<Vec3f> delta(nv);
    for (size_t v = 0; v < nv; ++v)
      delta[v] = 0.01f * Vec3f(buf[3 * v], buf[3 * v + 1], buf[3 * v + 2]) - model->neutral[v];
    if (name.rfind("identity", 0) == 0)
      model->identities.push_back(std::move(delta));
    else {
      expressions->emplace_back(std::move(delta), w->second);
      if (expression_names) expression_names->push_back(name);
    }
  }
  return model->identities.size() == 100 && expressions->size() == wanted.size();
}

// Distances (mm) from the person's narrow-face points within 100 mm of the true nose tip to
// `surface` (already aligned onto the person); `within60` (optional) gets those within 60 mm.
inline void faceDistances(const synth::IctModel& model, std::span<const Vec3f> person,
                          const bench::TriangleSet& surface, std::vector<double>* out,
                          std::vector<double>* within60 = nullptr) {
  const Vec3f nose = person[size_t(model.ibug_vertices[30])];
  for (int v = 0; v <= kNarrowFaceLast; ++v) {
    const Vec3f p = person[size_t(v)];
    const float r = (p - nose).norm();
    if (r > 0.1f) continue;
    const double mm = 1000.0 * std::sqrt(surface.distance2(p));
    out->push_back(mm);
    if (within60 && r <= 0.06f) within60->push_back(mm);
  }
}

// Face regions of the benches' per-region figures: forehead above the brows, else the iBUG group
// of the nearest true landmark (the jaw line's group is cheek and jaw).
enum FaceRegion { kForehead, kBrows, kEyes, kNose, kMouth, kCheekJaw, kFaceRegions };
inline constexpr const char* kFaceRegionNames[kFaceRegions] = {"forehead", "brows", "eyes",
                                                               "nose",     "mouth", "cheek_jaw"};

// The region of each of the person's narrow-face points within 100 mm of the nose tip, in the
// order faceDistances writes them.
inline std::vector<int> faceRegions(const synth::IctModel& model, std::span<const Vec3f> person) {
  const Vec3f nose = person[size_t(model.ibug_vertices[30])];
  float brow_y = 0;  // mean height of the true brows
  for (int i = 17; i <= 26; ++i) brow_y += person[size_t(model.ibug_vertices[size_t(i)])].y() / 10;
  std::vector<int> out;
  for (int v = 0; v <= kNarrowFaceLast; ++v) {
    const Vec3f p = person[size_t(v)];
    if ((p - nose).norm() > 0.1f) continue;
    int region = kCheekJaw;
    if (p.y() > brow_y + 0.01f) {
      region = kForehead;
    } else {
      float nearest = 1e30f;
      for (int i = 0; i < 68; ++i) {
        const float d = (person[size_t(model.ibug_vertices[size_t(i)])] - p).squaredNorm();
        if (d < nearest) {
          nearest = d;
          region = i <= 16   ? kCheekJaw
                   : i <= 26 ? kBrows
                   : i <= 35 ? kNose
                   : i <= 47 ? kEyes
                             : kMouth;
        }
      }
    }
    out.push_back(region);
  }
  return out;
}

// ICT's own neutral plus `weights` times its first identity modes: a fit's identity on ICT's
// topology rather than the template's, to measure what the template's topology costs a fit.
inline std::vector<Vec3f> ictTopologyHead(const synth::IctModel& model,
                                          const std::vector<float>& weights) {
  std::vector<Vec3f> out = model.neutral;
  for (size_t k = 0; k < weights.size() && k < model.identities.size(); ++k)
    for (size_t v = 0; v < out.size(); ++v) out[v] += weights[k] * model.identities[k][v];
  return out;
}

// Distances (mm) from the person's narrow-face points within 100 mm of the nose tip to a head
// of ICT's topology (its generic neutral, or ictTopologyHead's), after a similarity on the
// iBUG points 17..67, as the bench aligns a fitted head.
inline void unfittedNeutralDistances(const std::vector<Vec3f>& neutral,
                                     const synth::IctModel& model, const Mesh& person,
                                     std::vector<double>* out) {
  const auto tp = person.positions();
  std::vector<Vec3f> src, dst;
  for (int i = 17; i < 68; ++i) {
    src.push_back(neutral[size_t(model.ibug_vertices[size_t(i)])]);
    dst.push_back(tp[size_t(model.ibug_vertices[size_t(i)])]);
  }
  const Eigen::Matrix4f T = bench::similarity(src, dst);
  bench::TriangleSet tris;
  for (size_t f = 0; f < model.triangles.size(); ++f) {
    if (model.triangle_part[f] != 0) continue;  // skin only
    const Vec3i t = model.triangles[f];
    tris.add(bench::apply(T, neutral[size_t(t[0])]), bench::apply(T, neutral[size_t(t[1])]),
             bench::apply(T, neutral[size_t(t[2])]));
  }
  faceDistances(model, tp, tris, out);
}

}  // namespace ph::e2e
