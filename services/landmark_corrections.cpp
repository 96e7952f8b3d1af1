#include "services/landmark_corrections.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace ph {
namespace {

using Json = nlohmann::json;

bool allDigits(std::string_view s) {
  return !s.empty() && s.size() <= 3 &&
         std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(uint8_t(c)) != 0; });
}

// "fdp.G.I" with MPEG-4's groups 2..11.
bool validFdpId(std::string_view id) {
  if (id.substr(0, 4) != "fdp.") return false;
  const std::string_view rest = id.substr(4);
  const size_t dot = rest.find('.');
  if (dot == std::string_view::npos) return false;
  const std::string_view g = rest.substr(0, dot), i = rest.substr(dot + 1);
  if (!allDigits(g) || !allDigits(i)) return false;
  const int group = std::stoi(std::string(g));
  return group >= 2 && group <= 11 && std::stoi(std::string(i)) >= 1;
}

bool validProfileId(std::string_view id) {
  if (id.substr(0, 8) != "profile.") return false;
  const std::string_view name = id.substr(8);
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return std::islower(uint8_t(c)) || std::isdigit(uint8_t(c)) || c == '_';
  });
}

bool validId(const std::string& id, bool front) {
  if (validFdpId(id)) return true;
  if (front) {
    const auto n = ibugIndex(id);
    return n && *n >= 0 && *n < 68 && id == ibugId(*n);
  }
  return validProfileId(id);
}

Expected<Landmarks2D> parseView(const Json& root, const char* view, const std::string& source) {
  Landmarks2D out;
  if (!root.contains(view)) return out;
  const Json& arr = root[view];
  const std::string where = source + ": \"" + view + "\"";
  if (!arr.is_array()) return makeError(ErrorCode::kParseError, where + " must be an array");
  std::set<std::string> seen;
  for (size_t k = 0; k < arr.size(); ++k) {
    const Json& e = arr[k];
    const std::string at = where + "[" + std::to_string(k) + "]";
    if (!e.is_object() || !e.contains("id") || !e["id"].is_string() || !e.contains("x") ||
        !e.contains("y") || !e["x"].is_number() || !e["y"].is_number())
      return makeError(ErrorCode::kParseError,
                       at + " needs a string \"id\" and numbers \"x\", \"y\"");
    Landmark2D l;
    l.id = e["id"].get<std::string>();
    if (!validId(l.id, std::string(view) == "front"))
      return makeError(ErrorCode::kParseError,
                       at + ": id '" + l.id + "' is not a " + view + " landmark id (" +
                           (std::string(view) == "front" ? "ibug.0..ibug.67 or fdp.G.I"
                                                         : "fdp.G.I or profile.name") +
                           ")");
    if (!seen.insert(l.id).second)
      return makeError(ErrorCode::kParseError, at + ": id '" + l.id + "' appears twice");
    const double x = e["x"].get<double>(), y = e["y"].get<double>();
    if (!std::isfinite(x) || !std::isfinite(y) || x < 0 || y < 0 || x > 1e6 || y > 1e6)
      return makeError(ErrorCode::kParseError, at + ": position must be finite pixels >= 0");
    l.position = Vec2f(float(x), float(y));
    if (e.contains("confidence")) {
      if (!e["confidence"].is_number())
        return makeError(ErrorCode::kParseError, at + ": \"confidence\" must be a number");
      const double c = e["confidence"].get<double>();
      if (!(c >= 0 && c <= 1))
        return makeError(ErrorCode::kParseError, at + ": \"confidence\" must be in 0..1");
      l.confidence = float(c);
    }
    out.push_back(std::move(l));
  }
  return out;
}

}  // namespace

Expected<LandmarkCorrections> parseLandmarkCorrections(const std::string& text,
                                                       const std::string& source) {
  Json root = Json::parse(text, nullptr, false);
  if (root.is_discarded()) return makeError(ErrorCode::kParseError, source + " is not JSON");
  if (!root.is_object())
    return makeError(ErrorCode::kParseError, source + " must be a JSON object");
  if (root.contains("schema") && root["schema"] != "photohead.landmarks/1")
    return makeError(ErrorCode::kParseError, source + ": schema must be \"photohead.landmarks/1\"");
  for (const auto& [key, value] : root.items())
    if (key != "schema" && key != "front" && key != "profile")
      return makeError(ErrorCode::kParseError, source + ": unknown key \"" + key + "\"");
  LandmarkCorrections c;
  auto front = parseView(root, "front", source);
  if (!front) return front.error();
  auto profile = parseView(root, "profile", source);
  if (!profile) return profile.error();
  c.front = std::move(*front);
  c.profile = std::move(*profile);
  return c;
}

Expected<LandmarkCorrections> readLandmarkCorrections(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f)
    return makeError(ErrorCode::kIoError, "cannot read landmark corrections " + path.string());
  std::ostringstream s;
  s << f.rdbuf();
  return parseLandmarkCorrections(s.str(), path.string());
}

int applyCorrections(const Landmarks2D& corrections, float scale, Landmarks2D& landmarks) {
  int n = 0;
  for (const Landmark2D& c : corrections) {
    Landmark2D scaled = c;
    scaled.position *= scale;
    bool replaced = false;
    for (Landmark2D& l : landmarks)
      if (l.id == c.id) {
        l = scaled;
        replaced = true;
      }
    if (!replaced) landmarks.push_back(scaled);
    ++n;
  }
  return n;
}

}  // namespace ph
