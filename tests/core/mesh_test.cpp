#include "core/mesh.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace ph {
namespace {

// A closed tetrahedron with outward-facing triangles.
Mesh tetrahedron() {
  std::vector<Vec3f> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  std::vector<Vec3i> t = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return Mesh::create(p, t).value();
}

TEST(Mesh, CreateRejectsBadInput) {
  EXPECT_EQ(Mesh::create({}, {}).code(), ErrorCode::kInvalidMesh);
  EXPECT_EQ(Mesh::create({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 3}}).code(),
            ErrorCode::kInvalidMesh);
  EXPECT_EQ(Mesh::create({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 1}}).code(),
            ErrorCode::kInvalidMesh);
  EXPECT_EQ(Mesh::create({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}, {{0, 0}}).code(),
            ErrorCode::kInvalidMesh);
}

TEST(Mesh, TopologyAndNormals) {
  Mesh m = tetrahedron();
  EXPECT_EQ(m.numVertices(), 4);
  EXPECT_EQ(m.numFaces(), 4);
  EXPECT_TRUE(m.boundaryVertices().empty());
  for (const auto& ring : m.vertexNeighbors()) EXPECT_EQ(ring.size(), 3u);
  // Vertex 0 sits at the corner; its normal points away from the centroid.
  const Vec3f n0 = m.vertexNormals()[0];
  EXPECT_LT(n0.dot(Vec3f(0.25f, 0.25f, 0.25f)), 0.0f);
  EXPECT_NEAR(n0.norm(), 1.0f, 1e-5f);
  const Vec3f face3 = m.faceNormals()[3];
  EXPECT_NEAR(face3.dot(Vec3f(1, 1, 1).normalized()), 1.0f, 1e-5f);
}

TEST(Mesh, PositionsAreWritableInPlace) {
  Mesh m = tetrahedron();
  m.positions()[3] = Vec3f(0, 0, 2);
  EXPECT_FLOAT_EQ(m.bounds().max().z(), 2.0f);
  Mesh copy = m;
  copy.positions()[3] = Vec3f(0, 0, 5);
  EXPECT_FLOAT_EQ(m.positions()[3].z(), 2.0f);
}

TEST(Mesh, Parts) {
  Mesh m = tetrahedron();
  EXPECT_EQ(m.partNames().size(), 1u);
  m.setFaceParts({"skin", "eye_l"}, {0, 0, 0, 1});
  EXPECT_EQ(m.partIndex("eye_l"), 1);
  EXPECT_EQ(m.partIndex("nope"), -1);
  EXPECT_EQ(m.partFaces("eye_l"), std::vector<int>{3});
  EXPECT_EQ(m.partVertices("eye_l"), (std::vector<int>{1, 2, 3}));
}

TEST(Mesh, ObjRoundTripKeepsUvs) {
  std::vector<Vec3f> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  std::vector<Vec3i> t = {{0, 1, 2}, {0, 2, 3}};
  std::vector<Vec2f> uv = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
  Mesh m = Mesh::create(p, t, uv).value();
  const auto path = std::filesystem::temp_directory_path() / "ph_mesh_test.obj";
  {
    // Write a plain OBJ by hand so the reader is tested against the format, not itself.
    FILE* f = fopen(path.c_str(), "w");
    fprintf(
        f,
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n");
    fclose(f);
  }
  auto read = readMesh(path);
  ASSERT_TRUE(read.ok()) << read.error().toString();
  EXPECT_EQ(read->numVertices(), 4);
  EXPECT_EQ(read->numFaces(), 2);  // the quad is triangulated
  ASSERT_TRUE(read->hasUvs());
  for (int f = 0; f < 2; ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = read->triangles()[f][k];
      EXPECT_LT((read->cornerUvs()[3 * f + k] - read->positions()[v].head<2>()).norm(), 1e-6f);
    }
  EXPECT_EQ(readMesh("/nonexistent.obj").code(), ErrorCode::kIoError);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace ph
