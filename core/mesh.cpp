#include "core/mesh.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "core/mesh_openmesh.h"

namespace ph {

struct Mesh::Impl {
  OpenMeshTri om;
  std::vector<Vec3i> triangles;
  std::vector<Vec2f> corner_uvs;
  std::vector<std::string> part_names{"mesh"};
  std::vector<int> face_parts;
};

static_assert(sizeof(OpenMesh::Vec3f) == sizeof(Vec3f), "point layouts must match");

Mesh::Mesh() : impl_(std::make_unique<Impl>()) {}
Mesh::~Mesh() = default;
Mesh::Mesh(const Mesh& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
Mesh& Mesh::operator=(const Mesh& other) {
  if (this != &other) *impl_ = *other.impl_;
  return *this;
}
Mesh::Mesh(Mesh&& other) noexcept = default;
Mesh& Mesh::operator=(Mesh&& other) noexcept = default;

Expected<Mesh> Mesh::create(std::vector<Vec3f> positions, std::vector<Vec3i> triangles,
                            std::vector<Vec2f> corner_uvs) {
  const int nv = static_cast<int>(positions.size());
  if (nv == 0 || triangles.empty())
    return makeError(ErrorCode::kInvalidMesh, "mesh has no vertices or no faces");
  if (!corner_uvs.empty() && corner_uvs.size() != triangles.size() * 3)
    return makeError(ErrorCode::kInvalidMesh, "corner UV count is not 3 x face count");
  for (const Vec3i& t : triangles) {
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || t[k] >= nv)
        return makeError(ErrorCode::kInvalidMesh, "triangle index out of range");
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      return makeError(ErrorCode::kInvalidMesh, "degenerate triangle with a repeated vertex");
  }
  Mesh mesh;
  Impl& m = *mesh.impl_;
  m.om.reserve(nv, triangles.size() * 3, triangles.size());
  std::vector<OpenMeshTri::VertexHandle> handles(nv);
  for (int i = 0; i < nv; ++i)
    handles[i] =
        m.om.add_vertex(OpenMesh::Vec3f(positions[i].x(), positions[i].y(), positions[i].z()));
  // OpenMesh refuses faces that would make the halfedge structure non-manifold. Keep those
  // triangles in our own index list anyway so no geometry is lost; they only lack adjacency.
  for (const Vec3i& t : triangles) m.om.add_face(handles[t[0]], handles[t[1]], handles[t[2]]);
  m.triangles = std::move(triangles);
  m.corner_uvs = std::move(corner_uvs);
  m.face_parts.assign(m.triangles.size(), 0);
  return mesh;
}

int Mesh::numVertices() const { return static_cast<int>(impl_->om.n_vertices()); }
int Mesh::numFaces() const { return static_cast<int>(impl_->triangles.size()); }

std::span<const Vec3f> Mesh::positions() const {
  return {reinterpret_cast<const Vec3f*>(impl_->om.points()), impl_->om.n_vertices()};
}
std::span<Vec3f> Mesh::positions() {
  // OpenMesh exposes only a const pointer to its contiguous point array; the storage is ours.
  return {const_cast<Vec3f*>(reinterpret_cast<const Vec3f*>(impl_->om.points())),
          impl_->om.n_vertices()};
}
void Mesh::setPositions(std::span<const Vec3f> positions) {
  assert(static_cast<int>(positions.size()) == numVertices());
  std::copy(positions.begin(), positions.end(), this->positions().begin());
}

std::span<const Vec3i> Mesh::triangles() const { return impl_->triangles; }
bool Mesh::hasUvs() const { return !impl_->corner_uvs.empty(); }
std::span<const Vec2f> Mesh::cornerUvs() const { return impl_->corner_uvs; }
void Mesh::setCornerUvs(std::vector<Vec2f> corner_uvs) {
  assert(corner_uvs.empty() || corner_uvs.size() == impl_->triangles.size() * 3);
  impl_->corner_uvs = std::move(corner_uvs);
}

std::vector<Vec3f> Mesh::faceNormals() const {
  auto p = positions();
  std::vector<Vec3f> normals(impl_->triangles.size());
  for (size_t f = 0; f < normals.size(); ++f) {
    const Vec3i& t = impl_->triangles[f];
    normals[f] = (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]).normalized();
  }
  return normals;
}

