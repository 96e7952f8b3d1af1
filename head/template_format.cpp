#include "head/template_format.h"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

namespace ph::head_internal {
namespace {

struct Fnv {
  uint64_t h = 1469598103934665603ull;
  void add(int64_t v) {
    for (int b = 0; b < 8; ++b) {
      h ^= static_cast<uint64_t>(v >> (8 * b)) & 0xffu;
      h *= 1099511628211ull;
    }
  }
};

int64_t micro(float v) { return static_cast<int64_t>(std::llround(double(v) * 1e6)); }

const char* skipSpace(const char* p, const char* end) {
  while (p < end && (*p == ' ' || *p == '\t')) ++p;
  return p;
}

template <typename T>
bool parseNumber(const char*& p, const char* end, T& out) {
  p = skipSpace(p, end);
  auto [next, ec] = std::from_chars(p, end, out);
  if (ec != std::errc()) return false;
  p = next;
  return true;
}

}  // namespace

uint64_t geometryHash(const Mesh& mesh) {
  Fnv f;
  f.add(mesh.numVertices());
  for (const Vec3f& p : mesh.positions())
    for (int k = 0; k < 3; ++k) f.add(micro(p[k]));
  f.add(mesh.numFaces());
  for (const Vec3i& t : mesh.triangles())
    for (int k = 0; k < 3; ++k) f.add(t[k]);
  for (int part : mesh.faceParts()) f.add(part);
  for (const std::string& name : mesh.partNames())
    for (char c : name) f.add(c);
  return f.h;
}

std::string hashToHex(uint64_t hash) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
  return buf;
}

void roundPositions(Mesh& mesh) {
  for (Vec3f& p : mesh.positions())
    for (int k = 0; k < 3; ++k) p[k] = static_cast<float>(double(micro(p[k])) * 1e-6);
}

Status writeFileAtomic(const std::filesystem::path& path, const std::string& bytes) {
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  const std::filesystem::path tmp =
      path.string() + ".tmp" + std::to_string(static_cast<long>(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) return makeError(ErrorCode::kIoError, "cannot write " + tmp.string());
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec)
    return makeError(ErrorCode::kIoError,
                     "cannot rename to " + path.string() + ": " + ec.message());
  return {};
}

Status writeTemplateObj(const Mesh& mesh, const std::filesystem::path& path) {
  std::string s;
  s.reserve(size_t(mesh.numVertices()) * 40 + size_t(mesh.numFaces()) * 120);
  char buf[128];
  s += "# photohead template head (derived from human.zae by photohead_derive_template)\n";
  s += "# metres, +Y up, face along +Z, person's left = +X; corner UVs\n";
  for (const Vec3f& p : mesh.positions()) {
    std::snprintf(buf, sizeof buf, "v %.6f %.6f %.6f\n", p.x(), p.y(), p.z());
    s += buf;
  }
  // Deduplicate corner UVs only for file size; readers get them back per corner.
  std::map<std::pair<int64_t, int64_t>, int> uv_index;
  std::vector<int> corner_vt(size_t(mesh.numFaces()) * 3, 0);
  const auto uvs = mesh.cornerUvs();
  if (mesh.hasUvs()) {
    for (size_t c = 0; c < uvs.size(); ++c) {
      const std::pair<int64_t, int64_t> key{micro(uvs[c].x()), micro(uvs[c].y())};
      auto [it, inserted] = uv_index.emplace(key, static_cast<int>(uv_index.size()) + 1);
      if (inserted) {
        std::snprintf(buf, sizeof buf, "vt %.6f %.6f\n", uvs[c].x(), uvs[c].y());
        s += buf;
      }
      corner_vt[c] = it->second;
    }
  }
  const auto tris = mesh.triangles();
  const auto parts = mesh.faceParts();
  int current = -1;
  for (int f = 0; f < mesh.numFaces(); ++f) {
    if (parts[f] != current) {
      current = parts[f];
      s += "g " + mesh.partNames()[current] + "\n";
    }
    if (mesh.hasUvs()) {
      std::snprintf(buf, sizeof buf, "f %d/%d %d/%d %d/%d\n", tris[f][0] + 1, corner_vt[3 * f],
                    tris[f][1] + 1, corner_vt[3 * f + 1], tris[f][2] + 1, corner_vt[3 * f + 2]);
    } else {
      std::snprintf(buf, sizeof buf, "f %d %d %d\n", tris[f][0] + 1, tris[f][1] + 1,
                    tris[f][2] + 1);
    }
    s += buf;
  }
  return writeFileAtomic(path, s);
}

