#pragma once
// Triangle mesh on OpenMesh's array kernel: welded vertex positions, triangles, per-corner UVs
// (so UV seams need no duplicated vertices) and named parts (skin, eyes, teeth ...).

#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/types.h"

namespace OpenMesh {
template <class Traits>
class TriMesh_ArrayKernelT;
}

namespace ph {

struct OpenMeshTraits;
using OpenMeshTri = OpenMesh::TriMesh_ArrayKernelT<OpenMeshTraits>;

// Unit area-weighted vertex normals (#V) of `positions` over `triangles`; a vertex whose faces
// have no area (or that no face uses) gets `fallback`.
std::vector<Vec3f> vertexNormals(std::span<const Vec3f> positions, std::span<const Vec3i> triangles,
                                 const Vec3f& fallback = Vec3f(0, 0, 1));

class Mesh {
 public:
  Mesh();
  ~Mesh();
  Mesh(const Mesh& other);
  Mesh& operator=(const Mesh& other);
  Mesh(Mesh&& other) noexcept;
  Mesh& operator=(Mesh&& other) noexcept;

  // positions: #V; triangles: #F, indices into positions; corner_uvs: empty or #F*3, the UV of
  // corner k of face f at 3f+k. Fails with INVALID_MESH on out-of-range indices, degenerate
  // (repeated-index) triangles or a wrong UV count. Non-manifold faces are kept.
  static Expected<Mesh> create(std::vector<Vec3f> positions, std::vector<Vec3i> triangles,
                               std::vector<Vec2f> corner_uvs = {});

  int numVertices() const;
  int numFaces() const;

  // #V, contiguous; writable so deformers can move vertices in place.
  std::span<const Vec3f> positions() const;
  std::span<Vec3f> positions();
  void setPositions(std::span<const Vec3f> positions);  // size must be #V

  std::span<const Vec3i> triangles() const;  // #F

  bool hasUvs() const;
  std::span<const Vec2f> cornerUvs() const;          // #F*3, or empty
  void setCornerUvs(std::vector<Vec2f> corner_uvs);  // #F*3

  // vertexNormals(positions(), triangles()) and unit face normals (#F).
  std::vector<Vec3f> vertexNormals() const;
  std::vector<Vec3f> faceNormals() const;

  // Parts: every face belongs to one named part. A new mesh has a single part "mesh".
  const std::vector<std::string>& partNames() const;
  std::span<const int> faceParts() const;  // #F indices into partNames()
  void setFaceParts(std::vector<std::string> names, std::vector<int> face_parts);
  int partIndex(std::string_view name) const;  // -1 when absent
  std::vector<int> partFaces(std::string_view name) const;
  std::vector<int> partVertices(std::string_view name) const;  // sorted, unique

  // Vertex 1-rings (#V lists), from OpenMesh's halfedge structure.
  std::vector<std::vector<int>> vertexNeighbors() const;
  std::vector<int> boundaryVertices() const;

  Eigen::AlignedBox3f bounds() const;

  // The OpenMesh kernel, for algorithms that need halfedge connectivity (mesh_openmesh.h).
  OpenMeshTri& openMesh();
  const OpenMeshTri& openMesh() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// OBJ, PLY, OFF and STL through OpenMesh's readers. Polygons are triangulated; OBJ texture
// coordinates become corner UVs.
Expected<Mesh> readMesh(const std::filesystem::path& path);
Status writeMesh(const Mesh& mesh, const std::filesystem::path& path);

// The point of triangle abc nearest to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3f closestPointOnTriangle(const Vec3f& p, const Vec3f& a, const Vec3f& b, const Vec3f& c);

}  // namespace ph
