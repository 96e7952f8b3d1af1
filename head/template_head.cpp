#include "head/template_head.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/assets.h"
#include "head/template_format.h"

namespace ph {
namespace {

using json = nlohmann::json;

Error corrupt(const std::string& what) {
  return makeError(ErrorCode::kAssetCorrupt,
                   "template head: " + what + "; rebuild target photohead_template_asset");
}

bool parsePoint(const json& j, int num_vertices, FeaturePoint& out) {
  if (!j.is_object() || !j.contains("id") || !j.contains("vertices")) return false;
  out.id = j["id"].get<std::string>();
  const auto& v = j["vertices"];
  if (!v.is_array() || v.size() != 3) return false;
  for (int k = 0; k < 3; ++k) out.point.vertices[k] = v[size_t(k)].get<int>();
  if (j.contains("weights")) {
    const auto& w = j["weights"];
    if (!w.is_array() || w.size() != 3) return false;
    for (int k = 0; k < 3; ++k) out.point.weights[k] = w[size_t(k)].get<float>();
  } else {
    out.point.weights = Vec3f(1, 0, 0);
  }
  for (int k = 0; k < 3; ++k) {
    const int vi = out.point.vertices[k];
    if (vi >= num_vertices || (vi < 0 && (k == 0 || out.point.weights[k] != 0))) return false;
  }
  return true;
}

bool parseIndexList(const json& j, int num_vertices, std::vector<int>& out) {
  if (!j.is_array()) return false;
  out.clear();
  out.reserve(j.size());
  for (const auto& e : j) {
    const int v = e.get<int>();
    if (v < 0 || v >= num_vertices) return false;
    out.push_back(v);
  }
  return true;
}

Vec3f readVec3(const json& j) {
  return Vec3f(j.at(0).get<float>(), j.at(1).get<float>(), j.at(2).get<float>());
}

}  // namespace

Vec3f SurfacePoint::position(const Mesh& mesh) const {
  const auto p = mesh.positions();
  Vec3f r = Vec3f::Zero();
  for (int k = 0; k < 3; ++k)
    if (vertices[k] >= 0) r += weights[k] * p[size_t(vertices[k])];
  return r;
}

const FeaturePoint* TemplateHead::findFeature(std::string_view id) const {
  for (const FeaturePoint& f : fdp)
    if (f.id == id) return &f;
  for (const FeaturePoint& f : ibug)
    if (f.id == id) return &f;
  return nullptr;
}

const std::vector<int>& TemplateHead::region(std::string_view name) const {
  auto it = regions.find(std::string(name));
  assert(it != regions.end() && "unknown template region");
  return it->second;
}

Landmarks3D TemplateHead::fdpPositions(const Mesh& deformed) const {
  assert(deformed.numVertices() == mesh.numVertices());
  Landmarks3D out;
  out.reserve(fdp.size());
  for (const FeaturePoint& f : fdp)
    out.push_back(Landmark3D{f.id, f.point.position(deformed), 1.0f});
  return out;
}

Expected<TemplateHead> loadTemplateHead() {
  auto obj = findAsset("template/head.obj");
  if (!obj) return obj.error();
  auto ann_path = findAsset("template/annotations.json");
  if (!ann_path) return ann_path.error();
  auto der_path = findAsset("template/derivation.json");
  if (!der_path) return der_path.error();

  TemplateHead head;
  auto mesh = head_internal::readTemplateObj(*obj);
  if (!mesh) return mesh.error();
  head.mesh = std::move(*mesh);
  const int nv = head.mesh.numVertices();
  const std::string hash = head_internal::hashToHex(head_internal::geometryHash(head.mesh));

  auto readJson = [](const std::filesystem::path& p, json& out) {
    std::ifstream in(p);
    if (!in) return false;
    try {
      out = json::parse(in);
    } catch (const std::exception&) {
      return false;
    }
    return true;
  };
  json ann, der;
  if (!readJson(*ann_path, ann)) return corrupt("annotations.json does not parse");
  if (!readJson(*der_path, der)) return corrupt("derivation.json does not parse");
  if (ann.value("geometry_hash", "") != hash || der.value("geometry_hash", "") != hash)
    return corrupt("annotations were made for a different geometry than head.obj");

  try {
    for (const char* key : {"fdp", "ibug"}) {
      auto& dst = std::string_view(key) == "fdp" ? head.fdp : head.ibug;
      for (const auto& j : ann.at(key)) {
        FeaturePoint f;
        if (!parsePoint(j, nv, f)) return corrupt(std::string("bad ") + key + " entry");
        dst.push_back(std::move(f));
      }
    }
    if (!parseIndexList(ann.at("symmetry"), nv, head.symmetry) || int(head.symmetry.size()) != nv)
      return corrupt("bad symmetry map");
    if (!parseIndexList(ann.at("front_outline"), nv, head.front_outline) ||
        !parseIndexList(ann.at("profile_outline"), nv, head.profile_outline))
      return corrupt("bad outline");
    for (auto it = ann.at("regions").begin(); it != ann.at("regions").end(); ++it) {
      std::vector<int> r;
      if (!parseIndexList(it.value(), nv, r)) return corrupt("bad region " + it.key());
      head.regions.emplace(it.key(), std::move(r));
    }
    head.eyeball_center_l = readVec3(der.at("eyeball_center_l"));
    head.eyeball_center_r = readVec3(der.at("eyeball_center_r"));
    head.eyeball_radius = 0.5f * (der.at("eyeball_radius").at(0).get<float>() +
                                  der.at("eyeball_radius").at(1).get<float>());
  } catch (const std::exception& e) {
    return corrupt(std::string("malformed annotations: ") + e.what());
  }

  for (auto [name, dst] : {std::pair{"template/skin.png", &head.skin_texture},
                           std::pair{"template/eye.png", &head.eye_texture}}) {
    auto p = findAsset(name);
    if (!p) return p.error();
    auto img = readImage(*p);
    if (!img) return corrupt(std::string(name) + ": " + img.error().message);
    *dst = std::move(*img);
  }
  return head;
}

}  // namespace ph