Expected<Mesh> readTemplateObj(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return makeError(ErrorCode::kIoError, "cannot read " + path.string());
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::vector<Vec3f> positions;
  std::vector<Vec2f> vts;
  std::vector<Vec3i> tris;
  std::vector<Vec2f> corner_uvs;
  std::vector<std::string> part_names;
  std::vector<int> face_parts;
  int current = -1;
  bool any_uv = false;
  auto corrupt = [&](size_t line) {
    return makeError(ErrorCode::kAssetCorrupt,
                     path.string() + ": malformed line " + std::to_string(line));
  };
  const char* p = text.data();
  const char* end = p + text.size();
  size_t line_no = 0;
  while (p < end) {
    const char* eol = static_cast<const char*>(memchr(p, '\n', size_t(end - p)));
    if (!eol) eol = end;
    ++line_no;
    const char* q = p;
    if (eol - p >= 2 && p[0] == 'v' && p[1] == ' ') {
      q += 2;
      Vec3f v;
      if (!parseNumber(q, eol, v.x()) || !parseNumber(q, eol, v.y()) || !parseNumber(q, eol, v.z()))
        return corrupt(line_no);
      positions.push_back(v);
    } else if (eol - p >= 3 && p[0] == 'v' && p[1] == 't' && p[2] == ' ') {
      q += 3;
      Vec2f t;
      if (!parseNumber(q, eol, t.x()) || !parseNumber(q, eol, t.y())) return corrupt(line_no);
      vts.push_back(t);
    } else if (eol - p >= 2 && p[0] == 'g' && p[1] == ' ') {
      std::string name(skipSpace(p + 2, eol), eol);
      auto it = std::find(part_names.begin(), part_names.end(), name);
      current = static_cast<int>(it - part_names.begin());
      if (it == part_names.end()) part_names.push_back(name);
    } else if (eol - p >= 2 && p[0] == 'f' && p[1] == ' ') {
      q += 2;
      Vec3i t;
      for (int k = 0; k < 3; ++k) {
        int vi = 0, ti = 0;
        if (!parseNumber(q, eol, vi)) return corrupt(line_no);
        if (q < eol && *q == '/') {
          ++q;
          if (!parseNumber(q, eol, ti)) return corrupt(line_no);
          any_uv = true;
        }
        if (vi < 1 || vi > int(positions.size()) || ti < 0 || ti > int(vts.size()))
          return corrupt(line_no);
        t[k] = vi - 1;
        corner_uvs.push_back(ti > 0 ? vts[size_t(ti - 1)] : Vec2f(0, 0));
      }
      if (current < 0) {
        part_names.push_back("mesh");
        current = 0;
      }
      tris.push_back(t);
      face_parts.push_back(current);
    }
    p = eol + 1;
  }
  if (!any_uv) corner_uvs.clear();
  auto mesh = Mesh::create(std::move(positions), std::move(tris), std::move(corner_uvs));
  if (!mesh)
    return makeError(ErrorCode::kAssetCorrupt, path.string() + ": " + mesh.error().message);
  mesh->setFaceParts(std::move(part_names), std::move(face_parts));
  return mesh;
}

}  // namespace ph::head_internal