std::vector<Vec3f> vertexNormals(std::span<const Vec3f> positions, std::span<const Vec3i> triangles,
                                 const Vec3f& fallback) {
  std::vector<Vec3f> normals(positions.size(), Vec3f::Zero());
  for (const Vec3i& t : triangles) {
    // The unnormalised cross product weights each face by its area.
    const Vec3f a = positions[size_t(t[0])];
    const Vec3f n = (positions[size_t(t[1])] - a).cross(positions[size_t(t[2])] - a);
    for (int k = 0; k < 3; ++k) normals[size_t(t[k])] += n;
  }
  for (Vec3f& n : normals) {
    const float len = n.norm();
    n = len > 0 ? Vec3f(n / len) : fallback;
  }
  return normals;
}

std::vector<Vec3f> Mesh::vertexNormals() const {
  return ph::vertexNormals(positions(), impl_->triangles);
}

const std::vector<std::string>& Mesh::partNames() const { return impl_->part_names; }
std::span<const int> Mesh::faceParts() const { return impl_->face_parts; }
void Mesh::setFaceParts(std::vector<std::string> names, std::vector<int> face_parts) {
  assert(face_parts.size() == impl_->triangles.size());
  impl_->part_names = std::move(names);
  impl_->face_parts = std::move(face_parts);
}
int Mesh::partIndex(std::string_view name) const {
  for (size_t i = 0; i < impl_->part_names.size(); ++i)
    if (impl_->part_names[i] == name) return static_cast<int>(i);
  return -1;
}
std::vector<int> Mesh::partFaces(std::string_view name) const {
  std::vector<int> faces;
  const int part = partIndex(name);
  for (int f = 0; f < numFaces(); ++f)
    if (impl_->face_parts[f] == part) faces.push_back(f);
  return faces;
}
std::vector<int> Mesh::partVertices(std::string_view name) const {
  std::vector<int> verts;
  for (int f : partFaces(name))
    for (int k = 0; k < 3; ++k) verts.push_back(impl_->triangles[f][k]);
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  return verts;
}

std::vector<std::vector<int>> Mesh::vertexNeighbors() const {
  std::vector<std::vector<int>> rings(numVertices());
  const OpenMeshTri& om = impl_->om;
  for (auto vh : om.vertices())
    for (auto vv : om.vv_range(vh)) rings[vh.idx()].push_back(vv.idx());
  return rings;
}

std::vector<int> Mesh::boundaryVertices() const {
  std::vector<int> out;
  for (auto vh : impl_->om.vertices())
    if (impl_->om.is_boundary(vh) && !impl_->om.is_isolated(vh)) out.push_back(vh.idx());
  return out;
}

Eigen::AlignedBox3f Mesh::bounds() const {
  Eigen::AlignedBox3f box;
  for (const Vec3f& p : positions()) box.extend(p);
  return box;
}

OpenMeshTri& Mesh::openMesh() { return impl_->om; }
const OpenMeshTri& Mesh::openMesh() const { return impl_->om; }

