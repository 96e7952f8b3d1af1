#pragma once
// The OpenMesh kernel behind ph::Mesh. Include only in translation units that need halfedges.

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "core/mesh.h"

namespace ph {

struct OpenMeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3f;
  using Normal = OpenMesh::Vec3f;
  using TexCoord2D = OpenMesh::Vec2f;
};

}  // namespace ph