namespace {

// OBJ by hand: OpenMesh's reader drops texture coordinates on the diagonals it adds when it
// triangulates polygons. Polygons are fanned; negative (relative) indices are honoured.
Expected<Mesh> readObj(const std::filesystem::path& path) {
  FILE* f = std::fopen(path.c_str(), "r");
  if (!f) return makeError(ErrorCode::kIoError, "cannot open " + path.string());
  std::vector<Vec3f> positions;
  std::vector<Vec2f> texcoords;
  std::vector<Vec3i> tris;
  std::vector<Vec2f> corner_uvs;
  bool all_faces_have_uv = true;
  char line[4096];
  int line_no = 0;
  while (std::fgets(line, sizeof line, f)) {
    ++line_no;
    if (line[0] == 'v' && line[1] == ' ') {
      Vec3f p;
      if (std::sscanf(line + 2, "%f %f %f", &p.x(), &p.y(), &p.z()) != 3) {
        std::fclose(f);
        return makeError(ErrorCode::kParseError,
                         path.string() + ":" + std::to_string(line_no) + ": bad vertex");
      }
      positions.push_back(p);
    } else if (line[0] == 'v' && line[1] == 't') {
      Vec2f t(0, 0);
      std::sscanf(line + 3, "%f %f", &t.x(), &t.y());
      texcoords.push_back(t);
    } else if (line[0] == 'f' && line[1] == ' ') {
      std::vector<int> vi, ti;
      char* cursor = line + 2;
      while (*cursor) {
        while (*cursor == ' ' || *cursor == '\t') ++cursor;
        if (!*cursor || *cursor == '\n' || *cursor == '\r') break;
        char* end = nullptr;
        long v = std::strtol(cursor, &end, 10);
        if (end == cursor) break;
        long t = 0;
        cursor = end;
        if (*cursor == '/') {
          ++cursor;
          if (*cursor != '/') {
            t = std::strtol(cursor, &end, 10);
            cursor = end;
          }
          if (*cursor == '/') {
            ++cursor;
            std::strtol(cursor, &end, 10);  // normal index, unused
            cursor = end;
          }
        }
        while (*cursor && *cursor != ' ' && *cursor != '\t') ++cursor;
        vi.push_back(int(v > 0 ? v - 1 : long(positions.size()) + v));
        ti.push_back(t == 0 ? -1 : int(t > 0 ? t - 1 : long(texcoords.size()) + t));
      }
      for (size_t k = 1; k + 1 < vi.size(); ++k) {
        tris.emplace_back(vi[0], vi[k], vi[k + 1]);
        for (size_t c : {size_t(0), k, k + 1}) {
          if (ti[c] < 0 || ti[c] >= int(texcoords.size())) {
            all_faces_have_uv = false;
            corner_uvs.emplace_back(0, 0);
          } else {
            corner_uvs.push_back(texcoords[ti[c]]);
          }
        }
      }
    }
  }
  std::fclose(f);
  if (!all_faces_have_uv) corner_uvs.clear();
  return Mesh::create(std::move(positions), std::move(tris), std::move(corner_uvs));
}

}  // namespace

Expected<Mesh> readMesh(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path))
    return makeError(ErrorCode::kIoError, "no such mesh file: " + path.string());
  if (path.extension() == ".obj" || path.extension() == ".OBJ") return readObj(path);
  OpenMeshTri om;
  if (!OpenMesh::IO::read_mesh(om, path.string()))
    return makeError(ErrorCode::kIoError, "cannot read mesh " + path.string());
  std::vector<Vec3f> positions;
  positions.reserve(om.n_vertices());
  for (auto vh : om.vertices()) {
    const auto& p = om.point(vh);
    positions.emplace_back(p[0], p[1], p[2]);
  }
  std::vector<Vec3i> tris;
  for (auto fh : om.faces()) {
    Vec3i t;
    int k = 0;
    for (auto vh : om.fv_range(fh))
      if (k < 3) t[k++] = vh.idx();
    tris.push_back(t);
  }
  return Mesh::create(std::move(positions), std::move(tris));
}

Status writeMesh(const Mesh& mesh, const std::filesystem::path& path) {
  if (!OpenMesh::IO::write_mesh(mesh.openMesh(), path.string()))
    return makeError(ErrorCode::kIoError, "cannot write mesh " + path.string());
  return {};
}

Vec3f closestPointOnTriangle(const Vec3f& p, const Vec3f& a, const Vec3f& b, const Vec3f& c) {
  // Voronoi regions of the vertices, then of the edges, else the face.
  const Vec3f ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3f bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3f cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const float denom = 1.0f / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace ph
